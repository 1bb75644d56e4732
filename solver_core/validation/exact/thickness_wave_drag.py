"""Linear-theory thickness wave drag of a double-wedge delta wing (the paper's Fig. 4).

Source: the conical-flow solution of Puckett & Stewart (1947), "Aerodynamic
performance of delta wings at supersonic speeds", J. Aero. Sci. 14, 567–578,
built from Puckett (1946), "Supersonic wave drag of thin airfoils", J. Aero.
Sci. 13, 475–484. Reconstructed here, not copied: the pressure is evaluated in
closed form and the drag integral reduced to 1-D integrals done to ~1e-10.

Geometry (NOTATION.md axes; root chord c0, apex at the origin): leading edges
x = |y| tan(Λ), unswept trailing edge x = c0, semispan s = c0 / tan(Λ). The
section is a symmetric double wedge of thickness ratio τ = t/c, the same at
every span station, ridge at the chord fraction p. Because the section and
the chord fraction are the same everywhere and the tip is a point, both facets
are planes: half-thickness slope df/dx = τ/(2p) ahead of the ridge line and
-τ/(2(1-p)) behind it. The ridge runs from (p c0, 0) to the tip, sweep
tan(Λ_r) = (1 - p) tan(Λ).

Sources (see ``source_sheet``): on the wing (x < c0) the source sheet is the sum
of two infinite source deltas, which does not change any pressure on the wing
(the rest lies downstream of the trailing edge):
    eps1 = τ/(2p)          apex (0, 0),    edge parameter n1 = β cot Λ,
    eps2 = -τ/(2p(1-p))    apex (p c0, 0), edge parameter n2 = β cot Λ_r.
Each gives a conical pressure field Cp_k = (2 eps_k/(pi β)) J(η/(x - x_k)).
The drag of both surfaces is D = 2 q ∬ Cp f_x dA, so on the planform area S,
    C_D = (2/S) Σ_facets f_x ∬_facet Cp dx dy.
Over a facet, ∬ Cp_k dA = ∫ Cp_k(t) ½(X_out² - X_in²) dt in polar-like
coordinates (X = x - x_k, t = η/X) about the apex k, X_in,out from clipping the
ray against the facet. The 1-D integrals are done by adaptive quadrature with
break points at the singular rays (edges, Mach lines, facet corners).

Accuracy: relative error below 1e-8. Self-tests (test_references.py) check the
pressure against an independent ray evaluation of the potential (2e-7, limited
by the finite differences), the 2-D Ackeret limit, the swept-wedge closed form,
the 1-D reduction against direct 2-D quadrature (1e-10), and the whole drag
against the flow-reversal theorem evaluated along a different route (finite
polygon sheets, Cartesian quadrature): 7e-12 at M = √2, p = 0.5; 2e-9 at
M = 1.1 (subsonic ridge), 1e-9 at M = 1.3, p = 0.7. A third, separately written
evaluation (the potential route in test_bem_thickness.py) agrees to 5e-9.

Reference values (C_D/τ², M = √2, Λ = 45°): p = 0.3: 7.1068317, 0.4: 5.5834734,
0.5: 4.9544283, 0.6: 4.8558950, 0.7: 5.2842861; C_D = 0.0123860707 for τ = 0.05, p = 0.5. Valid for any M > 1 and sweep, including the sonic leading
edge of the paper's case (M = √2, Λ = 45°, β cot Λ = 1), where Cp has a
logarithmic, integrable singularity along the leading edge.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import integrate

from solver_core.validation.exact.source_sheet import delta_sheet_J


def _clip_upstream(poly: np.ndarray, apex_x: float) -> np.ndarray:
    """Sutherland–Hodgman clip of a convex polygon to x >= apex_x."""
    out = []
    for i in range(len(poly)):
        p, q = poly[i], poly[(i + 1) % len(poly)]
        pin, qin = p[0] >= apex_x, q[0] >= apex_x
        if pin:
            out.append(p)
        if pin != qin:
            w = (apex_x - p[0]) / (q[0] - p[0])
            out.append(p + w * (q - p))
    return np.array(out)


def _ray_span(poly: np.ndarray, apex: np.ndarray, t: float) -> tuple[float, float]:
    """[X_in, X_out] of the ray apex + X (1, t), X >= 0, inside a ccw convex polygon."""
    lo, hi = 0.0, math.inf
    d = np.array([1.0, t])
    for i in range(len(poly)):
        a, b = poly[i], poly[(i + 1) % len(poly)]
        e = b - a
        # inside: cross(e, P - a) >= 0 with P = apex + X d
        c0 = e[0] * (apex[1] - a[1]) - e[1] * (apex[0] - a[0])
        c1 = e[0] * d[1] - e[1] * d[0]
        if c1 > 0.0:
            lo = max(lo, -c0 / c1)
        elif c1 < 0.0:
            hi = min(hi, -c0 / c1)
        elif c0 < 0.0:
            return 0.0, 0.0
    return (lo, hi) if hi > lo else (0.0, 0.0)


def conical_facet_integral(facet: np.ndarray, apex_x: float, n: float) -> float:
    """∬_facet J(eta/(x - apex_x)) dx deta for the source delta (apex_x, n).

    ``facet``: ccw vertices in (x, eta = β y). Returns an area in (x, eta) units.
    """
    poly = _clip_upstream(np.asarray(facet, dtype=float), apex_x)
    if len(poly) < 3:
        return 0.0
    apex = np.array([apex_x, 0.0])
    reach = max(1.0, n)  # J = 0 for |t| > reach
    # a vertex level with the apex (X = 0) stands for the direction t = ±inf
    tv = [q[1] / (q[0] - apex_x) if q[0] - apex_x > 1e-14 else math.copysign(reach, q[1])
          for q in poly if q[0] - apex_x > 1e-14 or abs(q[1]) > 1e-14]
    t_lo, t_hi = max(min(tv), -reach), min(max(tv), reach)
    if not t_hi > t_lo:
        return 0.0
    breaks = sorted({b for b in tv + [-1.0, 1.0, -n, n, 0.0] if t_lo < b < t_hi})

    def integrand(t: float) -> float:
        x_in, x_out = _ray_span(poly, apex, t)
        if x_out <= x_in:
            return 0.0
        return delta_sheet_J(1.0, t, 0.0, n) * 0.5 * (x_out ** 2 - x_in ** 2)

    # one adaptive integral per smooth piece: the singularities (log at a subsonic
    # edge or a sonic Mach line, jumps at a supersonic edge) then sit at end points
    value = 0.0
    edges = [t_lo, *breaks, t_hi]
    for a, b in zip(edges[:-1], edges[1:]):
        piece, _ = integrate.quad(integrand, a, b, epsabs=1e-13, epsrel=1e-10, limit=200)
        value += piece
    return value


def _check(mach: float, sweep_deg: float, ridge_fraction: float, thickness_ratio: float) -> None:
    if not (math.isfinite(mach) and mach > 1.0):
        raise ValueError(f"mach must be > 1, got {mach!r}")
    if not 0.0 < sweep_deg < 90.0:
        raise ValueError(f"sweep_deg must be in (0, 90), got {sweep_deg!r}")
    if not 0.0 < ridge_fraction < 1.0:
        raise ValueError(f"ridge_fraction must be in (0, 1), got {ridge_fraction!r}")
    if not (math.isfinite(thickness_ratio) and thickness_ratio > 0.0):
        raise ValueError(f"thickness_ratio must be > 0, got {thickness_ratio!r}")


def double_wedge_delta_wave_drag(mach: float, sweep_deg: float = 45.0, ridge_fraction: float = 0.5,
                                 thickness_ratio: float = 0.05, reference: str = "planform") -> float:
    """Zero-lift thickness wave drag coefficient C_D of the double-wedge delta wing.

    C_D = D / (q S), S the planform area (``reference="planform"``, the only
    reference area offered; the full wing and the half wing give the same C_D).
    Linear theory: C_D is proportional to thickness_ratio² and depends on
    mach and sweep only through β and β cot Λ.
    """
    if reference != "planform":
        raise ValueError(f"reference must be 'planform', got {reference!r}")
    _check(mach, sweep_deg, ridge_fraction, thickness_ratio)
    beta = math.sqrt(mach * mach - 1.0)
    p, tau = ridge_fraction, thickness_ratio
    # an edge parameter within rounding of 1 is the sonic edge: keep it exactly
    # sonic rather than leave a 1e-16-wide supersonic sliver with a 1e8 pressure
    snap = lambda n: 1.0 if abs(n - 1.0) < 1e-12 else n  # noqa: E731
    tan_le = math.tan(math.radians(sweep_deg))
    c0 = 1.0
    eta_tip = beta * c0 / tan_le
    front = np.array([[0.0, 0.0], [p * c0, 0.0], [c0, eta_tip]])   # LE to ridge
    rear = np.array([[p * c0, 0.0], [c0, 0.0], [c0, eta_tip]])     # ridge to TE
    slope_front, slope_rear = tau / (2.0 * p), -tau / (2.0 * (1.0 - p))
    sources = ((0.0, snap(beta / tan_le), slope_front),
               (p * c0, snap(beta / ((1.0 - p) * tan_le)), slope_rear - slope_front))
    area_half = 0.5 * c0 * c0 / tan_le
    drag = 0.0
    for facet, fx in ((front, slope_front), (rear, slope_rear)):
        for apex_x, n, eps in sources:
            # dA = dx dy = dx deta / β ; Cp = 2 eps J / (pi β)
            cp_area = 2.0 * eps / (math.pi * beta) * conical_facet_integral(facet, apex_x, n) / beta
            drag += fx * cp_area
    return 2.0 * drag / area_half


def double_wedge_delta_cp(mach: float, x_over_c0: float, y_over_c0: float, sweep_deg: float = 45.0,
                          ridge_fraction: float = 0.5, thickness_ratio: float = 0.05) -> float:
    """Linear-theory surface pressure coefficient Cp (upper = lower surface) at a planform
    point (x, y in root chords, apex at the origin) of the double-wedge delta wing.

    First-order thickness theory only (no eq. 23 thickness factor). Raises ValueError
    outside the planform; on the ridge line of a subsonic ridge Cp is infinite (log).
    """
    _check(mach, sweep_deg, ridge_fraction, thickness_ratio)
    tan_le = math.tan(math.radians(sweep_deg))
    y = abs(y_over_c0)
    if not (y * tan_le < x_over_c0 <= 1.0):
        raise ValueError(f"point (x={x_over_c0}, y={y_over_c0}) is not on the planform")
    beta = math.sqrt(mach * mach - 1.0)
    p, tau = ridge_fraction, thickness_ratio
    snap = lambda n: 1.0 if abs(n - 1.0) < 1e-12 else n  # noqa: E731
    eps_front, eps_rear = tau / (2.0 * p), -tau / (2.0 * (1.0 - p))
    j_le = delta_sheet_J(x_over_c0, beta * y, 0.0, snap(beta / tan_le))
    j_ridge = delta_sheet_J(x_over_c0, beta * y, p, snap(beta / ((1.0 - p) * tan_le)))
    return 2.0 / (math.pi * beta) * (eps_front * j_le + (eps_rear - eps_front) * j_ridge)


def wave_drag_table(machs=(1.1, 1.2, 1.3, math.sqrt(2.0), 1.6, 2.0, 2.5, 3.0), sweep_deg: float = 45.0,
                    ridge_fraction: float = 0.5) -> list[dict]:
    """Rows {mach, beta_cot_sweep, CD_over_tau2, CD_beta_over_tau2} for the given Machs.

    Puckett & Stewart present the drag as C_D β/τ² against β cot Λ (the edge
    parameter); C_D/τ² is given too. Values do not depend on τ (linear theory).
    """
    rows = []
    for mach in machs:
        beta = math.sqrt(mach * mach - 1.0)
        cd = double_wedge_delta_wave_drag(mach, sweep_deg, ridge_fraction, thickness_ratio=1.0)
        rows.append({"mach": mach, "beta_cot_sweep": beta / math.tan(math.radians(sweep_deg)),
                     "CD_over_tau2": cd, "CD_beta_over_tau2": cd * beta})
    return rows


def wave_drag_vs_ridge(mach: float = math.sqrt(2.0), sweep_deg: float = 45.0,
                       ridge_fractions=(0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9)) -> list[dict]:
    """Rows {ridge_fraction, CD_over_tau2, CD_beta_over_tau2} at one Mach number: the
    paper's Fig. 4 is at M = √2 (β = 1, so both normalisations coincide)."""
    beta = math.sqrt(mach * mach - 1.0)
    rows = []
    for p in ridge_fractions:
        cd = double_wedge_delta_wave_drag(mach, sweep_deg, p, thickness_ratio=1.0)
        rows.append({"ridge_fraction": p, "CD_over_tau2": cd, "CD_beta_over_tau2": cd * beta})
    return rows


if __name__ == "__main__":
    for row in wave_drag_vs_ridge():
        print(row)
    for row in wave_drag_table():
        print(row)
