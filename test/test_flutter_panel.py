"""Panel flutter of a simply supported square plate, first-order piston theory (Dowell).

Reference: λ_cr = 2 q a³ / (β D) ≈ 512.6 (Dowell, Aeroelasticity of Plates and Shells, 1975;
coalescence of the first two chordwise modes in the limit μ/M → 0). Included here: modes
w_m = sin(mπx/a) sin(πy/a), m = 1..6; the flow on one side only, Δp = −(2q/β)(w_x + w_t/V);
the w_t term (aerodynamic damping) is kept with a small mass ratio so the roots are damped
before coalescence, and the result is checked at two densities (the μ/M → 0 limit).
Generalized forces from the closed-form integrals (docs/FLUTTER.md, "panel"):
  ∫₀ᵃ sin(iπx/a) cos(jπx/a) dx = (a/π) i (1 − (−1)^{i+j}) / (i² − j²),  i ≠ j (0 for i = j).
"""
import numpy as np
import pytest

from solver_core.validation.exact import dowell_panel
from solver_core.flutter import find_flutter

SIDE, THICK, YOUNG, POISSON, RHO_PLATE, MACH = 1.0, 0.002, 70e9, 0.3, 2700.0, 5.0
BETA = np.sqrt(MACH**2 - 1)
D = dowell_panel.bending_stiffness(THICK, YOUNG, POISSON)
N_MODES = 6


def panel_table():
    return dowell_panel.panel_table(N_MODES, [MACH], [0.0, 1.0, 2.0], side=SIDE, thick=THICK,
                                    young=YOUNG, poisson=POISSON, rho_plate=RHO_PLATE,
                                    metadata={"case": "Dowell panel"})


@pytest.mark.parametrize("method", ["pk", "k"])
@pytest.mark.parametrize("density", [0.002, 0.01])
def test_dowell_panel_flutter_parameter(method, density):
    res = find_flutter(panel_table(), MACH, density, method=method, speed_range=(500.0, 20000.0),
                       n_speeds=40)
    assert res.converged and res.flutter_speed is not None, res.message
    lam = 2 * (0.5 * density * res.flutter_speed**2) * SIDE**3 / (BETA * D)
    assert lam == pytest.approx(512.6, rel=0.02)
    # coalescence of modes 1 and 2: the flutter frequency lies between their in-vacuo values
    fn = panel_table().natural_frequencies_hz
    assert fn[0] < res.flutter_frequency < fn[1]
    assert res.critical_mode in (0, 1)
