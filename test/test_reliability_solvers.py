"""Reliability (issue 6): the flutter solvers on awkward tables — converge to the closed-form
answer, or say they did not (converged=False / a message); never a silent wrong number.

Every table here has Q(M, k) = Q0 + i k Q1, the same at every Mach, with

    M = I (kg),  K = diag(ω₁², ω₂²) (N/m),  Q0 = [[0, a], [−a, 0]],  Q1 = −c·I  (m²),

so (docs/FLUTTER.md, p-k with f = qQξ) the equations of motion are

    ξ̈ + d ξ̇ + (K − q Q0) ξ = 0,   q = ½ρV²,  d = ½ρVbc  (b = semichord_ref).

The damping is proportional to I, so each eigenvalue λ of P = K − qQ0 gives the roots of
s² + d s + λ = 0, with λ = α ± sqrt(Δ² − q²a²), α = (ω₁² + ω₂²)/2, Δ = (ω₁² − ω₂²)/2.
Before coalescence (q a < |Δ|) λ is real and positive and both roots are damped by d/2.
After it λ = α ± iβ, β = sqrt(q²a² − Δ²), and s = iω is a root when −ω² + α = 0 and
dω = β: the neutral (flutter) point is ω_f² = α and

    q²a² − Δ² = d² α   ⇔   (ρ²a²/4) u² − (ρ²b²c²α/4) u − Δ² = 0,   u = V²,

whose positive root is V_f² (closed form, :func:`flutter_speed_closed_form`). At the
flutter point the p-k equation is exact for a Q linear in k (s = iω, so ikQ1 = (sb/V)Q1);
the K method meets it too. Divergence (s = 0) needs det P = 0: ω₁²ω₂² + q²a² > 0 always,
so there is none; a separate 1-DOF table with Q0 = +e (destabilising stiffness) diverges
at q = ω²/e, V_D = sqrt(2ω²/(ρe)).

Cases: the nominal pair; near-coincident modes (ω₂ = ω₁(1 + 1e-6)); very light damping
(c → 1e-6); no flutter in the searched range; negative aerodynamic damping (c < 0:
unstable from the first speed); a rigid-body (zero-frequency) mode added to the pair; and
an absurd density at which no root can be evaluated inside the table's k range.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from solver_core.errors import InputError
from solver_core.flutter import find_flutter
from solver_core.tables import QTable

B_REF = 0.5
RHO = 0.5
MACHS = np.array([1.2, 2.0, 3.0])
KS = np.array([0.0, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 4.0])


def pair_table(f1=10.0, f2=14.0, a=0.084, c=0.1, rigid_mode=False):
    """The 2-DOF table of the module docstring (f1, f2 in Hz); ``rigid_mode`` prepends a
    zero-stiffness mode with the same aerodynamic damping and no coupling."""
    w1, w2 = 2 * math.pi * f1, 2 * math.pi * f2
    K = np.diag([w1 ** 2, w2 ** 2])
    Q0 = np.array([[0.0, a], [-a, 0.0]])
    Q1 = -c * np.eye(2)
    fn = [f1, f2]
    if rigid_mode:
        K = np.diag([0.0, w1 ** 2, w2 ** 2])
        Q0 = np.pad(Q0, ((1, 0), (1, 0)))
        Q1 = -c * np.eye(3)
        fn = [0.0, f1, f2]
    n = K.shape[0]
    Q = Q0[None, None] + 1j * KS[None, :, None, None] * Q1[None, None]
    Q = np.broadcast_to(Q, (MACHS.size, KS.size, n, n)).copy()
    return QTable(mach=MACHS, reduced_frequency=KS, Q=Q, modal_mass=np.eye(n),
                  modal_stiffness=K, modal_damping=np.zeros((n, n)), semichord_ref=B_REF,
                  natural_frequencies_hz=np.array(fn), method="piston", thickness=False,
                  description="reliability closed-form pair")


def flutter_speed_closed_form(f1=10.0, f2=14.0, a=0.084, c=0.1, rho=RHO):
    """(V_f m/s, f_f Hz) from the quadratic in u = V² of the module docstring."""
    w1, w2 = 2 * math.pi * f1, 2 * math.pi * f2
    alpha, delta = 0.5 * (w1 ** 2 + w2 ** 2), 0.5 * (w1 ** 2 - w2 ** 2)
    A = rho ** 2 * a ** 2 / 4.0
    B = -(rho ** 2) * B_REF ** 2 * c ** 2 * alpha / 4.0
    C = -delta ** 2
    u = (-B + math.sqrt(B * B - 4 * A * C)) / (2 * A)
    return math.sqrt(u), math.sqrt(alpha) / (2 * math.pi)


def test_closed_form_reference_is_a_neutral_point():
    """Independent check of the reference: at V_f the 2×2 quadratic eigenproblem has an
    eigenvalue with zero real part and imaginary part ω_f (numpy companion matrix)."""
    vf, ff = flutter_speed_closed_form()
    w1, w2 = 2 * math.pi * 10.0, 2 * math.pi * 14.0
    q, d = 0.5 * RHO * vf ** 2, 0.5 * RHO * vf * B_REF * 0.1
    P = np.array([[w1 ** 2, -q * 0.084], [q * 0.084, w2 ** 2]])
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-P, -d * np.eye(2)]])
    s = np.linalg.eigvals(A)
    top = s[np.argmax(s.real)]
    assert abs(top.real) < 1e-9 * abs(top)
    assert abs(top.imag) == pytest.approx(2 * math.pi * ff, rel=1e-12)


@pytest.mark.parametrize("method", ["pk", "k"])
@pytest.mark.parametrize("case", [
    dict(),                                   # nominal
    dict(f2=10.0 * (1 + 1e-6), a=0.0005),     # near-coincident modes
    dict(c=1e-6),                             # very light aerodynamic damping
], ids=["nominal", "near_coincident", "light_damping"])
def test_flutter_point_matches_closed_form_or_is_flagged(method, case):
    vf, ff = flutter_speed_closed_form(**case)
    table = pair_table(**case)
    result = find_flutter(table, 2.0, RHO, method=method, speed_range=(0.2 * vf, 3.0 * vf))
    assert isinstance(result.message, str) and result.message
    if not result.converged:
        return                                 # said so: acceptable, not a silent number
    assert result.flutter_speed is not None, result.message
    # measured: |V/V_f - 1| <= 8e-9 (p-k), <= 1e-15 (K) in all three cases; the p-k
    # frequency is off by up to 2.8e-5 (light damping), within its k tolerance 1e-4
    assert result.flutter_speed == pytest.approx(vf, rel=1e-6), result.message
    assert result.flutter_frequency == pytest.approx(ff, rel=1e-4)
    assert result.divergence_speed is None


@pytest.mark.parametrize("method", ["pk", "k"])
def test_nominal_pair_converges(method):
    """The nominal case must not merely be flagged: it has to converge."""
    vf, _ = flutter_speed_closed_form()
    result = find_flutter(pair_table(), 2.0, RHO, method=method, speed_range=(0.2 * vf, 3.0 * vf))
    assert result.converged, result.message
    assert result.flutter_speed == pytest.approx(vf, rel=1e-4)


@pytest.mark.parametrize("method", ["pk", "k"])
def test_no_flutter_in_range_is_reported_as_such(method):
    vf, _ = flutter_speed_closed_form()
    result = find_flutter(pair_table(), 2.0, RHO, method=method, speed_range=(0.1 * vf, 0.9 * vf))
    assert result.flutter_speed is None, result.message
    if result.converged:
        assert "no flutter" in result.message


@pytest.mark.parametrize("method", ["pk", "k"])
def test_unstable_from_the_bottom_of_the_range_is_not_converged(method):
    """c < 0: aerodynamic damping d = ½ρVbc < 0 destabilises both roots at every V > 0
    (s² + d s + λ with d < 0, λ > 0 has Re s = −d/2 > 0): the instability is present at the
    lowest speed searched, so no flutter speed inside the range may be reported."""
    result = find_flutter(pair_table(c=-0.1), 2.0, RHO, method=method, speed_range=(50.0, 600.0))
    assert not result.converged, result
    assert result.message


@pytest.mark.parametrize("method", ["pk", "k"])
def test_rigid_body_mode_does_not_change_the_flutter_point(method):
    """A zero-frequency mode, uncoupled (zero row and column of Q0), with damping only: its
    roots are s = 0 and s = −d (non-oscillatory, stable); the elastic pair's flutter point
    is the closed-form one. The solver must find it or say it cannot."""
    vf, ff = flutter_speed_closed_form()
    try:
        result = find_flutter(pair_table(rigid_mode=True), 2.0, RHO, method=method,
                              speed_range=(0.2 * vf, 3.0 * vf))
    except np.linalg.LinAlgError as exc:
        pytest.fail(f"rigid-body mode: numpy error escaped instead of an answer: {exc}")
    except ValueError as exc:
        assert "stiffness" in str(exc) or "rigid" in str(exc), exc
        return
    if result.converged:
        assert result.flutter_speed == pytest.approx(vf, rel=1e-3), result.message
        assert result.flutter_frequency == pytest.approx(ff, rel=1e-3)


def test_divergence_speed_of_a_one_dof_table():
    """1-DOF: K = ω², Q = e + ik(−c): static root s = 0 when ω² = q e → V_D = sqrt(2ω²/(ρe)).
    (ω = 2π·10 rad/s, e = 0.05 m², ρ = 0.5: V_D = 2π·10·sqrt(2/0.025) = 562.0 m/s.)"""
    w, e, c = 2 * math.pi * 10.0, 0.05, 0.1
    Q = (e - 1j * c * KS)[None, :, None, None] * np.ones((MACHS.size, 1, 1, 1))
    table = QTable(mach=MACHS, reduced_frequency=KS, Q=Q, modal_mass=np.eye(1),
                   modal_stiffness=np.array([[w * w]]), modal_damping=np.zeros((1, 1)),
                   semichord_ref=B_REF, natural_frequencies_hz=np.array([10.0]),
                   method="piston", thickness=False)
    vd = math.sqrt(2 * w * w / (RHO * e))
    result = find_flutter(table, 2.0, RHO, speed_range=(50.0, 2.0 * vd))
    assert result.divergence_speed == pytest.approx(vd, rel=1e-9), result.message


@pytest.mark.parametrize("method", ["pk", "k"])
def test_no_root_evaluated_anywhere_is_not_a_converged_no_flutter(method):
    """Bundled HA145 table, Mach 1.5, speeds 0.1..1 m/s: every root's k = ωb/V is far above
    the table's 1.5 over the whole range, so nothing is evaluated and "no flutter" cannot be
    stood behind (the monitor turns it into a lower-bound margin, see
    test_reliability_monitor_fuzz). (This test used ρ = 1e300 kg/m³, now refused by
    solver_core.defaults.DENSITY_LIMITS; the K method then stopped on an OutOfTableError.)"""
    from flutter_ros.make_flights import DEFAULT_TABLE
    from solver_core.tables import load_table

    table = load_table(DEFAULT_TABLE)
    result = find_flutter(table, 1.5, 1.0, method=method, speed_range=(0.1, 1.0))
    assert not (result.converged and result.flutter_speed is None), result.message
    assert not result.converged and "not" in result.message, result.message
    with pytest.raises(InputError, match="density = 1e[+]300: must be a density from 1e-09"):
        find_flutter(table, 1.5, 1e300, method=method)
