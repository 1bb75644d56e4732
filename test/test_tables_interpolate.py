"""Interpolation of Q inside a table, against closed-form values; refusal outside it."""
import numpy as np
import pytest

from solver_core.errors import InputError
from solver_core.tables import OutOfTableError, QTable, QTableInterpolator

# Two-mode typical section (plunge h, pitch θ about x_e, chord c), first-order piston theory
# Δp = −(4q/M)(w_x + w_t/V), w = h − (x − x_e)θ:  Q(M, k) = (Q0 + i k Q1) / M exactly,
# Q0 = −4[[0, −c], [0, c²/2 − x_e c]],  Q1 = −(4/b)[[c, −I1], [−I1, I2]] (see docs/FLUTTER.md).
C, XE = 1.0, 0.4
B = C / 2
I1 = C * C / 2 - XE * C
I2 = (C - XE) ** 3 / 3 + XE**3 / 3
Q0 = -4 * np.array([[0.0, -C], [0.0, I1]])
Q1 = -(4 / B) * np.array([[C, -I1], [-I1, I2]])


def piston_q(mach, k):
    return (Q0 + 1j * k * Q1) / mach


def smooth_q(mach, k):
    """A Q with genuine k dependence (not a polynomial) and the 1/M Mach trend."""
    return (Q0 / (1 + k * k) + 1j * k * Q1 * np.exp(-k)) / mach


def table_of(fn, machs, ks):
    Q = np.array([[fn(m, k) for k in ks] for m in machs])
    return QTable(machs, ks, Q, np.eye(2), np.diag([1.0, 4.0]), np.zeros((2, 2)), B,
                  np.array([1.0, 2.0]) / (2 * np.pi), "piston", False)


MACHS = np.array([1.5, 2.0, 2.5, 3.0, 3.5, 4.0])
KS = np.linspace(0.0, 1.0, 11)


@pytest.mark.parametrize("fn", [piston_q, smooth_q])
def test_midpoints_within_one_percent(fn):
    interp = QTableInterpolator(table_of(fn, MACHS, KS))
    worst = 0.0
    for m in 0.5 * (MACHS[1:] + MACHS[:-1]):
        for k in 0.5 * (KS[1:] + KS[:-1]):
            exact = fn(m, k)
            err = np.abs(interp.Q(m, k) - exact).max() / np.abs(exact).max()
            worst = max(worst, err)
    assert worst < 0.01


def test_piston_q_is_exact_in_k_at_grid_mach():
    interp = QTableInterpolator(table_of(piston_q, MACHS, KS))
    for k in (0.0, 0.013, 0.37, 0.99):
        np.testing.assert_allclose(interp.Q(2.5, k), piston_q(2.5, k), rtol=1e-12, atol=1e-14)


def test_van_dyke_scaling_one_over_beta_is_exact_in_mach():
    """Q ∝ 1/β (Van Dyke first order) is reproduced exactly by interpolating β·Q."""
    fn = lambda m, k: (Q0 + 1j * k * Q1) / np.sqrt(m * m - 1)  # noqa: E731
    interp = QTableInterpolator(table_of(fn, MACHS, KS))
    np.testing.assert_allclose(interp.Q(1.73, 0.41), fn(1.73, 0.41), rtol=1e-12)


@pytest.mark.parametrize("mach, k, match", [
    (1.4, 0.5, r"Mach = 1.4 is outside the Q table range \[1.5, 4.0\]: refusing to extrapolate"),
    (4.01, 0.5, r"Mach = 4.01 is outside"),
    (2.0, 1.2, r"reduced frequency k = 1.2 is outside the Q table range \[0.0, 1.0\]"),
    (2.0, -0.1, r"reduced frequency k = -0.1 is outside"),
    (float("nan"), 0.5, r"Mach = nan"),
])
def test_refuses_outside_the_table(mach, k, match):
    interp = QTableInterpolator(table_of(piston_q, MACHS, KS))
    with pytest.raises(OutOfTableError, match=match):
        interp.Q(mach, k)
    assert issubclass(OutOfTableError, InputError)


def test_single_mach_table_answers_only_at_its_mach():
    subsonic = lambda m, k: Q0 + 1j * k * Q1  # noqa: E731  (a Mach 0 table, e.g. from Nastran)
    interp = QTableInterpolator(table_of(subsonic, np.array([0.0]), KS))
    np.testing.assert_allclose(interp.Q(0.0, 0.35), subsonic(0.0, 0.35), rtol=1e-12)
    with pytest.raises(OutOfTableError, match=r"Mach = 0.1 is outside the Q table range \[0.0, 0.0\]"):
        interp.Q(0.1, 0.3)
