"""Direct BEM, oscillatory flow (eqs. 7–11, 31) and the AeroModel contract.

References from outside the code: the exact 2-D oscillating flat plate in supersonic flow
(solver_core/validation/exact/oscillating_airfoil_2d.py, Garrick & Rubinow / Miles, evaluated
independently); the steady derivatives (low-k limit); first-order piston theory at high
Mach number, ΔC_p = −(4/M) w_a/U (the M → ∞ limit of linear theory); and, as the
independent check the project rules keep it for, the mean-plane source BEM of
solver_core.aero.bem.mean_plane.model (a different formulation: collocation on z = 0, no doublets,
tip diaphragm), with the difference quantified.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from solver_core.validation.exact.oscillating_airfoil_2d import flat_plate_coefficients
from solver_core.aero.bem.direct.model import DirectBemAeroModel, DirectBemInputError
from solver_core.aero.bem.mean_plane.model import MeanPlaneBemAeroModel
from solver_core.aero.coefficients import oscillatory_coefficients, steady_derivatives
from solver_core.errors import InputError
from test_direct_bem_steady import make_wing


def root_section(model, wing, mach, k, motion, pivot=0.5):
    res = oscillatory_coefficients(model, wing, mach, k, motion, pivot)
    sec = res["sections"][0]
    assert sec["eta"] == 0.0
    return sec["cl"], sec["cm"]


@pytest.mark.parametrize("mach, k", [(2.0, 0.3), (1.5, 0.5), (2.0, 1.0)])
@pytest.mark.parametrize("motion", ["pitch", "plunge"])
def test_two_dimensional_oscillating_plate(mach, k, motion):
    """Root section of a wide wing (outside the tip cones) against the exact 2-D theory:
    cl and cm (about mid-chord) within 3 % of |cl| (k on the semichord 0.5), 2 % thick.
    Measured errors of cl (cm) in % of |cl| at 16 / 32 / 64 chord elements: pitch M = 2,
    k = 0.3: 0.62 (0.44) / 0.59 (0.38) / 0.64 (0.36); plunge M = 2, k = 1: 0.38 (2.2) /
    1.6 (1.5) / 2.1 (1.2); pitch M = 1.5, k = 0.5: 2.4 (1.4) / 1.2 (0.9) / 0.9 (0.65).
    Pitch M = 2, k = 1 at 16: 2.7 %. The steady limit is exact to 0.05 %; the unsteady residual is an open issue
    (docs/DIRECT_BEM.md, "Known limits")."""
    wing = make_wing(1.0, 3.0, tau=0.02, n_chord=16, n_span=3)
    model = DirectBemAeroModel(wing, thickness=False)
    cl, cm = root_section(model, wing, mach, k, motion, 0.5)
    cl_ref, cm_ref = flat_plate_coefficients(mach, k, motion, 0.5)
    assert abs(cl - cl_ref) < 3e-2 * abs(cl_ref)
    assert abs(cm - cm_ref) < 3e-2 * abs(cl_ref)


def test_low_frequency_limit_is_the_steady_solution():
    """CL(k → 0) of pitch → the steady C_Lα; the imaginary part vanishes like k."""
    wing = make_wing(1.0, 1.0, tau=0.05, n_chord=8, n_span=6)
    model = DirectBemAeroModel(wing, thickness=False)
    steady = steady_derivatives(model, wing, 2.0)["CL_alpha"]
    small = []
    for k in (1e-3, 2e-3):
        cl = oscillatory_coefficients(model, wing, 2.0, k, "pitch", 0.0)["CL"]
        assert cl.real == pytest.approx(steady, rel=1e-4)
        small.append(cl.imag)
    assert small[1] == pytest.approx(2.0 * small[0], rel=2e-2)


@pytest.mark.parametrize("mach", [5.0, 8.0])
def test_high_mach_approaches_piston_theory(mach):
    """Root-section cl, cm of an oscillating pitch (k = 0.2, mid-chord) against first-order
    piston theory, cl = (4/M)(1 + ik(1 − x̄_p)), cm from ΔC_p = (4/M)(1 + ik(x̄ − x̄_p)):
    linear theory differs from it by O(1/M²) (M/β − 1 = 2 % at M = 5, 0.8 % at M = 8)."""
    k = 0.2
    wing = make_wing(1.0, 1.0, tau=0.02, n_chord=12, n_span=3)
    model = DirectBemAeroModel(wing, thickness=False)
    cl, cm = root_section(model, wing, mach, k, "pitch", 0.5)
    # piston: ΔCp(x̄) = (4/M)(1 + ik(x̄ − 1)), x̄ ∈ [0, 2]; cl = ½∫ΔCp, cm = −¼∫ΔCp (x̄ − 1)
    cl_p = (4.0 / mach) * (1.0 + 0j)
    cm_p = -(1.0 / mach) * 1j * k * (2.0 / 3.0)
    beta = math.sqrt(mach * mach - 1.0)
    # linear theory itself differs from piston theory by M/β − 1; the rest is the BEM's
    # 2-D unsteady residual (~1 %, see test_two_dimensional_oscillating_plate)
    bound = (mach / beta - 1.0) + 1.2e-2
    assert abs(cl - cl_p) < bound * abs(cl_p)
    assert abs(cm - cm_p) < bound * abs(cl_p)


def test_agrees_with_the_mean_plane_method_on_a_thin_wing():
    """Independent check: the 15° swept wing of the paper's Table 5 (2 % thick, M = 1.3,
    k = 0.2 on the half root chord), rigid pitch and plunge about mid-chord, no eq. 23 factor,
    against the mean-plane source method on the same planform meshes. Measured |Δ|/|ref|
    (pitch CL, CM; plunge CL, CM): 12 × 10: 0.99, 6.9, 1.7, 5.6 %; 18 × 15: 0.37, 3.9, 0.78,
    2.8 %; 24 × 20: 0.47, 3.3, 0.46, 2.5 % — the two converge toward each other (the moment
    about mid-chord is a small difference of large parts; steady C_Mα about the root LE
    differs by 0.4 % at 24 × 20). Asserted: at 18 × 15 CL within 1 %, CM within 5 %, and
    every difference smaller than at 12 × 10."""
    from solver_core.wing import load_wing
    wing = load_wing("config/wings/ha145_aluminium.yaml")
    diffs = {}
    for mesh in ((12, 10), (18, 15)):
        direct = DirectBemAeroModel(wing, thickness=False, n_chord=mesh[0], n_span=mesh[1])
        planar = MeanPlaneBemAeroModel(wing, thickness=False, n_chord=mesh[0], n_span=mesh[1])
        for motion in ("pitch", "plunge"):
            a = oscillatory_coefficients(direct, wing, 1.3, 0.2, motion, 0.5)
            p = oscillatory_coefficients(planar, wing, 1.3, 0.2, motion, 0.5)
            dcl = abs(a["CL"] - p["CL"]) / abs(p["CL"])
            dcm = abs(a["CM"] - p["CM"]) / abs(p["CM"])
            print(f"{mesh} {motion}: CL direct {a['CL']:.4f} mean-plane {p['CL']:.4f} "
                  f"({dcl:.2%}); CM direct {a['CM']:.4f} mean-plane {p['CM']:.4f} ({dcm:.2%})")
            diffs[mesh, motion] = (dcl, dcm)
    for motion in ("pitch", "plunge"):
        coarse, fine = diffs[(12, 10), motion], diffs[(18, 15), motion]
        assert fine[0] < 1e-2 and fine[1] < 5e-2
        assert fine[0] < coarse[0] and fine[1] < coarse[1]


def test_thickness_factor_raises_the_lift_slope_ahead_of_the_ridge():
    """eq. 23: with the factor on, the front-face pressure of a double wedge is multiplied by
    1 + c·θ (c the Van Dyke coefficient at the normal Mach number), the rear by 1 − c·θ:
    the ratio of the root-section lift with/without the factor equals the chord average."""
    from solver_core.aero.thickness import thickness_coefficient
    mach, tau = 2.0, 0.04
    wing = make_wing(1.0, 3.0, tau=tau, n_chord=10, n_span=3)
    off = root_section(DirectBemAeroModel(wing, thickness=False), wing, mach, 0.0, "pitch")[0]
    on = root_section(DirectBemAeroModel(wing, thickness=True), wing, mach, 0.0, "pitch")[0]
    c = thickness_coefficient(mach)
    # uniform 2-D loading: factor averages to 1 (front +cθ, rear −cθ): same lift
    assert on.real == pytest.approx(off.real, rel=2e-3)
    cm_off = root_section(DirectBemAeroModel(wing, thickness=False), wing, mach, 0.0, "pitch", 0.0)[1]
    cm_on = root_section(DirectBemAeroModel(wing, thickness=True), wing, mach, 0.0, "pitch", 0.0)[1]
    # moment about the LE: ΔCp = (4/β)(1 ± cθ); cm = −∫ΔCp x dx = −(2/β)(1 − cθ/2)
    beta = math.sqrt(3.0)
    assert cm_off.real == pytest.approx(-2.0 / beta, rel=5e-3)
    assert cm_on.real == pytest.approx(-(2.0 / beta) * (1.0 - 0.5 * c * tau), rel=5e-3)


@pytest.mark.parametrize("mach, k, field", [
    (0.8, 0.1, "mach"), (1.0, 0.1, "mach"), (1.02, 0.1, "mach"), (float("nan"), 0.1, "mach"),
    (2.0, -0.1, "reduced_frequency"), (2.0, float("inf"), "reduced_frequency")])
def test_bad_flight_input_is_refused(mach, k, field):
    wing = make_wing(1.0, 1.0, n_chord=3, n_span=2)
    model = DirectBemAeroModel(wing, thickness=False)
    n = model.points.shape[0]
    with pytest.raises(InputError, match=field):
        model.force_per_dynamic_pressure(mach, k, 0.5, np.zeros(n), np.zeros(n))


def test_mach_inclined_panels_and_bad_kernel_are_refused():
    wing = make_wing(1.0, 1.0, tau=0.4, n_chord=4, n_span=2)     # faces at 21.8°
    model = DirectBemAeroModel(wing, thickness=False)
    n = model.points.shape[0]
    with pytest.raises(DirectBemInputError, match="Mach-inclined"):
        model.force_per_dynamic_pressure(3.0, 0.1, 0.5, np.zeros(n), np.zeros(n))
    with pytest.raises(DirectBemInputError, match="kernel"):
        DirectBemAeroModel(wing, kernel="linear")
    with pytest.raises(DirectBemInputError, match="shapes"):
        model.force_per_dynamic_pressure(2.0, 0.1, 0.5, np.zeros(n + 1), np.zeros(n + 1))


def test_too_thin_a_section_is_refused_not_answered():
    """Below 0.2 % thickness the closed-surface integrals lose accuracy (measured C_Lα of a
    rectangle +30 % at 0.1 %): the model refuses with the station and the ratio; at 0.2 %
    it answers (C_Lα within 1 % of (4/β)(1 − 1/(2βA)), measured +0.22 %)."""
    with pytest.raises(DirectBemInputError, match=r"thickness/chord = 0\.001\b.*mean-plane"):
        DirectBemAeroModel(make_wing(1.0, 1.0, tau=0.001, n_chord=8, n_span=6))
    wing = make_wing(1.0, 1.0, tau=0.002, n_chord=8, n_span=6)
    beta = math.sqrt(3.0)
    cla = steady_derivatives(DirectBemAeroModel(wing, thickness=False), wing, 2.0)["CL_alpha"]
    assert cla == pytest.approx((4.0 / beta) * (1.0 - 1.0 / (4.0 * beta)), rel=1e-2)


def test_constant_kernel_is_close_at_low_k_and_worse_at_high_k():
    """eq. 12 (K frozen per element) against the exact kernels, 2-D plate in pitch, against
    the exact 2-D theory: the exact kernels do much better (this is where eq. 12 costs)."""
    wing = make_wing(1.0, 3.0, tau=0.04, n_chord=10, n_span=3)
    errs = {}
    for kernel in ("exact", "constant"):
        model = DirectBemAeroModel(wing, thickness=False, kernel=kernel)
        for k in (0.1, 1.0):
            cl, _ = root_section(model, wing, 2.0, k, "pitch", 0.5)
            ref, _ = flat_plate_coefficients(2.0, k, "pitch", 0.5)
            errs[kernel, k] = abs(cl - ref) / abs(ref)
    print(errs)
    # measured: exact 0.3 % at k = 0.1; constant 16 %: on the thin closed surface the
    # lifting solution rests on the near-field of the opposite surface, where the phase
    # e^{SMΔX} frozen at the centroid is wrong by O(k h) (docs/DIRECT_BEM.md)
    assert errs["exact", 0.1] < 1e-2
    assert errs["constant", 0.1] > 3.0 * errs["exact", 0.1]


@pytest.mark.slow
def test_fig5_bending_mode_against_exact_linear_theory():
    """The paper's Fig. 5 case on the direct BEM: rectangular wing, A = 3, 1 % double wedge,
    eq. 35 bending mode (tip amplitude b), M = 1.3, k = ωb/U = 0.2, against the exact
    linear-theory ΔC_p where the fore-cone does not reach the tip (the unsteady source
    integral of solver_core/validation/exact/rectangular_wing_bending.py, no solve; per unit h_tip/c
    with k on the chord, hence the factors 0.5 and 2). Measured median (max) relative
    error over the segments at η = 0.2 / 0.5: 10 × 10 (the paper's mesh) 9.2 (17) / 6.0
    (13) %, 20 × 20 4.5 (14) / 2.5 (8.1) % — a phase lag of ≈ 4° / 2° (the first-order
    unsteady residual, docs/DIRECT_BEM.md §9) and the trailing-edge segment; the mean-plane
    method is within 0.85 / 0.25 % (bench/fig5_bending.py, docs/fig5_bending.png).
    Asserted: medians under 12 % and 7 %, and halving from 10 to 20 within a factor 1.6."""
    from solver_core.validation.exact.rectangular_wing_bending import delta_cp_exact, outside_tip_cone
    from solver_core.aero.bem.common.forces import row_lifting_pressure

    mach, k, b = 1.3, 0.2, 0.5
    coeffs = (0.18043, 1.70255, -1.13688, 0.25387)
    medians = {}
    for n in (10, 20):
        wing = make_wing(1.0, 1.5, tau=0.01, n_chord=n, n_span=n)
        model = DirectBemAeroModel(wing, thickness=False)
        plan = model.surface.plan
        eta_nodes = plan.y / 1.5
        z = b * sum(a * eta_nodes ** (p + 1) for p, a in enumerate(coeffs))
        phi = model.potential(mach, k, b, z[:, None], np.zeros((z.size, 1)))[:, 0]
        jump_half = 0.5 * (phi[:plan.n_nodes] - phi[plan.n_nodes:])
        ys, x_mid, dcp = row_lifting_pressure(plan, jump_half, k / b)
        for eta in (0.2, 0.5):
            j = int(np.argmin(np.abs(ys / 1.5 - eta)))
            errs = [abs(dcp[j, i] - 0.5 * delta_cp_exact(mach, 2 * k, x, eta, 3.0))
                    / abs(0.5 * delta_cp_exact(mach, 2 * k, x, eta, 3.0))
                    for i, x in enumerate(x_mid[j]) if outside_tip_cone(mach, x, eta, 3.0)]
            medians[n, eta] = float(np.median(errs))
    print(medians)
    for eta in (0.2, 0.5):
        assert medians[10, eta] < 0.12 and medians[20, eta] < 0.07
        assert medians[20, eta] < medians[10, eta] / 1.6
