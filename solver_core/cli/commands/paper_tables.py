"""``flutter-core paper-tables``: the paper's Tables 4 and 5 end to end, beside its rows.

    flutter-core paper-tables [--cases swept_m13 ...] [--variants bem_thick ...]
        [--solvers k pk] [--structure plate deck] [--modes 6] [--aero-mesh NC NS]
        [--struct-mesh NC NS] [--n-k 9] [--n-mach 3] [--json] [-o RESULTS.json]

Cases, aerodynamic variants and grids: :mod:`solver_core.validation.paper_cases`; the run:
:mod:`solver_core.validation.paper_run`;
the printed table and the discussion of its gaps: docs/PAPER_TABLES.md. Progress goes to
stderr; with ``--json`` stdout carries only the results (SI: m/s, Hz).
"""
from __future__ import annotations

import sys
import time

COMMAND = "paper-tables"
HELP = "the paper's flutter Tables 4 and 5 (BEM, piston; K and p-k) beside the paper's rows"
OUTPUTS = ("output",)


def add_arguments(parser) -> None:
    from solver_core.validation.paper_cases import PAPER_CASES, STRUCTURES, VARIANTS

    parser.add_argument("--cases", nargs="+", choices=[c.key for c in PAPER_CASES],
                        help="cases (default: all four)")
    parser.add_argument("--variants", nargs="+", choices=[v.key for v in VARIANTS],
                        help="aerodynamic variants (default: all)")
    parser.add_argument("--solvers", nargs="+", default=["k", "pk"], choices=["k", "pk"],
                        help="flutter solvers (default: k pk)")
    parser.add_argument("--structure", nargs="+", default=["plate", "deck"],
                        choices=list(STRUCTURES),
                        help="modes of the wing file's plate model and/or of the HA145 "
                             "Nastran deck (15° wing only); default both")
    parser.add_argument("--modes", type=int, default=6, metavar="N",
                        help="natural modes retained (default 6)")
    parser.add_argument("--aero-mesh", type=int, nargs=2, metavar=("NC", "NS"),
                        help="aerodynamic mesh (default: the wing files')")
    parser.add_argument("--struct-mesh", type=int, nargs=2, metavar=("NC", "NS"),
                        help="plate mesh (default: the wing files')")
    parser.add_argument("--n-k", type=int, default=9, metavar="N",
                        help="reduced frequencies over 0 … 2.5 k_f of the paper (default 9)")
    parser.add_argument("--n-mach", type=int, default=3, choices=[1, 3],
                        help="Mach numbers per table: the case's, or M − 0.05, M, M + 0.05 "
                             "(default 3)")
    parser.add_argument("--json", action="store_true",
                        help="print the results as JSON on stdout instead of the tables")
    parser.add_argument("-o", "--output", metavar="RESULTS.json",
                        help="also write the results as JSON (atomically)")


def implicit_inputs(args) -> list:
    """The shipped wing files and Nastran decks the chosen cases read (never an output)."""
    from solver_core.validation.paper_cases import PAPER_CASES, decks_dir, wings_dir

    cases = [c for c in PAPER_CASES if args.cases is None or c.key in args.cases]
    files = [wings_dir() / c.wing_file for c in cases]
    if "deck" in args.structure:
        files += [decks_dir() / c.deck_file for c in cases if c.deck_file is not None]
    return files


def _write_json(path: str, payload) -> None:
    import json

    from solver_core.cli import to_jsonable
    from solver_core.fileio import atomic_write

    def write(tmp):
        with open(tmp, "w") as fh:
            json.dump(to_jsonable(payload), fh, indent=1, allow_nan=False)

    atomic_write(path, write)


def run(args) -> int:
    from solver_core.cli import check_mesh_counts, emit_json
    from solver_core.errors import InputError
    from solver_core.wing.definition import MAX_AERO_DIVISIONS, MAX_DIVISIONS
    from solver_core.validation import (format_paper_table, format_si_table, run_paper_tables,
                                        thickness_effects)

    if args.modes < 1:
        raise InputError(f"--modes = {args.modes}: must be >= 1")
    check_mesh_counts("--aero-mesh", args.aero_mesh, MAX_AERO_DIVISIONS)
    check_mesh_counts("--struct-mesh", args.struct_mesh, MAX_DIVISIONS)
    start = time.perf_counter()
    results = []
    for structure in args.structure:
        results += run_paper_tables(
            args.cases, args.variants, args.solvers, n_modes=args.modes,
            structural_mesh=tuple(args.struct_mesh) if args.struct_mesh else None,
            aero_mesh=tuple(args.aero_mesh) if args.aero_mesh else None, n_k=args.n_k,
            n_mach=args.n_mach, structure=structure,
            log=lambda msg: print(f"paper-tables: {msg}", file=sys.stderr, flush=True))
    payload = [r.to_dict() for r in results]
    if args.output:
        _write_json(args.output, payload)
    if args.json:
        emit_json(payload)
        return 0
    print(format_paper_table(results))
    print()
    print(format_si_table(results))
    print()
    print("thickness effect on V_f (with / without − 1):")
    for case, variant, solver, structure, change in thickness_effects(results):
        print(f"  {case:10s} {variant:16s} {solver:3s} {structure:5s} {100 * change:+6.1f} %")
    print(f"\nmodes {args.modes}, aero mesh {args.aero_mesh or 'wing files'}, structural mesh "
          f"{args.struct_mesh or 'wing files'}, n_k {args.n_k}, n_mach {args.n_mach}; "
          f"total {time.perf_counter() - start:.0f} s")
    return 0
