"""Q table of a simply supported square panel in first-order piston theory, flow on one side.

Modes w_m = sin(mπx/a) sin(πy/a), m = 1..n; Δp = −(2q/β)(w_x + w_t/V), so with k on the
semichord b = a/2 (w_t/V = i(k/b) w):

    Q_ij(k) = (2/β)·S_ij + ik·(−2/(βb))·(a²/4)·δ_ij,
    S_ij = −(a/2)·i·j·2/(i² − j²) for i + j odd (0 otherwise),

from ∫₀ᵃ sin(iπx/a) cos(jπx/a) dx = (a/π)·i·(1 − (−1)^{i+j})/(i² − j²) and
∫₀ᵃ sin²(πy/a) dy = a/2. Modal mass ρ_s t a²/4, stiffness D (π/a)⁴ (m² + 1)² a²/4. The
flutter parameter λ = 2qa³/(βD) of this system tends to 512.6 (Dowell 1975) as μ/M → 0.
Used by test_flutter_panel.py (the reference case) and bench/bench_flutter.py (its load).
"""
import numpy as np

from solver_core.tables import QTable

__all__ = ["panel_table", "bending_stiffness"]


def bending_stiffness(thick, young, poisson):
    """Plate bending stiffness D = E t³ / (12 (1 − ν²)), N·m."""
    return young * thick**3 / (12 * (1 - poisson**2))


def panel_table(n_modes, machs, ks, *, side, thick, young, poisson, rho_plate, metadata=None):
    """The QTable of the module docstring over ``machs`` × ``ks`` (SI)."""
    m = np.arange(1, n_modes + 1)
    b = side / 2
    mass = np.eye(n_modes) * rho_plate * thick * side**2 / 4
    stiff = np.diag(bending_stiffness(thick, young, poisson) * (np.pi / side) ** 4
                    * (m**2 + 1) ** 2 * side**2 / 4)
    shape = np.zeros((n_modes, n_modes))
    for i in m:
        for j in m:
            if (i + j) % 2:
                shape[i - 1, j - 1] = -(side / 2) * i * j * 2 / (i * i - j * j)
    Q = []
    for mach in machs:
        beta = np.sqrt(mach**2 - 1)
        Q.append([(2 / beta) * shape - 1j * k * (2 / (beta * b)) * np.eye(n_modes) * side**2 / 4
                  for k in ks])
    fn = np.sqrt(np.diag(stiff) / np.diag(mass)) / (2 * np.pi)
    return QTable(np.asarray(machs, float), np.asarray(ks, float), np.array(Q), mass, stiff,
                  np.zeros((n_modes, n_modes)), b, fn, "piston", False,
                  metadata=metadata or {})
