"""Pitch-plunge typical section with first-order piston theory against its closed form.

Q(k) = Q0 + ik Q1 exactly, so at g = 0 (s = iω) the flutter determinant
det[K − ω²M − qQ0 − iω(ρVb/2)Q1] = 0 splits (docs/FLUTTER.md, "typical section"):
imaginary part → ω² = N(q)/D (linear in q), real part → a quadratic in q.
"""
import numpy as np
import pytest

from solver_core.errors import InputError
from solver_core.flutter import find_flutter, modal_damping_at, update_flutter
from solver_core.tables import OutOfTableError, QTable, QTableInterpolator

CHORD, X_EA, X_CG, MASS, F_PLUNGE, F_PITCH = 1.0, 0.55, 0.6, 30.0, 5.0, 8.0
B = CHORD / 2


def section(mach):
    """(M, K, Q0, Q1): modal matrices of w = h − (x − x_e)θ and its piston-theory forces."""
    i_ea = MASS * (0.25 * B * B + (X_CG - X_EA) ** 2 * CHORD**2)
    s_ea = -MASS * (X_CG - X_EA) * CHORD
    M = np.array([[MASS, s_ea], [s_ea, i_ea]])
    K = np.diag([MASS * (2 * np.pi * F_PLUNGE) ** 2, i_ea * (2 * np.pi * F_PITCH) ** 2])
    e = X_EA * CHORD
    i1 = CHORD**2 / 2 - e * CHORD          # ∫(x − e) dx
    i2 = (CHORD - e) ** 3 / 3 + e**3 / 3   # ∫(x − e)² dx
    Q0 = -(4 / mach) * np.array([[0.0, -CHORD], [0.0, i1]])
    Q1 = -(4 / (mach * B)) * np.array([[CHORD, -i1], [-i1, i2]])
    return M, K, Q0, Q1


def closed_form_flutter(mach, rho):
    """(V_f m/s, f_f Hz) from the quadratic in q (lowest positive root with ω² > 0)."""
    M, K, Q0, Q1 = section(mach)

    def omega2(q):
        P = K - q * Q0
        num = P[0, 0] * Q1[1, 1] + P[1, 1] * Q1[0, 0] - P[0, 1] * Q1[1, 0] - P[1, 0] * Q1[0, 1]
        den = M[0, 0] * Q1[1, 1] + M[1, 1] * Q1[0, 0] - M[0, 1] * Q1[1, 0] - M[1, 0] * Q1[0, 1]
        return num / den

    def real_part(q):
        w2 = omega2(q)
        return np.linalg.det(K - q * Q0 - w2 * M) - w2 * (rho * B * B * q / 2) * np.linalg.det(Q1)
    # real_part is exactly quadratic in q: three samples give its coefficients.
    qs = np.array([0.0, 1.0, 2.0]) * 1e4
    roots = np.roots(np.polyfit(qs, [real_part(q) for q in qs], 2))
    good = sorted(r.real for r in roots if abs(r.imag) < 1e-9 * abs(r) and r.real > 0 and omega2(r.real) > 0)
    q_f = good[0]
    return np.sqrt(2 * q_f / rho), np.sqrt(omega2(q_f)) / (2 * np.pi)


@pytest.fixture(scope="module")
def table():
    machs = np.array([2.0, 2.5, 3.0, 3.5, 4.0])
    ks = np.linspace(0.0, 2.0, 11)
    M, K, _, _ = section(3.0)
    Q = np.array([[section(m)[2] + 1j * k * section(m)[3] for k in ks] for m in machs])
    fn = np.sqrt(np.diag(K) / np.diag(M)) / (2 * np.pi)
    return QTable(machs, ks, Q, M, K, np.zeros((2, 2)), B, fn, "piston", False)


@pytest.mark.parametrize("method", ["pk", "k"])
@pytest.mark.parametrize("mach, rho", [(3.0, 0.4), (2.0, 0.3), (4.0, 0.6)])
def test_flutter_speed_and_frequency_match_the_closed_form(table, method, mach, rho):
    v_ref, f_ref = closed_form_flutter(mach, rho)
    res = find_flutter(table, mach, rho, method=method, speed_range=(20.0, 600.0))
    assert res.converged and res.flutter_speed is not None
    assert res.flutter_speed == pytest.approx(v_ref, rel=1e-6)
    assert res.flutter_frequency == pytest.approx(f_ref, rel=1e-6)
    assert res.critical_mode == 1          # the pitch root goes unstable
    assert res.reduced_frequency == pytest.approx(2 * np.pi * f_ref * B / v_ref, rel=1e-6)


@pytest.mark.parametrize("g_s", [0.0, 0.03])
def test_k_and_pk_agree_within_half_a_percent(table, g_s):
    pk = find_flutter(table, 3.0, 0.4, method="pk", structural_damping=g_s)
    k = find_flutter(table, 3.0, 0.4, method="k", structural_damping=g_s)
    assert abs(pk.flutter_speed / k.flutter_speed - 1) < 0.005
    assert abs(pk.flutter_frequency / k.flutter_frequency - 1) < 0.005
    if g_s:
        assert pk.flutter_speed > closed_form_flutter(3.0, 0.4)[0]   # damping raises V_f


def test_damping_sign_brackets_the_flutter_speed(table):
    v_ref, _ = closed_form_flutter(3.0, 0.4)
    below = modal_damping_at(table, 3.0, 0.4, 0.95 * v_ref)
    assert np.all(below.damping < 0)
    # continue from below to above so that the roots keep their identity
    from solver_core.flutter import PkSolver
    solver = PkSolver(table, 3.0, 0.4)
    above = solver.roots(1.02 * v_ref, previous=solver.roots(0.99 * v_ref, previous=below))
    assert above.damping[1] > 0 > above.damping[0]


def test_warm_start_matches_a_full_search(table):
    interp = QTableInterpolator(table)
    first = find_flutter(interp, 3.0, 0.4)
    upd = update_flutter(interp, 3.03, 0.41, previous=first)
    assert upd.warm_start, upd.message
    v_ref, f_ref = closed_form_flutter(3.03, 0.41)
    # Q at Mach 3.03 comes from the spline in Mach: compare with a full search on the same table
    full = find_flutter(interp, 3.03, 0.41)
    assert upd.flutter_speed == pytest.approx(full.flutter_speed, rel=1e-8)
    assert upd.flutter_frequency == pytest.approx(full.flutter_frequency, rel=1e-8)
    assert upd.flutter_speed == pytest.approx(v_ref, rel=2e-3)
    # a chain of updates stays on the answer
    again = update_flutter(interp, 3.05, 0.42, previous=upd)
    assert again.warm_start
    assert again.flutter_speed == pytest.approx(find_flutter(interp, 3.05, 0.42).flutter_speed, rel=1e-8)


def test_warm_start_falls_back_and_says_why(table):
    first = find_flutter(table, 3.0, 0.4)
    far = update_flutter(table, 3.5, 0.4, previous=first)
    assert not far.warm_start and "Mach step 0.5 > 0.05" in far.message
    assert far.flutter_speed == pytest.approx(closed_form_flutter(3.5, 0.4)[0], rel=1e-6)
    # a chain of small steps is re-anchored once it has drifted far from the last full search
    state, mach = first, 3.0
    while mach < 3.25:
        mach += 0.04
        state = update_flutter(table, mach, 0.4, previous=state)
        if not state.warm_start:
            break
    assert not state.warm_start and "drifted from the last full search at M = 3" in state.message
    assert state.search_point == (pytest.approx(mach), 0.4)
    none = find_flutter(table, 3.0, 0.4, speed_range=(20.0, 100.0))
    assert none.flutter_speed is None and none.converged
    assert "not a converged p-k flutter point" in update_flutter(table, 3.0, 0.4, previous=none).message


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(mach=3.0, density=0.0), InputError, r"density = 0.0: must be a finite density > 0"),
    (dict(mach=3.0, density=-1.0), InputError, r"density = -1.0"),
    (dict(mach=5.0, density=0.4), OutOfTableError, r"Mach = 5 is outside the Q table range \[2, 4\]"),
    (dict(mach=3.0, density=0.4, method="x"), InputError, r"method = 'x'"),
    (dict(mach=3.0, density=0.4, structural_damping=-0.1), InputError, r"structural_damping = -0.1"),
    (dict(mach=3.0, density=0.4, speed_range=(5.0, 1.0)), InputError, r"speed_range = \(5.0, 1.0\)"),
])
def test_bad_flight_input(table, kwargs, error, match):
    with pytest.raises(error, match=match):
        find_flutter(table, **kwargs)


def test_flutter_newton_kernel_converges_to_the_closed_form_from_five_percent_off(table):
    from solver_core.flutter import _kernels
    v_ref, f_ref = closed_form_flutter(3.0, 0.4)
    sl = QTableInterpolator(table).slice(3.0)
    M, K = table.modal_mass, table.modal_stiffness
    out = np.empty(6)
    xi0 = np.array([0.3, 1.0 + 0.2j])
    _kernels.flutter_newton_kernel(M, np.zeros((2, 2)), K, 0.0, sl.k_grid, sl.coef_real,
                                   sl.coef_imag_over_k, 0.4, B, 1.05 * v_ref, 0.95 * 2 * np.pi * f_ref,
                                   xi0, 1e-12, 30, out)
    assert out[5] == 0
    assert out[0] == pytest.approx(v_ref, rel=1e-9)
    assert out[1] / (2 * np.pi) == pytest.approx(f_ref, rel=1e-9)


def test_matched_point_against_the_closed_form(table):
    from scipy.optimize import brentq

    from solver_core.flutter import standard_atmosphere
    from solver_core.flutter.matched import matched_flutter
    altitude = 30000.0
    _, _, rho, a = standard_atmosphere(altitude)
    mach_ref = brentq(lambda m: closed_form_flutter(m, rho)[0] / a - m, 2.0, 4.0, xtol=1e-12)
    res = matched_flutter(table, altitude)
    assert res.mach == pytest.approx(mach_ref, rel=1e-3)
    assert res.flutter_speed == pytest.approx(mach_ref * a, rel=1e-3)
    assert res.density == pytest.approx(rho) and res.speed_of_sound == pytest.approx(a)
    low = matched_flutter(table, 0.0)
    assert low.mach is None and "already flutters at the lowest table Mach" in low.message
