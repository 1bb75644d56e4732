"""Pressure of a uniform planar source sheet in steady linearized supersonic flow.

Linear thickness theory (Puckett 1946, J. Aero. Sci. 13, "Supersonic wave drag of
thin airfoils"; Jones & Cohen 1960, "High speed wing theory", ch. 5): a thin
symmetric wing with half-thickness z = f(x, y) is a sheet of sources of strength
sigma = 2 U df/dx on its planform, and on the surface

    phi(x, y) = -(1/pi) ∬ (sigma/2) dx' dy' / sqrt((x-x')² - β²(y-y')²)   (fore-cone only)
    Cp = -2 (dphi/dx) / U.

Work in (x, eta) with eta = β y. For a region D of uniform slope eps = df/dx,
phi = -(U eps / (pi β)) ∬_D dx' deta' / sqrt((x-x')² - (eta-eta')²).

Two independent evaluations are given:

* ``edge_integral``, ``delta_sheet_J``, ``polygon_sheet_J`` (the closed form used by the references): differentiating
  phi in x moves the field point relative to D, so u = dphi/dx is a boundary flux,
      Cp = (2 eps / (pi β)) · J,   J = -∮_{∂D, ccw} deta' / sqrt(L1 L2),
  L1 = (x-x') - (eta-eta'), L2 = (x-x') + (eta-eta') (both > 0 in the fore-cone).
  On a straight edge L1, L2 are linear in eta' and the integral is elementary
  (arctan / asinh form, written so that the sonic edge is a regular limit).
  The flux is integrable except on a sonic edge through the field point.
* ``potential_by_rays`` (for cross-checks): the substitution
  eta - eta' = (x - x') sin(theta) removes the inverse square root,
  phi = -(U eps/(pi β)) ∫_{-pi/2}^{pi/2} ℓ(theta) dtheta with ℓ the length in x of
  the upstream ray inside D; Cp then follows by differentiating numerically.

2-D check of the constant: an unswept leading edge gives J = pi, Cp = 2 eps/β (Ackeret).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import integrate


def _atanc(z: float) -> float:
    """arctan(z)/z, regular at z = 0."""
    return 1.0 - z * z / 3.0 if z < 1e-6 else math.atan(z) / z


def _asinhc(z: float) -> float:
    """asinh(z)/z, regular at z = 0."""
    return 1.0 - z * z / 6.0 if z < 1e-6 else math.asinh(z) / z


def _edge_primitive(l1: float, l2: float, a1: float, b1: float, a2: float, b2: float) -> float:
    """Antiderivative of 1/sqrt(L1 L2), Li = ai - bi u, for b2 > 0, b1 > -b2, at the
    point where L1 = l1 >= 0 and L2 = l2 >= 0 (not both zero).

    The caller passes an exact zero where the edge meets a Mach line of the
    field point: near Li = 0 the primitive goes like sqrt(Li), so a rounding
    residue of 1e-17 would cost 3e-9.
    """
    if b1 <= 0.0:
        # supersonic edge (b1 < 0) and its sonic limit (b1 = 0)
        if l1 == 0.0:
            return -math.pi / math.sqrt(-b1 * b2)
        z = math.sqrt(-b1 * l2 / (b2 * l1))
        return -(2.0 / b2) * math.sqrt(l2 / l1) * _atanc(z)
    # subsonic edge: b1, b2 > 0; D = b2 L1 - b1 L2 is constant along the edge
    d = b2 * a1 - b1 * a2
    if d > 0.0:
        z = math.sqrt(b1 * l2 / d)
        return -(2.0 / math.sqrt(b2 * d)) * math.sqrt(l2) * _asinhc(z)
    if d < 0.0:
        return -(2.0 / math.sqrt(b1 * b2)) * math.asinh(math.sqrt(b2 * l1 / -d))
    raise ValueError("field point lies on the line of a subsonic edge: the flux is singular")


def edge_integral(x: float, eta: float, x0: float, eta0: float, slope: float,
                  u_lo: float, u_hi: float) -> float:
    """∫ deta' / sqrt(L1 L2) along the edge x' = x0 + slope (eta' - eta0), eta' in [u_lo, u_hi].

    Only the part inside the fore Mach cone of (x, eta) counts. ``slope`` is
    dx'/deta' in Prandtl–Glauert variables (|slope| < 1: supersonic edge).
    ``u_lo`` may be -inf and ``u_hi`` +inf. Returns a dimensionless number.
    """
    if slope <= -1.0:
        # mirror eta -> -eta so that the primitive's case analysis applies
        return edge_integral(x, -eta, x0, -eta0, -slope, -u_hi, -u_lo)
    a = x - x0 + slope * eta0  # x - x' = a - slope u
    a1, b1 = a - eta, slope - 1.0
    a2, b2 = a + eta, slope + 1.0
    lo, hi = u_lo, u_hi
    lo_on, hi_on = -1, -1  # which Li vanishes at the end point (-1: none, edge end)
    for i, (ai, bi) in enumerate(((a1, b1), (a2, b2))):
        if bi > 0.0 and ai / bi <= hi:
            hi, hi_on = ai / bi, i
        elif bi < 0.0 and ai / bi >= lo:
            lo, lo_on = ai / bi, i
        elif bi == 0.0 and ai <= 0.0:
            return 0.0
    if not hi > lo:
        return 0.0
    if math.isinf(lo) or math.isinf(hi):
        raise ValueError("edge reaches infinity inside the fore cone")

    def primitive(u: float, on: int) -> float:
        l1 = 0.0 if on == 0 else max(a1 - b1 * u, 0.0)
        l2 = 0.0 if on == 1 else max(a2 - b2 * u, 0.0)
        return _edge_primitive(l1, l2, a1, b1, a2, b2)

    return primitive(hi, hi_on) - primitive(lo, lo_on)


def delta_sheet_J(x: float, eta: float, apex_x: float, n: float) -> float:
    """Flux J of a uniform source sheet filling x' >= apex_x + |eta'|/n (an infinite delta).

    ``n`` = β cot(Λ) with Λ the edge sweep (n > 1 supersonic edges). The apex is
    on eta = 0. Cp = (2 eps/(pi β)) J. J is conical: it depends on
    eta/(x - apex_x) only.
    """
    s = 1.0 / n
    right = edge_integral(x, eta, apex_x, 0.0, s, 0.0, math.inf) if x > apex_x else 0.0
    left = edge_integral(x, eta, apex_x, 0.0, -s, -math.inf, 0.0) if x > apex_x else 0.0
    return right + left


def polygon_sheet_J(x: float, eta: float, vertices: np.ndarray) -> float:
    """Flux J of a uniform source sheet on a polygon (vertices (x, eta), counter-clockwise).

    J = -∮ deta'/sqrt(L1 L2); edges parallel to x carry no flux. Cp = (2 eps/(pi β)) J.
    """
    v = np.asarray(vertices, dtype=float)
    total = 0.0
    for i in range(len(v)):
        (xa, ea), (xb, eb) = v[i], v[(i + 1) % len(v)]
        if eb == ea:
            continue
        slope = (xb - xa) / (eb - ea)
        lo, hi = min(ea, eb), max(ea, eb)
        value = edge_integral(x, eta, xa, ea, slope, lo, hi)
        total += value if eb < ea else -value
    return total


def _ray_length(x: float, eta: float, theta: float, halfplanes: np.ndarray) -> float:
    """Length in x of the upstream ray (x - xi, eta - xi sin(theta)), xi > 0, inside the
    convex region {p : halfplanes[:, :2] · p <= halfplanes[:, 2]}."""
    lo, hi = 0.0, math.inf
    d = np.array([-1.0, -math.sin(theta)])
    for nx, ny, c in halfplanes:
        nd = nx * d[0] + ny * d[1]
        rest = c - (nx * x + ny * eta)
        if nd > 0.0:
            hi = min(hi, rest / nd)
        elif nd < 0.0:
            lo = max(lo, rest / nd)
        elif rest < 0.0:
            return 0.0
    return max(hi - lo, 0.0) if math.isfinite(hi) else math.inf


def potential_by_rays(x: float, eta: float, halfplanes: np.ndarray, kinks=()) -> float:
    """∬_D dx' deta' / sqrt((x-x')² - (eta-eta')²) over a convex D (upstream-bounded).

    Cross-check path, independent of the flux formula. ``halfplanes`` rows are
    (nx, ny, c) meaning nx x' + ny eta' <= c. ``kinks``: vertices of D, whose ray
    angles are passed to the quadrature as break points.
    """
    points = []
    for vx, ve in kinks:
        if vx < x and abs(eta - ve) < x - vx:
            points.append(math.asin((eta - ve) / (x - vx)))
    value, _ = integrate.quad(lambda th: _ray_length(x, eta, th, halfplanes),
                              -math.pi / 2, math.pi / 2, points=sorted(points) or None,
                              epsabs=1e-14, epsrel=1e-13, limit=400)
    return value


def delta_halfplanes(apex_x: float, n: float) -> np.ndarray:
    """Half-plane rows of the infinite delta x' >= apex_x + |eta'|/n."""
    return np.array([[-n, 1.0, -n * apex_x], [-n, -1.0, -n * apex_x]])
