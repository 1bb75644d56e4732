"""``flutter-core matched``: matched-point flutter at a standard-atmosphere altitude.

    flutter-core matched TABLE.npz --altitude H [--method pk|k] [--damping G] [--json]

At altitude H (m, geometric; U.S. Standard Atmosphere 1976) the flight speed at Mach M is
M·a(H): the matched point is the Mach (within the table's Mach range) where the flutter
speed at (M, ρ(H)) equals it. Prints Mach, speed (m/s true and equivalent), frequency.
"""
from __future__ import annotations

from solver_core.cli import real_argument

from solver_core.cli.commands.flutter import add_solution_arguments

COMMAND = "matched"
HELP = "matched-point flutter Mach and speed at a standard-atmosphere altitude"
INPUTS = {"table": "Q table file"}


def add_arguments(parser) -> None:
    parser.add_argument("table", metavar="TABLE", help="Q table (.npz)")
    parser.add_argument("--altitude", type=real_argument, required=True, metavar="H", help="altitude, m")
    add_solution_arguments(parser)
    parser.add_argument("--json", action="store_true", help="machine-readable output on stdout")


def run(args) -> int:
    from solver_core.cli import emit_json
    from solver_core.flutter.matched import matched_flutter
    from solver_core.tables import QTableInterpolator, load_table

    from solver_core.errors import ConvergenceError

    try:
        res = matched_flutter(QTableInterpolator(load_table(args.table)), args.altitude,
                              method=args.method, structural_damping=args.damping)
    except ConvergenceError as exc:
        raise ConvergenceError(f"{args.table}: {exc}") from None
    if args.json:
        emit_json(res.to_dict())
    elif res.mach is None:
        print(f"no matched point at {args.altitude:g} m: {res.message}")
    else:
        print(f"matched flutter at {args.altitude:g} m: Mach {res.mach:.4f}, {res.flutter_speed:.2f} m/s "
              f"true ({res.equivalent_airspeed:.2f} m/s EAS), {res.flutter_frequency:.3f} Hz, "
              f"mode {res.critical_mode}")
    return 0
