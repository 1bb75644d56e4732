"""``flutter-core qtable``: build the Q(M, k) table of a wing and write it atomically.

    flutter-core qtable WING.yaml --mach 1.2 1.3 1.4 --k 0 0.1 0.2 0.4 \\
        [--method bem|piston] [--no-thickness] [--modes N] [--threads N] -o TABLE.npz
    flutter-core qtable A.yaml B.yaml ... --mach ... --k ... -o DIR/    (one table per wing,
        DIR/A.npz, DIR/B.npz)
    ... [--workers N | --scheduler tcp://HOST:PORT]                     (a Dask cluster)

Structure: the wing's plate model and its first N natural modes; aerodynamics: the BEM
(default) or piston theory on the wing's aerodynamic mesh; coupling: the infinite plate
spline (``--transfer direct`` uses the plate's shape functions instead). The direct BEM
assembles all k of a Mach number in one pass (docs/DIRECT_BEM.md §8) on ``--threads``
threads. With ``--workers N`` the Mach rows (one Mach number of one wing, all k: the unit of
work) run on a local Dask cluster of N worker processes, with ``--scheduler`` on an existing
cluster (:mod:`solver_core.coupling.table_sweep`); the tables are the same either way.
Progress goes to stderr; the tables are written through
:func:`solver_core.tables.save_table`, all of them only once every row is done.
"""
from __future__ import annotations

from solver_core.cli import check_mesh_counts, real_argument

import sys
import time

COMMAND = "qtable"
HELP = "build the generalized aerodynamic force table Q(Mach, k) of a wing"
INPUTS = {"wing": "wing file"}
OUTPUTS = ("output",)
TABLE_SUFFIX = ".npz"

from solver_core.defaults import N_MODES as DEFAULT_MODES


def add_formulation_argument(parser) -> None:
    """``--bem-formulation direct|mean-plane`` (shared by steady, aero, qtable, flutter;
    the choices of :mod:`solver_core.aero.registry`)."""
    from solver_core.aero.registry import BEM_FORMULATIONS, DEFAULT_BEM_FORMULATION

    parser.add_argument("--bem-formulation", choices=BEM_FORMULATIONS,
                        default=DEFAULT_BEM_FORMULATION,
                        help="with the BEM: the paper's direct BEM on the real upper and lower "
                             "surfaces (default) or the mean-plane thin-wing source BEM (an "
                             "independent check, faster; docs/BEM.md, docs/DIRECT_BEM.md)")


def add_arguments(parser) -> None:
    from solver_core.aero.registry import DEFAULT_METHOD, METHODS

    parser.add_argument("wing", metavar="WING.yaml", nargs="+",
                        help="wing definition file(s): several build one table each "
                             "(-o then names a directory)")
    parser.add_argument("--mach", type=real_argument, nargs="+", required=True, metavar="M",
                        help="Mach numbers (> 1, increasing)")
    parser.add_argument("--k", type=real_argument, nargs="+", required=True, metavar="K",
                        help="reduced frequencies k = ω·b/V, b = half the reference chord "
                             "(>= 0, increasing, at least two)")
    parser.add_argument("--method", choices=METHODS, default=DEFAULT_METHOD,
                        help=f"aerodynamic model (default: {DEFAULT_METHOD})")
    add_formulation_argument(parser)
    parser.add_argument("--no-thickness", action="store_true",
                        help="switch off the thickness correction (eq. 23 / piston terms)")
    parser.add_argument("--modes", type=int, default=DEFAULT_MODES, metavar="N",
                        help=f"number of natural modes retained (default {DEFAULT_MODES})")
    parser.add_argument("--transfer", choices=("spline", "direct"), default="spline",
                        help="structure→aero transfer: infinite plate spline (eq. 29, "
                             "default) or the plate's shape functions")
    parser.add_argument("--aero-mesh", type=int, nargs=2, metavar=("NC", "NS"),
                        help="aerodynamic mesh divisions chordwise and spanwise "
                             "(default: the wing file's aero_mesh)")
    parser.add_argument("--piston-order", type=int, choices=(1, 3), default=3,
                        help="piston theory: order of the pressure polynomial kept (default 3)")
    parser.add_argument("--van-dyke", action="store_true",
                        help="piston theory: Van Dyke's C1 = M/β, C2 coefficients")
    parser.add_argument("-o", "--output", required=True, metavar="TABLE",
                        help="output table file (.npz); with several wings a directory "
                             "ending in '/', one table per wing named after its file "
                             "(DIR/WING.npz)")
    parser.add_argument("--workers", type=int, metavar="N",
                        help="run the sweep on a local Dask cluster of N worker processes "
                             "(one Mach number of one wing per task)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="run the sweep on the existing Dask cluster of this scheduler "
                             "(e.g. tcp://10.0.0.5:8786; workers need flutter_ros installed)")
    parser.add_argument("--threads", type=int, metavar="N",
                        help="threads of the direct BEM's assembly (default: Numba's, all "
                             "cores or NUMBA_NUM_THREADS; 1 per worker with --workers, the "
                             "workers' own with --scheduler); the table does not depend on it")
    parser.add_argument("--quiet", action="store_true", help="no progress display")


class _ProgressDisplay:
    """One updating line on a terminal, else a line every 10 % (at most every 2 s)."""

    def __init__(self, stream=None):
        self.stream = stream or sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.last = -1.0

    def __call__(self, done, total, mach, k, elapsed):
        self.show(f"qtable: {done}/{total}  M = {mach:g}  k = {k:g}", done, total, elapsed)

    def show(self, head, done, total, elapsed):
        """``head`` with the time elapsed and left, as the display's mode says."""
        remaining = elapsed / done * (total - done)
        text = f"{head}  {elapsed:.1f} s elapsed, ~{remaining:.0f} s left"
        if self.tty:
            self.stream.write("\r" + text + ("\n" if done == total else ""))
            self.stream.flush()
        elif done == total or (done * 10 // total != (done - 1) * 10 // total
                               and elapsed - self.last >= 2.0):
            self.last = elapsed
            print(text, file=self.stream, flush=True)


class _SweepProgressDisplay(_ProgressDisplay):
    """:class:`_ProgressDisplay` for a sweep: rows (tasks) done of all, the wing and Mach
    number of the last, time left."""

    def __call__(self, done, total, label, mach, elapsed):
        self.show(f"qtable: {done}/{total} Mach rows  {label} M = {mach:g}", done, total,
                  elapsed)


def outputs(args) -> dict:
    """The table file of each wing, by label: ``-o`` itself for one wing; for several,
    ``-o`` must name a directory (ending in '/') and each wing writes
    ``DIR/<wing file stem>.npz``. InputError when several wings are given without a
    directory, or two wings would write one file."""
    import os
    from pathlib import Path

    from solver_core.errors import InputError

    wings = list(args.wing)
    if len(wings) == 1:
        return {"--output": args.output}
    if not args.output.endswith(("/", os.sep)):
        raise InputError(f"--output = {args.output!r}: {len(wings)} wings make one table each: "
                         f"give a directory (ending in '/')")
    out: dict = {}
    by_path: dict = {}
    for wing in wings:
        path = args.output + Path(wing).stem + TABLE_SUFFIX
        if path in by_path:
            raise InputError(f"wing files {by_path[path]!r} and {wing!r} would both write "
                             f"{path!r}: rename one")
        by_path[path] = wing
        out[f"--output (table of {wing})"] = path
    return out


def run(args) -> int:
    from solver_core.coupling.table_builder import check_grid
    from solver_core.errors import InputError
    from solver_core.tables import save_table
    from solver_core.wing import load_wing
    from solver_core.wing.definition import MAX_AERO_DIVISIONS

    if args.modes < 1:
        raise InputError(f"--modes = {args.modes}: must be >= 1")
    if args.threads is not None:
        import numba

        most = numba.config.NUMBA_NUM_THREADS
        if not 1 <= args.threads <= most:
            raise InputError(f"--threads = {args.threads}: must be between 1 and {most} "
                             "(NUMBA_NUM_THREADS)")
        numba.set_num_threads(args.threads)
    # refuse a bad grid or mesh before the structural solve, not after it
    check_mesh_counts("--aero-mesh", args.aero_mesh, MAX_AERO_DIVISIONS)
    check_grid("mach", args.mach, minimum=1.0, strict_min=True, min_count=1)
    check_grid("reduced_frequency", args.k, minimum=0.0, strict_min=False, min_count=2)
    from solver_core.coupling.table_builder import plan_qtable
    from solver_core.coupling.table_sweep import check_cluster_options
    from solver_core.structure.wing_model import wing_modes

    check_cluster_options(args.workers, args.scheduler)
    on_cluster = args.workers is not None or bool(args.scheduler)
    targets = list(outputs(args).values())
    start = time.perf_counter()
    options = ({"order": args.piston_order, "van_dyke": args.van_dyke}
               if args.method == "piston" else {"formulation": args.bem_formulation})
    if args.aero_mesh is not None:
        options |= {"n_chord": args.aero_mesh[0], "n_span": args.aero_mesh[1]}
    threads = args.threads if args.threads is not None else (1 if args.workers else None)
    plans = []
    for wing_file in args.wing:
        from pathlib import Path

        wing = load_wing(wing_file)
        modal = wing_modes(wing, args.modes)
        if not args.quiet:
            print(f"qtable: {wing.name}: {args.modes} modes "
                  f"({', '.join(f'{f:.1f}' for f in modal.frequencies_hz)} Hz), "
                  f"{args.method}{'' if args.no_thickness else ' + thickness'}, "
                  f"{len(args.mach)} Mach × {len(args.k)} k", file=sys.stderr)
        plans.append(plan_qtable(wing, modal, args.mach, args.k, method=args.method,
                                 thickness=not args.no_thickness, n_modes=args.modes,
                                 transfer=args.transfer, aero_options=dict(options),
                                 description=f"flutter-core qtable {wing_file}",
                                 label=Path(wing_file).name,
                                 threads=threads if on_cluster else None))
    from solver_core.coupling.table_sweep import table_rows

    rows = table_rows(plans, workers=args.workers, scheduler=args.scheduler, start=start,
                      point_progress=None if args.quiet else _ProgressDisplay(),
                      row_progress=None if args.quiet else _SweepProgressDisplay(),
                      announce=None if args.quiet else
                      lambda text: print(f"qtable: {text}", file=sys.stderr))
    # every table once every row is done: a failed sweep writes none
    tables = [p.table(r) for p, r in zip(plans, rows)]
    for table, target in zip(tables, targets):
        path = save_table(table, target)
        if not args.quiet:
            print(f"qtable: wrote {path} ({time.perf_counter() - start:.1f} s)", file=sys.stderr)
    return 0
