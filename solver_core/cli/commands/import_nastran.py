"""``flutter-core import-nastran``: Nastran OUTPUT4 modal matrices -> Q table.

    flutter-core import-nastran FILE.op4 --k K1 K2 ... (--refc C | --semichord B)
        [--mach M ...] [--units lbf-in-s|lbf-ft-s|N-m-s|N-mm-s] [--qhh NAME]
        [--order mach-major|k-major] [--regime subsonic|supersonic|mixed]
        [--k-interpolation linear|cubic] -o TABLE.npz

Reads KHH, MHH, BHH (if present) and QHHL (or QHH), one n×n block per MKAERO (Mach, k)
pair; the k and Mach lists and the reference chord come from the deck (MKAERO1, AERO REFC)
and must be given. Converted to SI (docs/QTABLE_FORMAT.md, "Nastran import"). Numbers are
read exactly (``nan``, ``inf`` refused by the parser) and each option has a physical range
(:mod:`solver_core.tables.nastran_op4`), reported with the value as typed.
Example (HA145B): --k 0.000001 0.001 0.05 0.1 0.2 0.5 1.0 --refc 131.232 --mach 0
"""
from __future__ import annotations

COMMAND = "import-nastran"
HELP = "import Nastran OUTPUT4 modal matrices (KHH, MHH, BHH, QHH/QHHL) into a Q table"
INPUTS = {"op4": "OUTPUT4 file"}
OUTPUTS = ("output",)


def add_arguments(parser) -> None:
    from solver_core.cli import real_argument
    from solver_core.tables.nastran_op4 import MACH_RANGE, REDUCED_FREQUENCY_RANGE, UNIT_SYSTEMS

    parser.add_argument("op4", metavar="FILE.op4", help="OUTPUT4 file (ASCII or binary)")
    parser.add_argument("--k", type=real_argument, nargs="+", required=True, metavar="K",
                        help="MKAERO reduced frequencies k = ω·REFC/(2V), in the file's block order "
                             f"({REDUCED_FREQUENCY_RANGE[0]:g} to {REDUCED_FREQUENCY_RANGE[1]:g})")
    parser.add_argument("--mach", type=real_argument, nargs="+", default=[0.0], metavar="M",
                        help=f"MKAERO Mach numbers (default 0; {MACH_RANGE[0]:g} to {MACH_RANGE[1]:g})")
    chord = parser.add_mutually_exclusive_group(required=True)
    chord.add_argument("--refc", type=real_argument, metavar="C",
                       help="AERO reference chord REFC (deck length unit; 1 mm to 1 km)")
    chord.add_argument("--semichord", type=real_argument, metavar="B",
                       help="reference semichord REFC/2 (deck length unit)")
    parser.add_argument("--units", choices=sorted(UNIT_SYSTEMS), default="lbf-in-s",
                        help="the deck's unit system (default lbf-in-s)")
    parser.add_argument("--qhh", metavar="NAME", help="aerodynamic matrix name (default QHHL, else QHH)")
    parser.add_argument("--order", choices=("mach-major", "k-major"), default="mach-major",
                        help="block order with several Mach numbers (default mach-major)")
    parser.add_argument("--regime", choices=("subsonic", "supersonic", "mixed"),
                        help="flow regime stored in the table (default from the Mach list)")
    parser.add_argument("--k-interpolation", choices=("linear", "cubic"), default="linear",
                        help="default interpolation in k of the table (linear, as Nastran's p-k)")
    parser.add_argument("--description", default="", help="free text stored in the table")
    parser.add_argument("-o", "--output", required=True, metavar="TABLE", help="output table (.npz)")


def run(args) -> int:
    from solver_core.tables import save_table
    from solver_core.tables.nastran_op4 import import_op4

    table = import_op4(args.op4, reduced_frequencies=args.k, mach=args.mach, reference_chord=args.refc,
                       semichord=args.semichord, units=args.units, qhh_name=args.qhh, order=args.order,
                       regime=args.regime, k_interpolation=args.k_interpolation,
                       description=args.description)
    path = save_table(table, args.output)
    print(f"import-nastran: {table.n_modes} modes, {table.mach.size} Mach × {table.reduced_frequency.size} k, "
          f"b = {table.semichord_ref:.4f} m, f = {', '.join(f'{f:.2f}' for f in table.natural_frequencies_hz)} Hz "
          f"-> {path}")
    return 0
