"""Instabilities that start where the solver cannot see them must not read as "no flutter".

One DOF: M = 1, K = (2π·10)², B = 1 N·s/m, b = 1 m, Q = i·k·0.5 on k ∈ {0, 0.25, 0.5}, ρ = 1.
The p-k root is inside the table only for V >= bω/k_max = 125.7 m/s, and there its damping is
g ≈ (ρbV·0.5/2 − B)/(Mω) > 0 (negative aerodynamic damping larger than B): unstable
wherever it can be evaluated. The K method ignores B, and its g = ρb²·0.25/k > 0 everywhere.
"""
import numpy as np
import pytest

from solver_core.flutter import find_flutter
from solver_core.tables import QTable

OMEGA = 2 * np.pi * 10.0


def one_dof(damping=1.0):
    ks = np.array([0.0, 0.25, 0.5])
    Q = np.array([[1j * k * 0.5 * np.ones((1, 1)) for k in ks]])
    return QTable([0.0], ks, Q, np.eye(1), np.array([[OMEGA**2]]), np.array([[damping]]), 1.0, [10.0],
                  "nastran", False)


def test_pk_root_entering_the_table_unstable_is_flagged():
    res = find_flutter(one_dof(), 0.0, 1.0, speed_range=(50.0, 1500.0))
    assert not res.converged and res.flutter_speed is None
    assert "becomes evaluable" in res.message and "already unstable" in res.message
    v_enter = float(res.message.split("only at ")[1].split(" m/s")[0])
    assert OMEGA / 0.5 <= v_enter < 1.2 * OMEGA / 0.5
    assert 0 in res.unevaluated_roots and res.unevaluated_roots[0][1] < OMEGA / 0.5


def test_pk_unstable_at_the_lowest_speed_is_flagged():
    res = find_flutter(one_dof(), 0.0, 1.0, speed_range=(130.0, 1500.0))
    assert not res.converged and "already at the lowest speed searched" in res.message


@pytest.mark.parametrize("lo", [50.0, 130.0])
def test_k_method_unstable_on_entering_the_range_is_flagged_and_b_is_named(lo):
    res = find_flutter(one_dof(), 0.0, 1.0, method="k", speed_range=(lo, 1500.0))
    assert not res.converged and res.flutter_speed is None
    assert "where it enters the searched range" in res.message
    assert "modal_damping B is ignored by the K method" in res.message


def test_pk_stable_system_still_reports_no_flutter_with_unevaluated_roots_named():
    """With B large enough (B > ρbV·0.5/2 up to 1500 m/s) the root is stable: "no flutter",
    converged, and the speeds where it could not be evaluated are listed."""
    res = find_flutter(one_dof(damping=400.0), 0.0, 1.0, speed_range=(50.0, 1500.0))
    assert res.converged and res.flutter_speed is None
    assert "roots not evaluated" in res.message and res.unevaluated_roots[0][0] == pytest.approx(50.0)


def _bump_table(h, ks, damping):
    Q = np.array([[1j * k * h(k) * np.ones((1, 1)) for k in ks]])
    return QTable([0.0], ks, Q, np.eye(1), np.array([[OMEGA**2]]), np.array([[damping]]), 1.0, [10.0],
                  "nastran", False)


def _exact_neutral(h, damping, v_lo, v_hi):
    """One DOF: neutral where B = ρbV·h(k)/2 with k = bω₀/V (at c = 0 the frequency is ω₀)."""
    from scipy.optimize import brentq
    f = lambda v: 1.0 * 1.0 * v * h(OMEGA / v) / 2 - damping  # noqa: E731
    vs = np.linspace(v_lo, v_hi, 20001)
    i = int(np.argmax([f(v) > 0 for v in vs]))
    assert i > 0
    return brentq(f, vs[i - 1], vs[i], xtol=1e-12)


def test_steep_destabilising_bump_is_resolved():
    """Q^I/k with a triangular bump (half-width 10 % of k_c): the k iteration must converge on
    the steep flanks, and the neutral point matches the closed form."""
    kc, d = 0.3, 0.03
    h = lambda k: np.maximum(0.0, 1 - abs(k - kc) / d)  # noqa: E731
    ks = np.unique(np.concatenate([np.linspace(0.01, 1.0, 100), [kc - d, kc, kc + d]]))
    table = QTable([0.0], ks, np.array([[1j * k * h(k) * np.ones((1, 1)) for k in ks]]), np.eye(1),
                   np.array([[OMEGA**2]]), np.array([[0.5]]), 1.0, [10.0], "nastran", False,
                   metadata={"k_interpolation": "linear"})
    res = find_flutter(table, 0.0, 1.0, speed_range=(15.0, 500.0))
    assert res.converged
    assert res.flutter_speed == pytest.approx(_exact_neutral(h, 0.5, OMEGA / (kc + d), OMEGA / kc), rel=1e-6)


def test_hump_between_sweep_speeds_is_found_by_the_probe():
    """A smooth narrow bump whose unstable window lies between two sweep speeds: the sweep sees
    only a local maximum of g just below zero; the probe must find the crossing."""
    speeds = np.geomspace(15.0, 500.0, 36)
    v_peak = np.sqrt(speeds[20] * speeds[21])          # midway (geometrically) between two speeds
    kc = OMEGA / v_peak
    w = 0.03 * kc
    damping = 0.5
    amp = 1.02 * 2 * damping / v_peak                  # ρbV·h/2 exceeds B by 2 % at the peak only
    h = lambda k: amp * np.exp(-((k - kc) / w) ** 2)  # noqa: E731
    ks = np.linspace(0.01, 1.0, 400)
    table = _bump_table(h, ks, damping)
    from solver_core.flutter import PkSolver
    from solver_core.flutter.sweep import pk_sweep
    sweep = pk_sweep(PkSolver(table, 0.0, 1.0), speeds)
    assert all(np.all(s.damping[np.isfinite(s.damping)] < 0) for s in sweep)   # the grid misses it
    res = find_flutter(table, 0.0, 1.0, speed_range=(15.0, 500.0))
    assert res.converged and res.flutter_speed is not None
    assert res.flutter_speed == pytest.approx(_exact_neutral(h, damping, 0.9 * v_peak, v_peak), rel=1e-4)


def test_k_method_does_not_report_a_jump_of_g_as_a_root():
    """Q^I/k = +0.5 up to k = 0.3 and −0.5 two floating-point steps above it (linear in k):
    the K method's g = ρb²·(Q^I/k)/(2kM) flips from −0.83 to +0.83 with no k in between where
    |g − g_s| could be small, so there is no root of g = g_s to report, only a jump."""
    kc = 0.3
    ks = np.array([0.0, 0.1, kc, np.nextafter(np.nextafter(kc, 1.0), 1.0), 0.6, 1.0])
    slope = np.where(ks <= kc, 0.5, -0.5)
    Q = np.array([[1j * k * c * np.ones((1, 1)) for k, c in zip(ks, slope)]])
    table = QTable([0.0], ks, Q, np.eye(1), np.array([[OMEGA**2]]), np.zeros((1, 1)), 1.0, [10.0],
                   "nastran", False, metadata={"k_interpolation": "linear"})
    res = find_flutter(table, 0.0, 1.0, method="k", speed_range=(80.0, 1500.0))
    assert not res.converged and res.flutter_speed is None
    assert "jumps across g_s" in res.message and "not resolved" in res.message
