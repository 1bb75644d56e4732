"""The direct BEM's formulation options (solver_core/aero/bem/direct/formulation.py), each
toggled: it acts where docs/DIRECT_BEM.md (§2, §3, §10) says it acts, in the direction it
says, and the default is the choice closer to the closed form.

References from outside the code: Ackeret's 2-D plate (ΔC_p = 4α/β, moment about the
leading edge c_m = −2/β per rad); the rectangular wing C_Lα = (4/β)(1 − 1/(2βA)); the
supersonic-edged delta C_Lα = 4/β; the exact 2-D oscillating plate (Garrick & Rubinow,
solver_core/validation/exact/oscillating_airfoil_2d.py); linear theory's vanishing
potential jump at a streamwise side edge; and the derivation's statements that the
convective Green term is first order in S (nothing in steady flow) and the conormal term
O(t·α) (linear in the thickness).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from solver_core.aero.bem.direct import DirectBemAeroModel, DirectBemFormulation, DirectBemInputError
from solver_core.aero.coefficients import steady_derivatives
from solver_core.validation.exact.oscillating_airfoil_2d import flat_plate_coefficients
from test_direct_bem_steady import make_wing, pitch_potential
from test_direct_bem_unsteady import root_section

BETA_2 = math.sqrt(3.0)          # M = 2


def _lift_slope_error(model, wing, exact):
    return steady_derivatives(model, wing, 2.0)["CL_alpha"] / exact - 1.0


def test_tip_edge_closure_holds_the_tip_jump_and_lowers_the_tip_load():
    """Rectangle, M = 2, A = 2, 3 % thick, 8 × 6 (docs/DIRECT_BEM.md §3). Linear theory has no
    potential jump at a streamwise side edge, so the tip section carries the least lift:
    without the closure the tip nodes keep a jump and the tip section's lift rises (measured
    0.84 → 1.20 per rad, the 2-D value being 2.31), C_Lα +4.7 % against (4/β)(1 − 1/(2βA))
    instead of −0.47 %; the root section, outside the tip Mach cones, stays (measured change
    3e-7 relative, asserted 1e-5)."""
    wing = make_wing(1.0, 1.0, tau=0.03, n_chord=8, n_span=6)
    exact = (4.0 / BETA_2) * (1.0 - 1.0 / (2.0 * BETA_2 * 2.0))
    res = {}
    for closure in (True, False):
        model = DirectBemAeroModel(wing, thickness=False, tip_edge_closure=closure)
        steady = steady_derivatives(model, wing, 2.0)
        phi = pitch_potential(model, 2.0)
        plan = model.surface.plan
        tip, root = plan.node_of[-1, 1:-1], plan.node_of[0, 1:-1]
        res[closure] = dict(err=steady["CL_alpha"] / exact - 1.0,
                            tip=steady["sections"][-1]["cl_alpha"],
                            root=steady["sections"][0]["cl_alpha"],
                            jump=np.abs(phi[tip] - phi[plan.n_nodes + tip]).max()
                            / np.abs(phi[root] - phi[plan.n_nodes + root]).max())
    on, off = res[True], res[False]
    # the tip jump relative to the root's: held at zero, or kept at a fair part of it
    # (measured 0.4-1.0 times the 2-D value, §3)
    assert on["jump"] < 1e-10 and off["jump"] > 0.1
    assert off["tip"] > 1.2 * on["tip"]
    assert on["root"] == pytest.approx(off["root"], rel=1e-5)
    assert off["err"] > 0.03 and abs(on["err"]) < 1e-2 and abs(on["err"]) < abs(off["err"])


def test_midspan_collocation_is_the_one_that_keeps_a_thin_delta_lift():
    """Supersonic-edged delta (M = 2, Λ = 45°), 3 % thick, 8 × 8 (§3): collocating on the
    node lines puts the points on the spanwise kinks of the bilinear potential and the thin
    wing's lift comes out low (measured −6.5 %); half an element inboard, +0.65 %."""
    wing = make_wing(1.0, 1.0, tip=0.0, sweep_deg=45.0, tau=0.03, n_chord=8, n_span=8)
    midspan = _lift_slope_error(DirectBemAeroModel(wing, thickness=False), wing, 4.0 / BETA_2)
    node = _lift_slope_error(DirectBemAeroModel(wing, thickness=False, span_collocation="node"),
                             wing, 4.0 / BETA_2)
    assert node < -0.03
    assert abs(midspan) < 1e-2 and abs(midspan) < abs(node)


def test_convective_green_term_acts_only_in_unsteady_flow_and_the_derived_two_is_closer():
    """The term c·S·M·N_X·G·Φ (§2) is first order in S: with c = 0 the steady 2-D plate is
    the same to the last bit, the oscillating one is not. Against the exact oscillating plate
    (root section of a wide wing, 2 % thick, 16 chord elements) the derived c = 2 gives the
    closer lift (measured |Δcl|/|cl|: plunge M = 2, k = 1: 0.38 % against 4.7 %; pitch M = 2,
    k = 0.3: 0.62 % against 1.1 %); its moment is the farther one (§10)."""
    wing = make_wing(1.0, 3.0, tau=0.02, n_chord=16, n_span=3)
    derived = DirectBemAeroModel(wing, thickness=False)
    without = DirectBemAeroModel(wing, thickness=False, convective_coefficient=0.0)
    assert root_section(derived, wing, 2.0, 0.0, "pitch") == root_section(without, wing, 2.0, 0.0,
                                                                            "pitch")
    for mach, k, motion in ((2.0, 1.0, "plunge"), (2.0, 0.3, "pitch")):
        cl_ref, _ = flat_plate_coefficients(mach, k, motion, 0.5)
        cl_2 = root_section(derived, wing, mach, k, motion)[0]
        cl_0 = root_section(without, wing, mach, k, motion)[0]
        assert abs(cl_2 - cl_0) > 1e-3 * abs(cl_ref)
        assert abs(cl_2 - cl_ref) < abs(cl_0 - cl_ref)


def test_conormal_term_is_first_order_in_thickness_and_spoils_the_steady_moment():
    """The implicit conormal part −(M²/β²) N_X Φ_X of the boundary condition is O(t·α) (§2):
    kept, it moves the steady 2-D moment about the leading edge away from Ackeret's
    −2/β (measured −3.8 / −2.1 % at 4 / 2 % thickness, M = 2, 10 chord elements; dropped:
    +0.03 / +0.05 %), by an amount that halves with the thickness."""
    errors = {}
    for tau in (0.04, 0.02):
        wing = make_wing(1.0, 3.0, tau=tau, n_chord=10, n_span=3)
        for kept in (False, True):
            model = DirectBemAeroModel(wing, thickness=False, conormal_term=kept)
            cm = root_section(model, wing, 2.0, 0.0, "pitch", 0.0)[1]
            errors[tau, kept] = cm.real / (-2.0 / BETA_2) - 1.0
    for tau in (0.04, 0.02):
        assert abs(errors[tau, False]) < 2e-3 < abs(errors[tau, True])
    effect = {tau: errors[tau, True] - errors[tau, False] for tau in (0.04, 0.02)}
    assert 0.4 < effect[0.02] / effect[0.04] < 0.65


def test_free_term_one_half_is_the_smooth_point_value():
    """Every collocation point is a smooth point of the surface, where E = ½ (§3). The thin
    body's lift is the small remainder of the upper and lower equations (§9), so E off by
    10 % in either direction destroys the 2-D plate lift (measured +8900 % / −89 %), while
    ½ gives Ackeret's 4/β to 0.03 % (4 % thick, M = 2)."""
    wing = make_wing(1.0, 3.0, tau=0.04, n_chord=10, n_span=3)
    err = {}
    for e in (0.5, 0.45, 0.55):
        model = DirectBemAeroModel(wing, thickness=False, free_term=e)
        err[e] = root_section(model, wing, 2.0, 0.0, "pitch", 0.0)[0].real / (4.0 / BETA_2) - 1.0
    assert abs(err[0.5]) < 5e-3
    assert abs(err[0.45]) > 0.5 and abs(err[0.55]) > 0.5


def test_options_are_recorded_in_the_q_table_and_bad_ones_refused():
    """A table built with the direct BEM carries every formulation choice in its metadata
    (the defaults are the derivation's: c = 2, no conormal term, midspan points, the tip-edge
    closure, E = ½); a changed one shows; values outside their choices are refused."""
    from solver_core.coupling.table_builder import build_qtable
    from solver_core.structure.wing_model import wing_modes

    wing = make_wing(1.0, 1.0, tau=0.03, n_chord=3, n_span=2)
    modes = wing_modes(wing, 2)
    table = build_qtable(wing, modes, [2.0], [0.0, 0.1], n_modes=2,
                         aero_options={"n_chord": 3, "n_span": 2, "tip_edge_closure": False})
    assert table.metadata["formulation_options"] == {
        "convective_coefficient": 2.0, "conormal_term": False, "span_collocation": "midspan",
        "tip_edge_closure": False, "free_term": 0.5}
    assert DirectBemFormulation().tip_edge_closure is True
    for bad in ({"span_collocation": "corner"}, {"free_term": 0.0}, {"conormal_term": 1},
                {"convective_coefficient": float("nan")}):
        with pytest.raises(DirectBemInputError, match=next(iter(bad))):
            DirectBemAeroModel(wing, n_chord=3, n_span=2, **bad)
