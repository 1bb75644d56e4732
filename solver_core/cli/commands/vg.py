"""``flutter-core vg``: V-g and V-f diagrams (p-k), every mode tracked and labelled.

    flutter-core vg TABLE.npz|WING.yaml --mach M --density RHO --plot FILE.png [--csv FILE.csv]
        [--damping G] [--speed-range LO HI] [--n-speeds N]

Roots are followed speed by speed and paired by eigenvector correlation (MAC), so a label
stays with its mode through frequency crossings. The CSV holds one row per speed:
speed (m/s), then g and f (Hz) of each mode; NaN where a root left the table's k range.
Speeds and axis limits: :mod:`solver_core.flutter.vg_diagram` (stated on the plot).
"""
from __future__ import annotations

from solver_core.cli import real_argument
from solver_core.cli.commands.flutter import add_source_arguments

from solver_core import defaults

COMMAND = "vg"
HELP = "V-g and V-f diagrams (p-k) with every mode tracked and labelled"
INPUTS = {"source": "table or wing file"}
OUTPUTS = ("csv", "plot")
EPILOG = ("Default speeds come from the table: from b·ω_min/k_max (the lowest in-vacuo mode at "
          "the table's highest k) to b·ω_max/k_max (the highest mode there), raised to 1.2 × the "
          "first flutter or divergence speed of the flutter search when that lies higher. The "
          "damping axis shows g clipped to [-0.5, 0.3] with g = 0 inside; the frequency axis "
          "runs from 0 to the highest tracked frequency. The plot states both.")


def add_arguments(parser) -> None:
    parser.epilog = EPILOG
    add_source_arguments(parser)
    parser.add_argument("--mach", type=real_argument, required=True, metavar="M", help="Mach number")
    parser.add_argument("--density", type=real_argument, required=True, metavar="RHO", help="air density, kg/m³")
    parser.add_argument("--plot", metavar="FILE.png", help="write the V-g / V-f figure")
    parser.add_argument("--csv", metavar="FILE.csv", help="write the numbers")
    parser.add_argument("--damping", type=real_argument, default=defaults.STRUCTURAL_DAMPING, metavar="G",
                        help=f"structural damping g (default {defaults.STRUCTURAL_DAMPING:g}, the "
                             "monitor's)")
    parser.add_argument("--speed-range", type=real_argument, nargs=2, metavar=("LO", "HI"),
                        help="true airspeeds, m/s, of the diagram and the flutter search (default "
                        "from the table's k range and mode frequencies, see below)")
    parser.add_argument("--n-speeds", type=int, default=80, metavar="N", help="speeds (default 80)")


def run(args) -> int:
    import numpy as np

    from solver_core.errors import InputError
    from solver_core.fileio import atomic_write
    from solver_core.flutter.vg_diagram import vg_diagram

    if not args.plot and not args.csv:
        raise InputError("vg: give --plot FILE.png and/or --csv FILE.csv")
    if not 2 <= args.n_speeds <= defaults.MAX_N_SPEEDS:
        raise InputError(f"--n-speeds = {args.n_speeds}: must be from 2 to {defaults.MAX_N_SPEEDS}")
    interp = load_source_for(args)
    diagram = vg_diagram(interp, args.mach, args.density, structural_damping=args.damping,
                         speed_range=args.speed_range, n_speeds=args.n_speeds)
    speeds, g, f = diagram.speeds, diagram.damping, diagram.frequency_hz
    n = g.shape[1]
    if args.csv:
        header = "speed_m_s," + ",".join(f"g_mode{i},f_hz_mode{i}" for i in range(n))
        data = np.column_stack([speeds] + [c for i in range(n) for c in (g[:, i], f[:, i])])
        atomic_write(args.csv, lambda p: np.savetxt(p, data, delimiter=",", header=header, comments=""))
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig = draw_vg(diagram, interp.table.natural_frequencies_hz, args.mach, args.density)
        atomic_write(args.plot, lambda p: fig.savefig(p, format="png", dpi=110))
        plt.close(fig)
    lo, hi = diagram.speed_range
    res = diagram.flutter
    print(f"vg: {n} modes, {len(speeds)} speeds {lo:.1f}..{hi:.1f} m/s; "
          + ("no flutter" if res.flutter_speed is None else f"flutter {res.flutter_speed:.2f} m/s"))
    return 0


def draw_vg(diagram, natural_frequencies_hz, mach: float, density: float):
    """The V-g (top) and V-f (bottom) figure of a :class:`VgDiagram`, axes set to its limits."""
    import matplotlib.pyplot as plt

    from solver_core.flutter.vg_diagram import DAMPING_BAND

    speeds, g, f = diagram.speeds, diagram.damping, diagram.frequency_hz
    res = diagram.flutter
    fig, (ax_g, ax_f) = plt.subplots(2, 1, sharex=True, figsize=(8, 8.4))
    for i in range(g.shape[1]):
        line, = ax_g.plot(speeds, g[:, i], label=f"mode {i} ({natural_frequencies_hz[i]:.2f} Hz)")
        ax_f.plot(speeds, f[:, i], color=line.get_color())
    ax_g.axhline(0.0, color="k", lw=0.8)
    if res.flutter_speed is not None:
        for ax in (ax_g, ax_f):
            ax.axvline(res.flutter_speed, color="r", ls="--", lw=0.8)
        ax_g.set_title(f"M = {mach:g}, ρ = {density:g} kg/m³: flutter at {res.flutter_speed:.1f} m/s, "
                       f"{res.flutter_frequency:.2f} Hz (mode {res.critical_mode})")
    elif res.converged:
        lo, hi = res.speed_range
        ax_g.set_title(f"M = {mach:g}, ρ = {density:g} kg/m³: no flutter in {lo:.4g}..{hi:.4g} m/s")
    else:
        ax_g.set_title(f"M = {mach:g}, ρ = {density:g} kg/m³: flutter search not converged "
                       "(flutter-core flutter says why)")
    ax_g.set_xlim(*diagram.speed_range)
    ax_g.set_ylim(*diagram.damping_limits)
    ax_f.set_ylim(*diagram.frequency_limits)
    ax_g.set_ylabel("damping g = 2 Re s / Im s  (< 0: stable)")
    ax_f.set_ylabel("frequency (Hz)")
    ax_f.set_xlabel("true airspeed V (m/s)")
    ax_g.legend(fontsize=8, loc="best")
    lo, hi = diagram.speed_range
    fig.text(0.01, 0.005, f"speeds {lo:.4g}..{hi:.4g} m/s: {diagram.speed_source}\ndamping axis: g "
             f"clipped to [{DAMPING_BAND[0]:g}, {DAMPING_BAND[1]:g}] (curves beyond it leave the plot)",
             fontsize=7, va="bottom")
    fig.tight_layout(rect=(0, 0.035, 1, 1))
    return fig


def load_source_for(args):
    from solver_core.cli.commands.flutter import load_source
    return load_source(args, [args.mach])
