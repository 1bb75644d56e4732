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
