"""Pitch-plunge typical section with first-order piston theory against its closed form.

Q(k) = Q0 + ik Q1 exactly, so at g = 0 (s = iω) the flutter determinant
det[K − ω²M − qQ0 − iω(ρVb/2)Q1] = 0 splits (docs/FLUTTER.md, "typical section"):
imaginary part → ω² = N(q)/D (linear in q), real part → a quadratic in q.

The binary section further down (a = −0.2, x_α = 0.3, r_α² = 0.25, ω_h/ω_α = 0.5) is solved
with aerodynamic stiffness only (Q = Q0, no aerodynamic damping): undamped, its roots are
exactly neutral up to the coalescence (the classical binary flutter determinant); with a
small hysteretic structural damping its K-method branches form a complex-conjugate pair
right after the coalescence.
"""
import numpy as np
import pytest
import scipy.linalg

from solver_core.errors import InputError
from solver_core.flutter import find_flutter, modal_damping_at, update_flutter
from solver_core.tables import OutOfTableError, QTable, QTableInterpolator

CHORD, X_EA, X_CG, MASS, F_PLUNGE, F_PITCH = 1.0, 0.55, 0.6, 30.0, 5.0, 8.0
B = CHORD / 2


def piston_forces(mach, e):
    """(Q0, Q1) of first-order piston theory on the chord [0, c] for w = h − (x − e)θ,
    e the elastic axis (m from the leading edge); Q(k) = Q0 + ik Q1 (docs/FLUTTER.md)."""
    i1 = CHORD**2 / 2 - e * CHORD          # ∫(x − e) dx
    i2 = (CHORD - e) ** 3 / 3 + e**3 / 3   # ∫(x − e)² dx
    Q0 = -(4 / mach) * np.array([[0.0, -CHORD], [0.0, i1]])
    Q1 = -(4 / (mach * B)) * np.array([[CHORD, -i1], [-i1, i2]])
    return Q0, Q1


def section(mach):
    """(M, K, Q0, Q1): modal matrices of w = h − (x − x_e)θ and its piston-theory forces."""
    i_ea = MASS * (0.25 * B * B + (X_CG - X_EA) ** 2 * CHORD**2)
    s_ea = -MASS * (X_CG - X_EA) * CHORD
    M = np.array([[MASS, s_ea], [s_ea, i_ea]])
    K = np.diag([MASS * (2 * np.pi * F_PLUNGE) ** 2, i_ea * (2 * np.pi * F_PITCH) ** 2])
    return (M, K) + piston_forces(mach, X_EA * CHORD)


def section_table(section_of, aerodynamic_damping=True):
    """QTable of a section builder on Mach 2..4 and k 0..2 (exact for piston theory); without
    ``aerodynamic_damping`` Q = Q0 (aerodynamic stiffness only)."""
    machs = np.array([2.0, 2.5, 3.0, 3.5, 4.0])
    ks = np.linspace(0.0, 2.0, 11)
    M, K, _, _ = section_of(3.0)
    scale = 1.0 if aerodynamic_damping else 0.0
    Q = np.array([[section_of(m)[2] + 1j * k * scale * section_of(m)[3] for k in ks] for m in machs])
    fn = np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True)) / (2 * np.pi)
    return QTable(machs, ks, Q, M, K, np.zeros((2, 2)), B, fn, "piston", False)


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
    (dict(mach=3.0, density=0.0), InputError, r"density = 0.0: must be a density from 1e-09 to 100 kg/m³"),
    (dict(mach=3.0, density=-1.0), InputError, r"density = -1.0"),
    (dict(mach=5.0, density=0.4), OutOfTableError, r"Mach = 5.0 is outside the Q table range \[2.0, 4.0\]"),
    (dict(mach=3.0, density=0.4, method="x"), InputError, r"method = 'x'"),
    (dict(mach=3.0, density=0.4, structural_damping=-0.1), InputError, r"structural_damping = -0.1"),
    (dict(mach=3.0, density=0.4, speed_range=(5.0, 1.0)), InputError, r"speed_range = \(5.0, 1.0\)"),
])
def test_bad_flight_input(table, kwargs, error, match):
    with pytest.raises(error, match=match):
        find_flutter(table, **kwargs)


def test_flutter_newton_kernel_converges_to_the_closed_form_from_five_percent_off(table):
    from solver_core.flutter import flutter_newton
    v_ref, f_ref = closed_form_flutter(3.0, 0.4)
    sl = QTableInterpolator(table).slice(3.0)
    M, K = table.modal_mass, table.modal_stiffness
    out = np.empty(6)
    xi0 = np.array([0.3, 1.0 + 0.2j])
    flutter_newton.flutter_newton_kernel(M, np.zeros((2, 2)), K, 0.0, sl.k_grid, sl.coef_real,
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


# Binary section in Bisplinghoff, Ashley & Halfman's notation: elastic axis a·b aft of mid-chord,
# centre of gravity x_α·b aft of it, radius of gyration r_α·b about it, ω_h/ω_α.
A_EA, X_ALPHA, R2_ALPHA, OMEGA_RATIO, F_ALPHA = -0.2, 0.3, 0.25, 0.5, 8.0
SPEEDS = (20.0, 600.0)


def binary_section(mach):
    """(M, K, Q0, Q1) of the binary section (SI, per unit span), forces as :func:`section`."""
    i_ea = MASS * R2_ALPHA * B**2
    s_ea = -MASS * X_ALPHA * B          # h up, θ nose up: the centre of gravity aft of x_e
    M = np.array([[MASS, s_ea], [s_ea, i_ea]])
    w_alpha = 2 * np.pi * F_ALPHA
    K = np.diag([MASS * (OMEGA_RATIO * w_alpha) ** 2, i_ea * w_alpha**2])
    return (M, K) + piston_forces(mach, B * (1 + A_EA))


@pytest.fixture(scope="module")
def stiffness_only():
    return section_table(binary_section, aerodynamic_damping=False)


def undamped_binary_flutter():
    """(Λ_F, Ω_F²): flutter of the binary section with quasi-steady first-order piston-theory
    aerodynamic stiffness only and no damping, from the classical binary flutter determinant.

    Plunge h (down) and pitch α (nose up), mass m per unit span:
        m ḧ + m x_α b α̈ + m ω_h² h = −L,   m x_α b ḧ + m r_α² b² α̈ + m r_α² b² ω_α² α = M_ea.
    Piston theory without its w_t term: the pitch angle gives a uniform Δp = (4q/M)α over the
    chord 2b, so L = (8qb/M)α acting at mid-chord, which lies −ab aft of the elastic axis:
    M_ea = L·a·b. With Λ = (8qb/M)/(m b ω_α²) = 8q/(M m ω_α²) (piston lift per radian over
    m b ω_α²), ξ = h/b, σ = ω_h/ω_α and X = (ω/ω_α)², harmonic motion gives
        det [[σ² − X, Λ − x_α X], [−x_α X, r_α²(1 − X) − aΛ]] = 0
        ⇔ (r_α² − x_α²) X² − [r_α²(1 + σ²) − (a + x_α)Λ] X + σ²(r_α² − aΛ) = 0.
    Both X stay real (neutral roots) until the discriminant vanishes; its zero is a quadratic
    in Λ, and the flutter point is its smallest positive root, X_F = [..]/(2(r_α² − x_α²)).
    For a = −0.2, x_α = 0.3, r_α² = 0.25, σ = 0.5: 0.01Λ² − 0.0945Λ + 0.05765625 = 0, so
    Λ_F = (0.0945 − √0.006624)/0.02 = 0.65560 and X_F = 0.77169."""
    a, x, r2, s2 = A_EA, X_ALPHA, R2_ALPHA, OMEGA_RATIO**2
    quad = r2 - x * x
    coefficients = [(a + x) ** 2, -2 * r2 * (1 + s2) * (a + x) + 4 * quad * s2 * a,
                    r2 * r2 * (1 + s2) ** 2 - 4 * quad * s2 * r2]
    lam = min(r.real for r in np.roots(coefficients) if abs(r.imag) < 1e-12 and r.real > 0)
    return lam, (r2 * (1 + s2) - (a + x) * lam) / (2 * quad)


def hysteretic_flutter(mach, rho, g_s):
    """(V_f m/s, f_f Hz) of the binary section with Q = Q0 and hysteretic damping g_s > 0.

    det[(1 + ig_s)K − qQ0 − ω²M] = det R + ig_s·T − g_s² det K with R = K − qQ0 − ω²M and
    T = K₁₁R₂₂ + K₂₂R₁₁ − K₁₂R₂₁ − K₂₁R₁₂: the imaginary part T = 0 is linear in q and ω²
    (ω² as a linear function of q), the real part det R − g_s² det K = 0 is then a quadratic
    in q; flutter is its lowest positive root with ω² > 0. At this neutral point the p-k's
    viscous g_s K/ω is the same hysteretic term, so p-k must match it too."""
    M, K, Q0, _ = binary_section(mach)

    def trace_term(q, w2):
        R = K - q * Q0 - w2 * M
        return K[0, 0] * R[1, 1] + K[1, 1] * R[0, 0] - K[0, 1] * R[1, 0] - K[1, 0] * R[0, 1]

    def omega2(q):
        t0 = trace_term(q, 0.0)
        return -t0 / (trace_term(q, 1.0) - t0)

    def real_part(q):
        return np.linalg.det(K - q * Q0 - omega2(q) * M) - g_s**2 * np.linalg.det(K)
    qs = np.array([0.0, 1.0, 2.0]) * 1e4
    roots = np.roots(np.polyfit(qs, [real_part(q) for q in qs], 2))
    q_f = min(r.real for r in roots if abs(r.imag) < 1e-9 * abs(r) and r.real > 0 and omega2(r.real) > 0)
    return np.sqrt(2 * q_f / rho), np.sqrt(omega2(q_f)) / (2 * np.pi)


def test_undamped_binary_flutter_closed_form():
    """The closed form itself, against the classical figure: Λ_F = 0.65560."""
    lam, x_f = undamped_binary_flutter()
    assert lam == pytest.approx(0.65560, abs=5e-6)
    assert x_f == pytest.approx(0.77169, abs=5e-6)


@pytest.mark.parametrize("mach, rho", [(3.0, 0.4), (2.0, 0.3)])
def test_pk_reproduces_the_undamped_binary_flutter_point(stiffness_only, mach, rho):
    """Exactly neutral roots (g = 0, no aerodynamic or structural damping) are not unstable:
    p-k follows them up to the coalescence at Λ_F, q_F = Λ_F M m ω_α²/8."""
    lam, x_f = undamped_binary_flutter()
    w_alpha = 2 * np.pi * F_ALPHA
    v_ref = np.sqrt(2 * lam * mach * MASS * w_alpha**2 / 8 / rho)
    res = find_flutter(stiffness_only, mach, rho, speed_range=SPEEDS)
    assert res.converged and res.flutter_speed is not None, res.message
    assert res.flutter_speed == pytest.approx(v_ref, rel=1e-6)
    # a speed ε (relative) below V_F splits the two frequencies by ≈ 0.66·√ε (from the
    # discriminant, dD/dΛ = −0.0814 at Λ_F): brentq's 1e-8 in speed leaves 7e-5 in frequency
    assert res.flutter_frequency == pytest.approx(np.sqrt(x_f) * F_ALPHA, rel=1e-4)
    assert 8 * (0.5 * rho * res.flutter_speed**2) / (mach * MASS * w_alpha**2) == pytest.approx(0.65560, abs=5e-6)


def test_k_method_names_an_undamped_coalescence_instead_of_calling_it_unstable(stiffness_only):
    """The K method cannot place the flutter point of a neutral branch (any damping moves it):
    it must say so, neither "unstable at the lowest speed" nor a number."""
    res = find_flutter(stiffness_only, 3.0, 0.4, method="k", speed_range=SPEEDS)
    assert not res.converged and res.flutter_speed is None
    assert "enters the searched range" not in res.message
    assert "neutral" in res.message and "use p-k" in res.message


@pytest.mark.parametrize("g_s", [0.001, 0.005, 0.02])
def test_k_method_crossing_after_an_undamped_coalescence_is_resolved(stiffness_only, g_s):
    """Small structural damping, no aerodynamic damping: right after the coalescence the K
    branches are a complex-conjugate pair (g = ±…), which eigenvector correlation cannot tell
    apart; the root must still be the real crossing g = g_s (closed form, and p-k), with a
    residual |g − g_s| that says so, not the jump between the pair."""
    v_ref, f_ref = hysteretic_flutter(3.0, 0.4, g_s)
    k = find_flutter(stiffness_only, 3.0, 0.4, method="k", structural_damping=g_s, speed_range=SPEEDS)
    assert k.converged and k.residual < 1e-6, k.message
    assert k.flutter_speed == pytest.approx(v_ref, rel=1e-6)
    assert k.flutter_frequency == pytest.approx(f_ref, rel=1e-6)
    pk = find_flutter(stiffness_only, 3.0, 0.4, method="pk", structural_damping=g_s, speed_range=SPEEDS)
    assert pk.flutter_speed == pytest.approx(v_ref, rel=1e-6)
