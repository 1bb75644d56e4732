"""The paper's Fig. 5 case: rectangular wing oscillating in the bending mode of eq. 35.

    .venv/bin/python bench/fig5_bending.py [--out docs/fig5_bending.png] [--n 10 20]

M = 1.3, k = ω l / U = 0.2 with l the semichord (our b_ref); full-span aspect ratio 3
(the wing of Lessing, Troutman & Menees 1960, NASA TN D-344, as we read the paper's source);
mode z(η) = 0.18043 η + 1.70255 η² − 1.13688 η³ + 0.25387 η⁴, η = 2y/span, scaled to a tip
amplitude of one semichord, so ΔC_p is per unit h_tip/b. Plots |ΔC_p| and its phase along the
chord at η = 0.2, 0.5, 0.8 for BEM meshes n × n (the paper used 10 × 10), with, at each
station, the 2-D oscillating-airfoil solution (Garrick & Rubinow; Miles' form) for a plunge of
the local amplitude: exact only where the spanwise variation of the mode inside the
fore-cone is negligible, so an independent check near the root and a 3-D measure outboard.
Prints the differences.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
from scipy import integrate, special

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from solver_core.aero.bem.model import BemAeroModel  # noqa: E402
from solver_core.aero.bem.pressure import row_lifting_pressure  # noqa: E402
from solver_core.wing import (AeroMeshDensity, Material, Planform, StructuralMeshDensity,  # noqa: E402
                              ThicknessDistribution, WingDefinition)

MODE = (0.18043, 1.70255, -1.13688, 0.25387)
MACH, K = 1.3, 0.2
STATIONS = (0.2, 0.5, 0.8)


def mode(eta):
    return sum(c * eta ** (p + 1) for p, c in enumerate(MODE))


def strip_reference(x, h, mach, omega_over_u):
    """2-D ΔC_p(x) of a plate plunging with amplitude h (Garrick–Rubinow, Miles' form)."""
    beta = math.sqrt(mach * mach - 1.0)
    a, b = mach * omega_over_u / beta ** 2, mach * mach * omega_over_u / beta ** 2
    psi = 1j * omega_over_u * h
    g = lambda s: special.j0(a * s) * np.exp(-1j * b * s)
    out = []
    for xv in x:
        ig = (integrate.quad(lambda s: g(s).real, 0, xv)[0]
              + 1j * integrate.quad(lambda s: g(s).imag, 0, xv)[0])
        out.append(-4.0 * psi / beta * (1j * omega_over_u * ig + g(xv)))
    return np.array(out)


def wing(n):
    c = 1.0
    return WingDefinition(
        name="fig5", planform=Planform(c, c, 1.5 * c, 0.0),
        thickness=ThicknessDistribution("double_wedge", 0.01, {"thickness_ratio": 0.01,
                                                               "max_thickness_position": 0.5}),
        material=Material(7e10, 0.3, 2700.0), root_condition="clamped",
        structural_mesh=StructuralMeshDensity(4, 4), aero_mesh=AeroMeshDensity(n, n),
        reference_chord=c)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "docs" / "fig5_bending.png"))
    parser.add_argument("--n", type=int, nargs="+", default=[10, 20])
    args = parser.parse_args()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    b = 0.5
    fig, axes = plt.subplots(2, len(STATIONS), figsize=(12, 6.5), sharex=True)
    for n in args.n:
        w = wing(n)
        model = BemAeroModel(w, thickness=False)
        x, y = model.points[:, 0], model.points[:, 1]
        eta = y / w.planform.semispan
        z = b * mode(eta)
        phi = model.potential(MACH, K, b, z, np.zeros_like(z))[:, 0]
        ys, x_mid, dcp = row_lifting_pressure(model.mesh, phi, K / b)
        for col, station in enumerate(STATIONS):
            j = int(np.argmin(np.abs(ys / w.planform.semispan - station)))
            d = dcp[j] / (b / b)                 # per unit h_tip / b
            axes[0, col].plot(x_mid[j], np.abs(d), "o-", ms=3, label=f"BEM {n}x{n}")
            axes[1, col].plot(x_mid[j], np.degrees(np.angle(d)), "o-", ms=3, label=f"BEM {n}x{n}")
            ref = strip_reference(x_mid[j], b * mode(ys[j] / w.planform.semispan), MACH, K / b)
            diff = np.abs(d - ref).max() / np.abs(ref).max()
            print(f"n = {n:3d}  eta = {ys[j] / w.planform.semispan:.3f}: max|dCp - dCp_2D| / "
                  f"max|dCp_2D| = {diff:.3f}")
            if n == args.n[-1]:
                xs = np.linspace(0.01, 0.99, 60)
                ref = strip_reference(xs, b * mode(ys[j] / w.planform.semispan), MACH, K / b)
                axes[0, col].plot(xs, np.abs(ref), "k--", lw=1, label="2-D strip (G-R)")
                axes[1, col].plot(xs, np.degrees(np.angle(ref)), "k--", lw=1,
                                  label="2-D strip (G-R)")
            axes[0, col].set_title(f"eta = {ys[j] / w.planform.semispan:.2f}")
    for ax in axes[1]:
        ax.set_xlabel("x / c")
    axes[0, 0].set_ylabel("|dCp| per unit h_tip/b")
    axes[1, 0].set_ylabel("phase (deg)")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Rectangular wing, A = 3, bending mode eq. 35, M = 1.3, k = omega*b/U = 0.2")
    fig.tight_layout()
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
