"""Influence integrals P1, P2 of one bilinear element on one collocation point (eqs. 9–14).

Geometry (Prandtl–Glauert coordinates, docs/NOTATION.md). The element's corners C_k are
given in the order (ξ1, ξ2) = (−1,−1), (+1,−1), (+1,+1), (−1,+1); the bilinear map is
X(ξ) = Σ f_k(ξ) C_k with f_k = (1 + s1_k ξ1)(1 + s2_k ξ2)/4, s1 = (−1, 1, 1, −1),
s2 = (−1, −1, 1, 1). Tangents a1 = ∂X/∂ξ1, a2 = ∂X/∂ξ2; the unit normal is
N = (a1 × a2)/|a1 × a2| (right-handed with the corner order: counter-clockwise corners
seen from the side N points to), dΣ = |a1 × a2| dξ1 dξ2. The conormal is
N' = (−N_X, N_Y, N_Z) and ∂/∂N' = N'·∇ acts on the integration point X.
R = X − X* (integration point minus collocation point), ΔX = R_X,
R'² = Q = R⊙R = R_X² − R_Y² − R_Z², H = 1 in the fore-cone R_X < 0, Q > 0.

Computed (complex, shape (4,) each, dimensionless in PG units of length):

    P1_k = ∫ f_k K1 H/R' dΣ                                         (eq. 13 with eq. 9)
    P2_k = FP ∫ f_k ∂/∂N' [ (e^{−SΘ+} + e^{−SΘ−}) H/R' ] dΣ        (eq. 14, complete)
         = FP ∫ f_k [ K2 (N·R)/R'³ − S M N_X K1 /R' ] H dΣ

The second form follows from ∂(1/R')/∂N' = (N·R)/R'³, ∂R'/∂N' = −(N·R)/R' and
∂ΔX/∂N' = −N_X: differentiating K1/R' = 2cosh(SR') e^{SMΔX}/R' gives K2 (N·R)/R'³
(the eq. 11 factor) plus −S M N_X K1/R' from the phase e^{SMΔX}; eq. 9 leaves that term
implicit, it vanishes only on panels with N_X = 0 (derivation in docs/BEM_DERIVATION.md).
FP is the Hadamard finite part on the cone (= the derivative of the convergent source
integral with respect to X*, see :mod:`.quadrature`).

Degenerate positions: a corner on the cone is regular (P2 continuous, √-type). When the
cone is tangent to an edge, P1 has a kink and P2 a jump as X* crosses that position; the
value returned there is the mean of the two one-sided limits (evaluated at X* ± 1e-8 of
the element size along X), the symmetric derivative of P1. The collocation point on the
element (its own element, an edge, a corner) is integrated with geometric grading
towards the apex line; off the surface but closer than ~1e-6 element sizes the doublet
integral is not resolved (it changes by O(1) over that distance). A Mach-inclined element
raises InputError.

kernel="constant" is the paper's eq. 12: K1, K2 taken at the element centroid ξ = 0 and
put in front of the steady integrals ∫f_k H/R' dΣ and FP∫f_k ∂/∂N'(H/R') dΣ (no phase
term); kept for comparison with the default "exact" kernel.

Method: iterated integration, outer over ξ2 (split at the breakpoints where the cone
meets the edges ξ1 = ±1 or is tangent to a line ξ2 = const, with root substitutions),
inner along ξ1 where R is linear so R'² is a quadratic with closed-form roots; see
:mod:`.quadrature`. Elements wholly inside the cone go through the same rule (no roots:
plain Gauss, or the substitution when the cone passes close to an edge).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from solver_core.errors import InputError
from solver_core.aero.bem.common.kernels import kernel_k1_k2
from solver_core.aero.bem.reference.quadrature import line_rule, outer_rule, real_breakpoints

__all__ = [
    "ElementInfluence", "element_influence", "bilinear_coefficients", "check_element",
    "cone_breakpoints", "integrate_element", "S1", "S2", "MACH_INCLINED_TOL",
]

S1 = np.array([-1.0, 1.0, 1.0, -1.0])
S2 = np.array([-1.0, -1.0, 1.0, 1.0])
#: |N⊙N| below this (N the unit normal) makes an element Mach-inclined: R' degenerates on it.
MACH_INCLINED_TOL = 1e-6
#: Default Gauss points per piece (inner, outer) of the reference path.
DEFAULT_ORDER = (16, 16)
_SUP = np.array([1.0, -1.0, -1.0])


@dataclass(frozen=True)
class ElementInfluence:
    """Source (P1) and complete doublet (P2) integrals of the four corner shape functions."""

    P1: np.ndarray  # (4,) complex
    P2: np.ndarray  # (4,) complex
    inside: str     # "outside", "inside" (wholly) or "cut"


def _sdot(a, b):
    """Supersonic dot a⊙b = a_x b_x − a_y b_y − a_z b_z over the last axis."""
    return a[..., 0] * b[..., 0] - a[..., 1] * b[..., 1] - a[..., 2] * b[..., 2]


def bilinear_coefficients(corners):
    """(c0, c1, c2, c12), each (3,): X(ξ) = c0 + c1 ξ1 + c2 ξ2 + c12 ξ1 ξ2."""
    C = np.asarray(corners, dtype=float)
    c0 = C.sum(axis=0) / 4.0
    c1 = (-C[0] + C[1] + C[2] - C[3]) / 4.0
    c2 = (-C[0] - C[1] + C[2] + C[3]) / 4.0
    c12 = (C[0] - C[1] + C[2] - C[3]) / 4.0
    return c0, c1, c2, c12


def check_element(corners, collocation, name="element"):
    """Validate shapes and geometry; returns float arrays (corners (4,3), collocation (3,)).

    Raises InputError for wrong shapes, non-finite values, a degenerate (zero-area)
    element or a Mach-inclined one (|N⊙N| < MACH_INCLINED_TOL somewhere on it, or a
    change of sign of N⊙N across it: R' would degenerate on the element).
    """
    C = np.asarray(corners, dtype=float)
    P = np.asarray(collocation, dtype=float)
    if C.shape != (4, 3):
        raise InputError(f"{name}.corners: shape {C.shape}: must be (4, 3)")
    if P.shape != (3,):
        raise InputError(f"{name}.collocation: shape {P.shape}: must be (3,)")
    if not (np.all(np.isfinite(C)) and np.all(np.isfinite(P))):
        raise InputError(f"{name}: corners {C.tolist()} / collocation {P.tolist()}: must be finite")
    c0, c1, c2, c12 = bilinear_coefficients(C)
    size = max(np.max(np.abs(C - c0)), 1e-300)
    samples = [(-1, -1), (1, -1), (1, 1), (-1, 1), (0, 0)]
    nn = []
    for x1, x2 in samples:
        n = np.cross(c1 + c12 * x2, c2 + c12 * x1)
        area = np.linalg.norm(n)
        if area <= 1e-12 * size * size:
            raise InputError(f"{name}.corners = {C.tolist()}: degenerate element (zero area at "
                             f"xi = ({x1}, {x2}))")
        unit = n / area
        nn.append(float(_sdot(unit, unit)))
    nn = np.array(nn)
    if np.any(np.abs(nn) < MACH_INCLINED_TOL) or (nn.min() < 0.0 < nn.max()):
        raise InputError(f"{name}.corners = {C.tolist()}: Mach-inclined element (N.N supersonic "
                         f"= {nn.min():.3g}..{nn.max():.3g}, must stay away from 0): R' degenerates")
    return C, P


def _line_polynomials(coeffs, apex):
    """A(v), B(v), C(v) (highest power first) of Q(t) = A t² + 2B t + C on the line ξ2 = v."""
    c0, c1, c2, c12 = coeffs
    p0 = c0 - np.asarray(apex, dtype=float)
    A = [_sdot(c12, c12), 2.0 * _sdot(c1, c12), _sdot(c1, c1)]
    B = [_sdot(c2, c12), _sdot(p0, c12) + _sdot(c2, c1), _sdot(p0, c1)]
    Cq = [_sdot(c2, c2), 2.0 * _sdot(p0, c2), _sdot(p0, p0)]
    return A, B, Cq


def _discriminant(coeffs, apex):
    """disc(v) = B² − A C (quartic, highest power first): the lines ξ2 = v with disc = 0
    are tangent to the cone curve (or pass through the apex)."""
    A, B, Cq = _line_polynomials(coeffs, apex)
    return np.polysub(np.polymul(B, B), np.polymul(A, Cq))


def cone_breakpoints(coeffs, apex):
    """Values of ξ2 where the fore-cone of ``apex`` meets the edges ξ1 = ±1 or becomes
    tangent to a line ξ2 = const (real roots of quadratics/quartic in ξ2, any location)."""
    c0, c1, c2, c12 = coeffs
    p0 = c0 - np.asarray(apex, dtype=float)
    polys = []
    for sgn in (-1.0, 1.0):
        e0, e1 = p0 + sgn * c1, c2 + sgn * c12
        polys.append([_sdot(e1, e1), 2.0 * _sdot(e0, e1), _sdot(e0, e0)])
    polys.append(_discriminant(coeffs, apex))
    return real_breakpoints(polys)


def apex_lines(coeffs, apex, reach=0.5):
    """Lines ξ2 = v that pass through (or, complex v, near) the cone apex: roots of the
    discriminant with a timelike line direction (A > 0). Returns (Re v, |Im v|) pairs
    with |Im v| ≤ reach and Re v within reach of [−1, 1]."""
    A_p, _, _ = _line_polynomials(coeffs, apex)
    disc = np.trim_zeros(np.asarray(_discriminant(coeffs, apex), float), "f")
    if disc.size < 2 or not np.any(disc):
        return []
    out = []
    for z in np.roots(disc):
        v, d = float(z.real), abs(float(z.imag))
        if d > reach or v < -1.0 - reach or v > 1.0 + reach:
            continue
        if np.polyval(A_p, v) > 0.0:
            out.append((v, d if d > 1e-9 * (1.0 + abs(v)) else 0.0))
    return out


def tangency_terms(coeffs, apex, tol=1e-12):
    """Points where a line ξ2 = v_c touches the cone curve inside the element, with the
    weight of the finite-part residue they add to the iterated doublet integral.

    The iterated finite part (inner FP along ξ1, then outer integral) differs from the
    surface finite part at such points: the inner FP of the vanishing chord is zero,
    while its analytic continuation carries a pole of the outer integral. Continuing
    both in the exponent λ of Q^λ (the chord Q = |A|(L² − s²), L² = disc/A²) gives the
    missing term −2π h(t_m, v_c) |A|^{1/2} / |disc'(v_c)| for the doublet numerator h
    (h Q^(-3/2) the integrand), t_m = −B/A the touching point.
    Returns a list of (t_m, v_c, weight).
    """
    A_p, B_p, C_p = _line_polynomials(coeffs, apex)
    disc = _discriminant(coeffs, apex)
    ddisc = np.polyder(disc) if len(disc) > 1 else np.zeros(1)
    out = []
    for vc in real_breakpoints([disc]):
        if not (-1.0 - tol <= vc <= 1.0 + tol):
            continue
        for _ in range(2):  # polish the root (np.roots gives ~1e-15 relative for simple roots)
            d1 = np.polyval(ddisc, vc)
            if d1 != 0.0:
                vc -= np.polyval(disc, vc) / d1
        A, B = np.polyval(A_p, vc), np.polyval(B_p, vc)
        d1 = np.polyval(ddisc, vc)
        if not A < 0.0 or d1 == 0.0:
            continue  # timelike line through the apex, or a degenerate double tangency
        tm = -B / A
        if not (-1.0 < tm < 1.0):
            continue
        c0, c1, c2, c12 = coeffs
        R = c0 - apex + c1 * tm + c2 * vc + c12 * tm * vc
        if R[0] >= 0.0:
            continue  # tangency with the aft nappe
        if vc <= -1.0 + tol and d1 < 0.0 or vc >= 1.0 - tol and d1 > 0.0:
            continue  # the chord lies outside the element
        out.append((tm, min(max(vc, -1.0), 1.0), -2.0 * np.pi * np.sqrt(-A) / abs(d1)))
    return out


def _classify(coeffs, apex):
    """'outside' if the element's bounding ball misses the fore-cone of apex, else 'maybe'."""
    c0, c1, c2, c12 = coeffs
    radius = np.linalg.norm(c1) + np.linalg.norm(c2) + np.linalg.norm(c12)
    d = c0 - apex
    axial = -d[0]                     # distance upstream of the apex
    radial = np.hypot(d[1], d[2])
    if radial <= axial:
        return "maybe"
    # distance from the centre to the (45°) solid cone
    if axial + radial >= 0.0:
        dist = (radial - axial) / np.sqrt(2.0)
    else:
        dist = np.hypot(axial, radial)
    return "outside" if dist > radius * (1.0 + 1e-12) else "maybe"


def integrate_element(coeffs, apex, integrand, order=DEFAULT_ORDER, regions=()):
    """Iterated cone-aware integral of ``integrand`` over the element.

    ``integrand(t, v, R, n, W1, W3) -> (m,) complex`` returns the contribution of one
    line ξ2 = v at nodes ξ1 = t (R = X − X*, shape (nt, 3); n = a1 × a2, shape (nt, 3);
    W1, W3 the line weights of Q^(-1/2), Q^(-3/2)). ``regions`` is a sequence of
    (auxiliary apex (3,), inside: bool) restricting the domain to the inside/outside of
    other Mach fore-cones (regular boundaries; used by the error study).
    """
    c0, c1, c2, c12 = coeffs
    n_in, n_out = order
    p0 = c0 - apex
    bps = list(cone_breakpoints(coeffs, apex))
    aux = []
    for a_apex, a_inside in regions:
        a_apex = np.asarray(a_apex, dtype=float)
        bps += cone_breakpoints(coeffs, a_apex)
        aux.append((c0 - a_apex, bool(a_inside)))
    vs, wv = outer_rule(sorted(bps), n_out, apex_lines=apex_lines(coeffs, apex))
    total = None
    for v, w in zip(vs, wv):
        P = p0 + c2 * v
        D = c1 + c12 * v
        A, B, C = _sdot(D, D), _sdot(P, D), _sdot(P, P)
        cuts, keep = (), None
        if aux:
            from solver_core.aero.bem.reference.quadrature import quadratic_roots
            cuts = []
            tests = []
            for pa0, a_inside in aux:
                Pa = pa0 + c2 * v
                cuts += quadratic_roots(_sdot(D, D), _sdot(Pa, D), _sdot(Pa, Pa))
                tests.append((Pa, a_inside))

            def keep(tm, tests=tests, D=D):
                for Pa, a_inside in tests:
                    Ra = Pa + D * tm
                    ins = _sdot(Ra, Ra) > 0.0 and Ra[0] < 0.0
                    if ins != a_inside:
                        return False
                return True
        Qc = None
        if A != 0.0:
            Rc = P - D * (B / A)
            Qc = _sdot(Rc, Rc)
        t, W1, W3 = line_rule(A, B, C, P[0], D[0], n_in, extra_cuts=cuts, keep=keep, Qc=Qc)
        if t.size == 0:
            continue
        R = P[None, :] + t[:, None] * D[None, :]
        n = np.cross(np.broadcast_to(D, R.shape), c2[None, :] + t[:, None] * c12[None, :])
        contrib = w * integrand(t, v, R, n, W1, W3)
        total = contrib if total is None else total + contrib
    for tm, vc, weight in tangency_terms(coeffs, apex):
        if aux and not _in_regions(aux, c2, c12, c1, vc, tm):
            continue
        t = np.array([tm])
        R = (p0 + c2 * vc + (c1 + c12 * vc) * tm)[None, :]
        n = np.cross(c1 + c12 * vc, c2 + c12 * tm)[None, :]
        contrib = integrand(t, vc, R, n, np.zeros(1), np.array([weight]))
        total = contrib if total is None else total + contrib
    return total


def _in_regions(aux, c2, c12, c1, v, t):
    for pa0, a_inside in aux:
        Ra = pa0 + c2 * v + (c1 + c12 * v) * t
        if (_sdot(Ra, Ra) > 0.0 and Ra[0] < 0.0) != a_inside:
            return False
    return True


def _shape_functions(t, v):
    """f_k at (ξ1 = t (nt,), ξ2 = v scalar): shape (4, nt)."""
    return (1.0 + S1[:, None] * t[None, :]) * (1.0 + S2[:, None] * v) / 4.0


def element_influence(corners, collocation, *, S=0j, mach=None, kernel="exact",
                      order=DEFAULT_ORDER) -> ElementInfluence:
    """P1, P2 (eqs. 13–14 with the kernels of eqs. 10–11) of one element; reference path.

    corners (4, 3) and collocation (3,) in PG coordinates (module docstring for the corner
    order, normal and signs); S the PG Laplace variable (S = i k_l M/β, see
    :func:`solver_core.aero.bem.common.kernels.laplace_variable`); ``mach`` is needed when S ≠ 0
    (the phase e^{SMΔX}); kernel "exact" (K1, K2 varying over the element) or "constant"
    (eq. 12); ``order`` = Gauss points per piece (inner, outer).
    Raises InputError for bad shapes, non-finite input, degenerate or Mach-inclined elements.
    """
    C, Xs = check_element(corners, collocation)
    S = complex(S)
    if kernel not in ("exact", "constant"):
        raise InputError(f"kernel = {kernel!r}: must be 'exact' or 'constant'")
    if S != 0 and (mach is None or not np.isfinite(mach) or mach <= 1.0):
        raise InputError(f"mach = {mach!r}: an M > 1 is needed when S = {S} != 0")
    M = float(mach) if mach is not None else 0.0
    coeffs = bilinear_coefficients(C)
    zero = np.zeros(4, dtype=complex)
    if _edge_tangent(coeffs, Xs):
        # P2 jumps when the cone touches an edge (P1 has a kink there): return the mean
        # of the two one-sided limits, i.e. the symmetric derivative of P1 (module doc).
        eps = 1e-8 * max(np.max(np.abs(C - coeffs[0])), 1e-300)
        shift = np.array([eps, 0.0, 0.0])
        a = element_influence(C, Xs + shift, S=S, mach=mach, kernel=kernel, order=order)
        b = element_influence(C, Xs - shift, S=S, mach=mach, kernel=kernel, order=order)
        return ElementInfluence(0.5 * (a.P1 + b.P1), 0.5 * (a.P2 + b.P2), "cut")
    if _classify(coeffs, Xs) == "outside":
        return ElementInfluence(zero, zero.copy(), "outside")

    if kernel == "exact":
        def integrand(t, v, R, n, W1, W3):
            f = _shape_functions(t, v)
            Q = _sdot(R, R)
            K1, K2 = kernel_k1_k2(Q, R[:, 0], S, M)
            area = np.linalg.norm(n, axis=1)
            Rn = np.einsum("ij,ij->i", R, n)
            p1 = f @ (W1 * K1 * area)
            p2 = f @ (W3 * K2 * Rn - S * M * W1 * K1 * n[:, 0])
            return np.concatenate([p1, p2])
    else:
        def integrand(t, v, R, n, W1, W3):
            f = _shape_functions(t, v)
            area = np.linalg.norm(n, axis=1)
            Rn = np.einsum("ij,ij->i", R, n)
            return np.concatenate([f @ (W1 * area), f @ (W3 * Rn)]).astype(complex)

    total = integrate_element(coeffs, Xs, integrand, order)
    if total is None:
        return ElementInfluence(zero, zero.copy(), "outside")
    P1, P2 = total[:4].astype(complex), total[4:].astype(complex)
    if kernel == "constant":
        K1c, K2c = kernel_k1_k2(_sdot(coeffs[0] - Xs, coeffs[0] - Xs), coeffs[0][0] - Xs[0], S, M)
        P1, P2 = complex(K1c) * P1, complex(K2c) * P2
    return ElementInfluence(P1, P2, _inside_state(C, Xs))


def _edge_tangent(coeffs, apex, tol=1e-12):
    """True when the fore-cone touches one of the four straight edges inside its span."""
    c0, c1, c2, c12 = coeffs
    p0 = c0 - apex
    edges = []
    for sgn in (-1.0, 1.0):
        edges.append((p0 + sgn * c1, c2 + sgn * c12))      # ξ1 = ±1, parameter ξ2
        edges.append((p0 + sgn * c2, c1 + sgn * c12))      # ξ2 = ±1, parameter ξ1
    for e0, e1 in edges:
        A, B, Cq = _sdot(e1, e1), _sdot(e0, e1), _sdot(e0, e0)
        if A >= 0.0:
            continue  # timelike or null edge: crosses the cone, never touches it
        if abs(B * B - A * Cq) <= tol * (B * B + abs(A * Cq)):
            tm = -B / A
            if -1.0 <= tm <= 1.0 and (e0 + e1 * tm)[0] < 0.0:
                return True
    return False


def _inside_state(C, Xs):
    R = C - Xs
    inside = (_sdot(R, R) > 0.0) & (R[:, 0] < 0.0)
    return "inside" if inside.all() else "cut"
