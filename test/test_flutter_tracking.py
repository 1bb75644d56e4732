"""Mode tracking: two roots cross in frequency without coalescing; MAC pairing follows them,
sorting by frequency would swap them."""
import numpy as np

from solver_core.flutter import PkSolver
from solver_core.flutter.sweep import pk_sweep
from solver_core.flutter.tracking import mac_matrix, match_modes
from solver_core.tables import QTable

B = 0.5
F1, F2 = 10.0, 12.0          # in-vacuo frequencies, Hz
STIFFENING = -40.0           # Q0[0, 0] < 0: mode 1 gains stiffness q·40 N/m per unit q
RHO = 1.0


def crossing_table():
    """Uncoupled modes: ω₁² = (K₁ + 40 q)/M₁ rises through ω₂ (exact crossing at
    q* = M₁(ω₂² − ω₁²)/40); different aerodynamic damping keeps the roots distinct."""
    Q0 = np.diag([STIFFENING, 0.0])
    Q1 = np.diag([-0.4, -0.1])
    ks = np.linspace(0.0, 20.0, 11)   # covers k = b ω / V over the whole sweep
    Q = np.array([[Q0 + 1j * k * Q1 for k in ks]])
    K = np.diag([(2 * np.pi * F1) ** 2, (2 * np.pi * F2) ** 2])
    return QTable([2.0], ks, Q, np.eye(2), K, np.zeros((2, 2)), B, np.array([F1, F2]), "piston", False)


def test_tracking_follows_modes_through_a_frequency_crossing():
    q_cross = ((2 * np.pi * F2) ** 2 - (2 * np.pi * F1) ** 2) / -STIFFENING
    v_cross = np.sqrt(2 * q_cross / RHO)
    speeds = np.linspace(0.3 * v_cross, 1.6 * v_cross, 30)
    states = pk_sweep(PkSolver(crossing_table(), 2.0, RHO), speeds)
    assert all(np.all(s.status == 0) for s in states)
    e1 = np.array([[1.0], [0.0]])
    tracked_mac = np.array([mac_matrix(e1, s.vectors)[0, 0] for s in states])
    assert np.all(tracked_mac > 0.999)        # root 0 is mode 1 all along
    f = np.array([s.frequency_hz for s in states])
    before, after = speeds < 0.95 * v_cross, speeds > 1.05 * v_cross
    assert np.all(f[before, 0] < f[before, 1]) and np.all(f[after, 0] > f[after, 1])
    # root 0's frequency follows the closed form sqrt((K1 + 40 q)/M1) up to aerodynamic damping
    q = 0.5 * RHO * speeds**2
    np.testing.assert_allclose(f[:, 0], np.sqrt((2 * np.pi * F1) ** 2 + 40 * q) / (2 * np.pi), rtol=2e-3)
    # sorting by frequency would have swapped the identities after the crossing
    sorted_first = [s.vectors[:, np.argmin(s.frequency_hz)][:, None] for s in states]
    sorted_mac = np.array([mac_matrix(e1, v)[0, 0] for v in sorted_first])
    assert np.all(sorted_mac[after] < 1e-3)


def test_match_modes_undoes_a_permutation():
    rng = np.random.default_rng(3)
    vecs = rng.normal(size=(5, 5)) + 1j * rng.normal(size=(5, 5))
    perm = np.array([3, 0, 4, 1, 2])
    noisy = vecs[:, perm] * np.exp(1j * rng.uniform(0, 6, 5)) + 1e-3 * rng.normal(size=(5, 5))
    order, mac = match_modes(vecs, noisy)
    np.testing.assert_array_equal(perm[order], np.arange(5))
    assert np.all(mac > 0.99)


def test_roots_outside_the_table_get_no_damping():
    """At a low speed the k of every root exceeds the table's k_max: flagged, damping NaN."""
    solver = PkSolver(crossing_table(), 2.0, RHO)
    k_max = crossing_table().reduced_frequency[-1]
    speed = 0.5 * B * 2 * np.pi * F1 / k_max          # k of mode 1 would be 2 k_max
    state = solver.roots(speed)
    assert np.all(state.status == 2)                   # ABOVE_TABLE
    assert np.all(np.isnan(state.damping))
