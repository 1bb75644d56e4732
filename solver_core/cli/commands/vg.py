"""``flutter-core vg``: V-g and V-f diagrams (p-k), every mode tracked and labelled.

    flutter-core vg TABLE.npz|WING.yaml --mach M --density RHO --plot FILE.png [--csv FILE.csv]
        [--damping G] [--speed-range LO HI] [--n-speeds N]

Roots are followed speed by speed and paired by eigenvector correlation (MAC), so a label
stays with its mode through frequency crossings. The CSV holds one row per speed:
speed (m/s), then g and f (Hz) of each mode; NaN where a root left the table's k range.
"""
from __future__ import annotations

from solver_core.cli.commands.flutter import add_source_arguments

COMMAND = "vg"
HELP = "V-g and V-f diagrams (p-k) with every mode tracked and labelled"


def add_arguments(parser) -> None:
    add_source_arguments(parser)
    parser.add_argument("--mach", type=float, required=True, metavar="M", help="Mach number")
    parser.add_argument("--density", type=float, required=True, metavar="RHO", help="air density, kg/m³")
    parser.add_argument("--plot", metavar="FILE.png", help="write the V-g / V-f figure")
    parser.add_argument("--csv", metavar="FILE.csv", help="write the numbers")
    parser.add_argument("--damping", type=float, default=0.0, metavar="G", help="structural damping g")
    parser.add_argument("--speed-range", type=float, nargs=2, metavar=("LO", "HI"),
                        help="true airspeeds, m/s (default from the table's k range)")
    parser.add_argument("--n-speeds", type=int, default=80, metavar="N", help="speeds (default 80)")


def run(args) -> int:
    import numpy as np

    from solver_core.fileio import atomic_write

    from solver_core.errors import InputError
    from solver_core.flutter import PkSolver, find_flutter
    from solver_core.flutter.flutter_point import _check_range, default_speed_range, pk_sweep

    if not args.plot and not args.csv:
        raise InputError("vg: give --plot FILE.png and/or --csv FILE.csv")
    if args.n_speeds < 2:
        raise InputError(f"--n-speeds = {args.n_speeds}: must be >= 2")
    interp = load_source_for(args)
    solver = PkSolver(interp, args.mach, args.density, structural_damping=args.damping)
    lo, hi = default_speed_range(solver) if args.speed_range is None else _check_range(args.speed_range)
    speeds = np.linspace(lo, hi, args.n_speeds)
    states = pk_sweep(solver, speeds)
    ok = np.array([s.status == 0 for s in states])
    g = np.where(ok, np.array([s.damping for s in states]), np.nan)
    f = np.where(ok, np.array([s.frequency_hz for s in states]), np.nan)
    res = find_flutter(interp, args.mach, args.density, structural_damping=args.damping, speed_range=(lo, hi))
    n = solver.n
    fn = interp.table.natural_frequencies_hz
    labels = [f"mode {i} ({fn[i]:.2f} Hz)" for i in range(n)]
    if args.csv:
        header = "speed_m_s," + ",".join(f"g_mode{i},f_hz_mode{i}" for i in range(n))
        data = np.column_stack([speeds] + [c for i in range(n) for c in (g[:, i], f[:, i])])
        atomic_write(args.csv, lambda p: np.savetxt(p, data, delimiter=",", header=header, comments=""))
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, (ax_g, ax_f) = plt.subplots(2, 1, sharex=True, figsize=(8, 8))
        for i in range(n):
            line, = ax_g.plot(speeds, g[:, i], label=labels[i])
            ax_f.plot(speeds, f[:, i], color=line.get_color())
        ax_g.axhline(0.0, color="k", lw=0.8)
        if res.flutter_speed is not None:
            for ax in (ax_g, ax_f):
                ax.axvline(res.flutter_speed, color="r", ls="--", lw=0.8)
            ax_g.set_title(f"M = {args.mach:g}, ρ = {args.density:g} kg/m³: flutter at "
                           f"{res.flutter_speed:.1f} m/s, {res.flutter_frequency:.2f} Hz (mode {res.critical_mode})")
        else:
            ax_g.set_title(f"M = {args.mach:g}, ρ = {args.density:g} kg/m³: no flutter in range")
        ax_g.set_ylabel("damping g = 2 Re s / Im s  (< 0: stable)")
        ax_f.set_ylabel("frequency (Hz)")
        ax_f.set_xlabel("true airspeed V (m/s)")
        ax_g.legend(fontsize=8, loc="best")
        fig.tight_layout()
        atomic_write(args.plot, lambda p: fig.savefig(p, format="png", dpi=110))
        plt.close(fig)
    print(f"vg: {n} modes, {len(speeds)} speeds {lo:.1f}..{hi:.1f} m/s; "
          + ("no flutter" if res.flutter_speed is None else f"flutter {res.flutter_speed:.2f} m/s"))
    return 0


def load_source_for(args):
    from solver_core.cli.commands.flutter import load_source
    return load_source(args, [args.mach])
