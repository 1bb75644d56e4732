"""The paper's Tables 4 and 5 end to end: prints one table beside the paper's rows.

    .venv/bin/python bench/paper_tables.py [--cases swept_m13 ...] [--variants bem_thick ...]
        [--solvers k pk] [--modes 6] [--aero-mesh NC NS] [--struct-mesh NC NS]
        [--n-k 9] [--n-mach 3] [--structure plate deck] [--json FILE]

Cases and variants: solver_core/validation/paper_cases.py; discussion: docs/PAPER_TABLES.md.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from solver_core.validation import (PAPER_CASES, VARIANTS, format_paper_table,  # noqa: E402
                                    format_si_table, run_paper_tables, thickness_effects)


def _write_json(path: str, payload) -> None:
    from solver_core.cli import to_jsonable
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=directory, suffix=".tmp")
    with os.fdopen(fd, "w") as fh:
        json.dump(to_jsonable(payload), fh, indent=1)
    os.replace(tmp, path)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cases", nargs="+", choices=[c.key for c in PAPER_CASES])
    p.add_argument("--variants", nargs="+", choices=[v.key for v in VARIANTS])
    p.add_argument("--solvers", nargs="+", default=["k", "pk"], choices=["k", "pk"])
    p.add_argument("--modes", type=int, default=6)
    p.add_argument("--aero-mesh", type=int, nargs=2, metavar=("NC", "NS"))
    p.add_argument("--struct-mesh", type=int, nargs=2, metavar=("NC", "NS"))
    p.add_argument("--n-k", type=int, default=9)
    p.add_argument("--n-mach", type=int, default=3, choices=[1, 3])
    p.add_argument("--structure", nargs="+", default=["plate", "deck"], choices=["plate", "deck"],
                   help="modes of the wing file's plate model and/or of the Nastran deck "
                        "(15° wing only)")
    p.add_argument("--json", metavar="FILE", help="also write the results as JSON")
    args = p.parse_args(argv)
    start = time.perf_counter()
    results = []
    for structure in args.structure:
        results += run_paper_tables(
            args.cases, args.variants, args.solvers, n_modes=args.modes,
            structural_mesh=tuple(args.struct_mesh) if args.struct_mesh else None,
            aero_mesh=tuple(args.aero_mesh) if args.aero_mesh else None, n_k=args.n_k,
            n_mach=args.n_mach, structure=structure,
            log=lambda msg: print(msg, file=sys.stderr, flush=True))
    print(format_paper_table(results))
    print()
    print(format_si_table(results))
    print()
    print("thickness effect on V_f (with / without − 1):")
    for case, variant, solver, structure, change in thickness_effects(results):
        print(f"  {case:10s} {variant:16s} {solver:3s} {structure:5s} {100 * change:+6.1f} %")
    print(f"\nmodes {args.modes}, aero mesh {args.aero_mesh or 'wing file'}, structural mesh "
          f"{args.struct_mesh or 'wing file'}, n_k {args.n_k}, n_mach {args.n_mach}; "
          f"total {time.perf_counter() - start:.0f} s")
    if args.json:
        _write_json(args.json, [r.to_dict() for r in results])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
