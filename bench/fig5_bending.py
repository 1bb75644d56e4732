"""The paper's Fig. 5 case: rectangular wing oscillating in the bending mode of eq. 35.

    .venv/bin/python bench/fig5_bending.py [--out docs/fig5_bending.png] [--n 10 20]
                                           [--formulation direct mean-plane]

M = 1.3, k = ω l / U = 0.2 with l the semichord (our b_ref); full-span aspect ratio 3
(the wing of Lessing, Troutman & Menees 1960, NASA TN D-344, as we read the paper's source),
1 % double wedge; mode z(η) = 0.18043 η + 1.70255 η² − 1.13688 η³ + 0.25387 η⁴, η = 2y/span,
scaled to a tip amplitude of one semichord, so ΔC_p is per unit h_tip/b. Plots |ΔC_p| and its
phase along the chord at η = 0.2, 0.5, 0.8 for the direct BEM (the paper's method,
solid) and the mean-plane BEM (the independent check, dashed) on n × n meshes (the paper
used 10 × 10), with the exact linear-theory solution where the point's fore-cone does not
reach the tip (solver_core/validation/exact/rectangular_wing_bending.py: the unsteady source integral,
no solve) and the 2-D strip solution for the local amplitude (Garrick & Rubinow; exact only
where the mode's spanwise variation inside the fore-cone is negligible). Prints the
differences from the exact solution.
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

from solver_core.aero.bem.direct.model import DirectBemAeroModel  # noqa: E402
from solver_core.aero.bem.mean_plane.model import MeanPlaneBemAeroModel  # noqa: E402
from solver_core.aero.bem.common.forces import row_lifting_pressure  # noqa: E402
from solver_core.validation.exact.rectangular_wing_bending import (  # noqa: E402
    delta_cp_exact, outside_tip_cone)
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


def lifting_pressure(formulation: str, n: int):
    """(η of the rows, x_mid (rows, n), ΔC_p (rows, n)) per unit h_tip/b, one BEM solve."""
    b = 0.5
    w = wing(n)
    if formulation == "direct":
        model = DirectBemAeroModel(w, thickness=False)
        plan = model.surface.plan
        z = b * mode(plan.y / w.planform.semispan)
        phi = model.potential(MACH, K, b, z[:, None], np.zeros((z.size, 1)))[:, 0]
        # the planform routine takes the upper potential of an antisymmetric solution
        phi = 0.5 * (phi[:plan.n_nodes] - phi[plan.n_nodes:])
    else:
        model = MeanPlaneBemAeroModel(w, thickness=False)
        plan = model.mesh
        z = b * mode(model.points[:, 1] / w.planform.semispan)
        phi = model.potential(MACH, K, b, z, np.zeros_like(z))[:, 0]
    ys, x_mid, dcp = row_lifting_pressure(plan, phi, K / b)
    return ys / w.planform.semispan, x_mid, dcp


def exact_lifting_pressure(x, eta):
    """Exact linear theory per unit h_tip/b (the reference is per unit h_tip/c, k on c), or
    NaN where the fore-cone reaches the tip."""
    out = np.full(len(x), np.nan, complex)
    for i, xv in enumerate(x):
        if outside_tip_cone(MACH, float(xv), float(eta), 3.0):
            out[i] = 0.5 * delta_cp_exact(MACH, 2.0 * K, float(xv), float(eta), 3.0)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "docs" / "fig5_bending.png"))
    parser.add_argument("--n", type=int, nargs="+", default=[10, 20])
    parser.add_argument("--formulation", nargs="+", choices=("direct", "mean-plane"),
                        default=["direct", "mean-plane"])
    args = parser.parse_args()
    from solver_core.fileio import atomic_write
    from solver_core.output_paths import OutputPathError, check_output

    try:
        check_output(args.out, label="--out")     # before the solves, not after them
    except OutputPathError as exc:
        parser.error(str(exc))
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    b = 0.5
    fig, axes = plt.subplots(2, len(STATIONS), figsize=(13, 7), sharex=True)
    for formulation in args.formulation:
        style = "o-" if formulation == "direct" else "s--"
        for n in args.n:
            etas, x_mid, dcp = lifting_pressure(formulation, n)
            for col, station in enumerate(STATIONS):
                j = int(np.argmin(np.abs(etas - station)))
                d = dcp[j]
                label = f"{formulation} BEM {n}x{n}"
                axes[0, col].plot(x_mid[j], np.abs(d), style, ms=3, lw=1, label=label)
                axes[1, col].plot(x_mid[j], np.degrees(np.angle(d)), style, ms=3, lw=1,
                                  label=label)
                ref = exact_lifting_pressure(x_mid[j], etas[j])
                ok = np.isfinite(ref)
                if ok.any():
                    err = np.abs(d[ok] - ref[ok]) / np.abs(ref[ok])
                    print(f"{formulation:10s} n = {n:3d}  eta = {etas[j]:.2f}: |dCp - exact| / "
                          f"|exact| over {ok.sum()} segments outside the tip cone: median "
                          f"{np.median(err):.4f}, max {err.max():.4f}")
                else:
                    print(f"{formulation:10s} n = {n:3d}  eta = {etas[j]:.2f}: inside the tip cone"
                          " everywhere (no exact reference)")
    for col, station in enumerate(STATIONS):
        xs = np.linspace(0.01, 0.99, 50)
        ref = exact_lifting_pressure(xs, station)
        axes[0, col].plot(xs, np.abs(ref), "k-", lw=1.5, label="exact linear theory")
        axes[1, col].plot(xs, np.degrees(np.angle(ref)), "k-", lw=1.5,
                          label="exact linear theory")
        strip = strip_reference(xs, b * mode(station), MACH, K / b)
        axes[0, col].plot(xs, np.abs(strip), ":", color="grey", lw=1, label="2-D strip (G-R)")
        axes[1, col].plot(xs, np.degrees(np.angle(strip)), ":", color="grey", lw=1,
                          label="2-D strip (G-R)")
        axes[0, col].set_title(f"eta = {station:.2f}")
    for ax in axes[1]:
        ax.set_xlabel("x / c")
    axes[0, 0].set_ylabel("|dCp| per unit h_tip/b")
    axes[1, 0].set_ylabel("phase (deg)")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Rectangular wing, A = 3, bending mode eq. 35, M = 1.3, k = omega*b/U = 0.2")
    fig.tight_layout()
    atomic_write(args.out, lambda tmp: fig.savefig(tmp, format="png", dpi=110))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
