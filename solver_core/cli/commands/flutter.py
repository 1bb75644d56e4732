"""``flutter-core flutter``: flutter and divergence speed of a Q table (or a wing) at one flight point.

    flutter-core flutter TABLE.npz|WING.yaml --mach M --density RHO [--method pk|k]
        [--damping G] [--speed-range LO HI] [--json]

SI in and out: density kg/m³, speeds m/s true airspeed, frequency Hz. With a wing file a
Q table is built first at this one Mach (:func:`solver_core.coupling.table_builder.build_qtable`,
``--modes``, ``--aero``, ``--k``). ``--json`` prints flutter_speed, flutter_frequency,
critical_mode, reduced_frequency, divergence_speed (null where none in the searched
speed_range) and the rest of the result, plus ``n_modes`` (modes of the table) and
``truncation_change``: the relative change of the flutter speed when the table's two highest
modes are dropped (null where either solution has no flutter point), the check of the mode
count. The defaults (method, structural damping, speed range, modes) are the monitor's
(:mod:`solver_core.defaults`). Exit status 0, or 3 when the solution could not be
trusted (``converged`` false: e.g. a root already unstable at the lowest speed; the message
says why), 2 for bad input.
"""
from __future__ import annotations

from solver_core.cli import real_argument

from solver_core import defaults

COMMAND = "flutter"
HELP = "flutter speed, frequency and divergence speed at one Mach number and density"
INPUTS = {"source": "table or wing file"}

#: Reduced frequencies of a table built on the fly from a wing file.
DEFAULT_WING_K = (0.0, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.5, 0.8)


def add_source_arguments(parser) -> None:
    """The TABLE|WING.yaml argument and the options of building a table from a wing."""
    from solver_core.aero.registry import DEFAULT_METHOD, METHODS

    parser.add_argument("source", metavar="TABLE|WING.yaml",
                        help="Q table (.npz, from `qtable` or `import-nastran`) or wing definition")
    parser.add_argument("--modes", type=int, default=defaults.N_MODES, metavar="N",
                        help=f"wing files: modes retained (default {defaults.N_MODES})")
    parser.add_argument("--aero", choices=METHODS, default=DEFAULT_METHOD,
                        help=f"wing files: aerodynamic model of the table (default {DEFAULT_METHOD})")
    parser.add_argument("--no-thickness", action="store_true",
                        help="wing files: switch off the thickness correction")
    from solver_core.cli.commands.qtable import add_formulation_argument
    add_formulation_argument(parser)
    parser.add_argument("--k", type=real_argument, nargs="+", default=list(DEFAULT_WING_K), metavar="K",
                        help="wing files: reduced frequencies of the table built")


def add_arguments(parser) -> None:
    add_source_arguments(parser)
    parser.add_argument("--mach", type=real_argument, required=True, metavar="M", help="Mach number")
    parser.add_argument("--density", type=real_argument, required=True, metavar="RHO",
                        help="air density, kg/m³ (> 0)")
    add_solution_arguments(parser)
    parser.add_argument("--speed-range", type=real_argument, nargs=2, metavar=("LO", "HI"),
                        default=[defaults.SPEED_MIN, defaults.SPEED_MAX],
                        help=f"searched true airspeeds, m/s (default {defaults.SPEED_MIN:g} "
                             f"{defaults.SPEED_MAX:g}, the monitor's)")
    parser.add_argument("--json", action="store_true", help="machine-readable output on stdout")


def add_solution_arguments(parser) -> None:
    """--method and --damping, with the defaults the monitor uses."""
    parser.add_argument("--method", choices=("pk", "k"), default=defaults.FLUTTER_METHOD,
                        help=f"p-k or K method (eq. 33); default {defaults.FLUTTER_METHOD}")
    parser.add_argument("--damping", type=real_argument, default=defaults.STRUCTURAL_DAMPING,
                        metavar="G", help="structural damping g = 2ζ on every mode (default "
                                          f"{defaults.STRUCTURAL_DAMPING:g})")


def load_source(args, machs):
    """A QTableInterpolator from the table file, or from a table built for the wing at ``machs``."""
    from pathlib import Path

    from solver_core.errors import InputError
    from solver_core.input_file import require_regular_file
    from solver_core.tables import QTableInterpolator, load_table

    path = Path(args.source)
    # a directory or a device says so, not "not found"
    require_regular_file(path, what="table or wing file")
    if path.suffix.lower() not in (".yaml", ".yml"):
        return QTableInterpolator(load_table(path))
    from solver_core.coupling.table_builder import build_qtable
    from solver_core.structure.wing_model import wing_modes
    from solver_core.wing import load_wing

    if args.modes < 1:
        raise InputError(f"--modes = {args.modes}: must be >= 1")
    wing = load_wing(path)
    modal = wing_modes(wing, args.modes)
    options = {"formulation": args.bem_formulation} if args.aero == "bem" else {}
    table = build_qtable(wing, modal, list(machs), list(args.k), method=args.aero,
                         thickness=not args.no_thickness, n_modes=args.modes,
                         aero_options=options,
                         description=f"flutter-core {args.command} {args.source}")
    return QTableInterpolator(table)


def run(args) -> int:
    from solver_core.cli import emit_json
    from solver_core.flutter import find_flutter

    interp = load_source(args, [args.mach])
    res = find_flutter(interp, args.mach, args.density, method=args.method,
                       structural_damping=args.damping, speed_range=args.speed_range)
    n_modes = interp.table.n_modes
    change = truncation_change(interp.table, res, args)
    if args.json:
        emit_json({**res.to_dict(), "n_modes": n_modes, "truncation_change": change})
    else:
        lo, hi = res.speed_range
        if res.flutter_speed is None:
            print(f"no flutter in {lo:.1f}..{hi:.1f} m/s ({res.message})")
        else:
            print(f"flutter speed {res.flutter_speed:.3f} m/s, frequency {res.flutter_frequency:.4f} Hz, "
                  f"mode {res.critical_mode}, k = {res.reduced_frequency:.5f} ({res.method})")
        div = "none in range" if res.divergence_speed is None else f"{res.divergence_speed:.3f} m/s"
        print(f"divergence speed {div}; searched {lo:.3f}..{hi:.3f} m/s")
        check = ("" if change is None else
                 f"; without the top two modes the flutter speed changes by {100 * change:+.2f} %")
        print(f"{n_modes} modes{check}")
    return 0 if res.converged else 3


def truncation_change(table, result, args):
    """(V_f with the table's n − 2 lowest modes) / V_f − 1, or None (fewer than 3 modes, or no
    flutter point in either solution): how much the answer still depends on the mode count."""
    from solver_core.errors import FlutterCoreError
    from solver_core.flutter import find_flutter
    from solver_core.tables import QTableInterpolator

    if result.flutter_speed is None or table.n_modes < 3:
        return None
    try:
        fewer = find_flutter(QTableInterpolator(table.lowest_modes(table.n_modes - 2)),
                             args.mach, args.density, method=args.method,
                             structural_damping=args.damping, speed_range=args.speed_range)
    except FlutterCoreError:
        return None
    if fewer.flutter_speed is None:
        return None
    return float(fewer.flutter_speed / result.flutter_speed - 1.0)
