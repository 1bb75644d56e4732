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

from solver_core.flutter import find_flutter
from solver_core.tables import QTable

SIDE, THICK, YOUNG, POISSON, RHO_PLATE, MACH = 1.0, 0.002, 70e9, 0.3, 2700.0, 5.0
BETA = np.sqrt(MACH**2 - 1)
D = YOUNG * THICK**3 / (12 * (1 - POISSON**2))
N_MODES = 6
B = SIDE / 2


def panel_table():
    m = np.arange(1, N_MODES + 1)
    mass = np.eye(N_MODES) * RHO_PLATE * THICK * SIDE**2 / 4
    stiff = np.diag(D * (np.pi / SIDE) ** 4 * (m**2 + 1) ** 2 * SIDE**2 / 4)
    Q0 = np.zeros((N_MODES, N_MODES))
    for i in m:
        for j in m:
            if (i + j) % 2:
                # −(2/β) ∫∫ φ_i ∂φ_j/∂x dA with ∫ sin²(πy/a) dy = a/2
                x_integral = (j * np.pi / SIDE) * (SIDE / np.pi) * i * 2 / (i * i - j * j)
                Q0[i - 1, j - 1] = -(2 / BETA) * (SIDE / 2) * x_integral
    Q1 = -(2 / (BETA * B)) * np.eye(N_MODES) * SIDE**2 / 4   # w_t/V = i(k/b) w
    ks = np.array([0.0, 1.0, 2.0])
    Q = np.array([[Q0 + 1j * k * Q1 for k in ks]])
    fn = np.sqrt(np.diag(stiff) / np.diag(mass)) / (2 * np.pi)
    return QTable([MACH], ks, Q, mass, stiff, np.zeros((N_MODES, N_MODES)), B, fn, "piston", False,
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
