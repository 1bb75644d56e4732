"""Piston-theory aerodynamics on the wing's planform grid (the paper's Table 4 comparison).

Each surface point acts as a piston pushing into a locally 1-D flow:

    p − p∞ = ρa² [C1 ε + C2 ε² + C3 ε³],   ε = v_n / a,

v_n the normal velocity of the surface into the fluid, C1 = 1, C2 = (γ+1)/4,
C3 = (γ+1)/12 (Ashley & Zartarian 1956), or with ``van_dyke=True`` the first two
replaced by Van Dyke's second-order-theory values C1 = M/β,
C2 = (M⁴(γ+1) − 4β²)/(4β⁴) (C3 unchanged, as in Nastran's piston-theory option).

Linearisation (derived here; METHOD.md §4). Upper surface z_u = z_t + w − αx, lower
z_l = −z_t + w − αx, z_t the half thickness, α a mean incidence (nose up), w the motion.
With g = ∂z_t/∂x, M = U/a and the motion's downwash w_a = U ∂w/∂x + iω w:
ε_u = M(g − α) + w_a/a, ε_l = M(g + α) − w_a/a. Keeping terms linear in w_a,

    Δp = p_l − p_u = −(4q/M) · B · w_a/U,
    B  = C1 + 2C2·M·g + 3C3·M²(g² + α²)          (ρa = 2q/(UM))

(the α-linear and g·α terms cancel between the surfaces). Δp is positive up, so a
surface moving up (w_a > 0) is pushed down. The options select the bracket:

* ``thickness=False``: g = 0, B = C1 (+ 3C3M²α² at ``order=3``);
* ``order=1``: terms of B linear in the steady slopes, B = C1 + 2C2·M·g. With the
  Van Dyke C1, C2 this is exactly eq. 22's thickness factor times 2/β;
* ``order=3``: the whole linearised cubic, B = C1 + 2C2·M·g + 3C3·M²(g² + α²).

``surfaces="upper"`` models a panel wetted on one side (panel flutter): only the upper
surface's piston, net force −p_u: −(2q/M)[C1 + 2C2M(g−α) + 3C3M²(g−α)²]·w_a/U.

Nodal forces follow eq. 26: F_n = ∫ N_n Δp dA with the bilinear shape functions N of
the planform grid, w_a interpolated with the same N from its nodal values. Hence
F/q = −(4/M) C_B (∂w/∂x + i(k/b) w), C_B = ∫ N B Nᵀ dA, and for modes W, S

    Q(k) = Q0 + ik·Q1,  Q0 = −(4/M) Wᵀ C_B S,  Q1 = −(4/(M b)) Wᵀ C_B W   exactly.
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np
import scipy.sparse as sp

from solver_core.errors import InputError

__all__ = ["PistonAeroModel", "piston_coefficients", "pressure_bracket", "piston_Q0_Q1",
           "GAMMA_AIR", "PistonInputError",
           "weighted_mass_matrices", "structured_quads", "wing_planform_mesh"]

GAMMA_AIR = 1.4

# 3×3 Gauss–Legendre rule on [-1, 1]: the integrand N_a N_b |J| B is biquadratic
# times bilinear for a constant B, integrated exactly except for the slope variation.
_G3 = np.array([-math.sqrt(0.6), 0.0, math.sqrt(0.6)])
_W3 = np.array([5.0, 8.0, 5.0]) / 9.0


class PistonInputError(InputError):
    """Invalid argument of the piston-theory model (Mach, k, option, mesh)."""


def piston_coefficients(mach: float, *, van_dyke: bool = False,
                        gamma: float = GAMMA_AIR) -> tuple[float, float, float]:
    """(C1, C2, C3) of the piston polynomial at Mach ``mach`` (dimensionless)."""
    _check_mach(mach, van_dyke)
    c3 = (gamma + 1.0) / 12.0
    if not van_dyke:
        return 1.0, (gamma + 1.0) / 4.0, c3
    beta2 = mach * mach - 1.0
    return (mach / math.sqrt(beta2),
            (mach**4 * (gamma + 1.0) - 4.0 * beta2) / (4.0 * beta2 * beta2), c3)


def pressure_bracket(mach: float, half_thickness_slope: np.ndarray, *, order: int = 1,
                     thickness: bool = True, van_dyke: bool = False, incidence: float = 0.0,
                     gamma: float = GAMMA_AIR, surfaces: str = "both") -> np.ndarray:
    """The bracket B of Δp = −(4q/M)·B·w_a/U (module docstring) at each given slope g."""
    c1, c2, c3 = piston_coefficients(mach, van_dyke=van_dyke, gamma=gamma)
    g = np.asarray(half_thickness_slope, float) if thickness else np.zeros(
        np.shape(half_thickness_slope))
    if surfaces == "upper":
        g = g - incidence       # the one wetted surface sees g − α
        b = c1 + 2.0 * c2 * mach * g
        return b + (3.0 * c3 * mach**2 * g * g if order == 3 else 0.0)
    b = c1 + 2.0 * c2 * mach * g
    if order == 3:
        b = b + 3.0 * c3 * mach**2 * (g * g + incidence**2)
    return b


def _check_mach(mach: float, van_dyke: bool) -> None:
    if isinstance(mach, bool) or not (isinstance(mach, (int, float, np.floating, np.integer))
                                      and math.isfinite(mach) and mach > 1.0):
        raise PistonInputError(f"piston theory: mach = {mach!r}: must be a finite number > 1")
    if van_dyke and mach < 1.05:
        raise PistonInputError(
            f"piston theory (Van Dyke): mach = {mach!r}: must be ≥ 1.05 (C2 ~ 1/β⁴ blows up)")


def _bilinear(xi: np.ndarray, eta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Shape functions and their ξ, η derivatives, corners ordered (−,−),(+,−),(+,+),(−,+)."""
    sx = np.array([-1.0, 1.0, 1.0, -1.0])
    sy = np.array([-1.0, -1.0, 1.0, 1.0])
    n = 0.25 * (1 + np.outer(xi, sx)) * (1 + np.outer(eta, sy))
    dn_dxi = 0.25 * sx[None, :] * (1 + np.outer(eta, sy))
    dn_deta = 0.25 * (1 + np.outer(xi, sx)) * sy[None, :]
    return n, dn_dxi, dn_deta


def weighted_mass_matrices(node_xy: np.ndarray, quads: np.ndarray,
                           weights: list[Callable[[np.ndarray, np.ndarray], np.ndarray]]
                           ) -> list[sp.csr_matrix]:
    """∫ N f Nᵀ dA (m²) over bilinear quads, one sparse (n_nodes, n_nodes) matrix per f.

    ``node_xy`` (n_nodes, 2) in m; ``quads`` (n_el, 4) node indices counter-clockwise;
    each f maps x, y arrays (m) to a dimensionless weight.
    """
    gx, gy = np.meshgrid(_G3, _G3, indexing="ij")
    gw = np.outer(_W3, _W3).ravel()
    n, dxi, deta = _bilinear(gx.ravel(), gy.ravel())          # (9, 4)
    corners = node_xy[quads]                                  # (n_el, 4, 2)
    xg = np.einsum("ga,eac->egc", n, corners)                 # (n_el, 9, 2)
    j_xi = np.einsum("ga,eac->egc", dxi, corners)
    j_eta = np.einsum("ga,eac->egc", deta, corners)
    det = j_xi[..., 0] * j_eta[..., 1] - j_xi[..., 1] * j_eta[..., 0]
    if np.any(det <= 0.0):
        bad = int(np.argmax(np.any(det <= 0.0, axis=1)))
        raise PistonInputError(f"piston theory: element {bad} is inverted or degenerate")
    rows = np.repeat(quads, 4, axis=1).ravel()
    cols = np.tile(quads, (1, 4)).ravel()
    size = node_xy.shape[0]
    out = []
    for f in weights:
        fw = f(xg[..., 0], xg[..., 1]) * det * gw[None, :]    # (n_el, 9)
        local = np.einsum("eg,ga,gb->eab", fw, n, n)         # (n_el, 4, 4)
        out.append(sp.coo_matrix((local.ravel(), (rows, cols)), shape=(size, size)).tocsr())
    return out


class PistonAeroModel:
    """Piston theory (module docstring) as an :class:`~solver_core.aero.model.AeroModel`.

    Force points are the nodes of the wing's planform grid (``n_chord`` × ``n_span``
    bilinear quads; defaults from ``wing.aero_mesh``). ``order`` 1 or 3, ``thickness``,
    ``van_dyke``, ``incidence`` (rad) and ``surfaces`` select the bracket B.
    """

    method = "piston"

    def __init__(self, wing=None, *, thickness: bool = True, order: int = 1,
                 van_dyke: bool = False, n_chord: int | None = None, n_span: int | None = None,
                 incidence: float = 0.0, gamma: float = GAMMA_AIR, surfaces: str = "both",
                 node_xy: np.ndarray | None = None, quads: np.ndarray | None = None,
                 half_thickness_slope_x: Callable | None = None):
        if order not in (1, 3):
            raise PistonInputError(f"piston theory: order = {order!r}: must be 1 or 3")
        if surfaces not in ("both", "upper"):
            raise PistonInputError(
                f"piston theory: surfaces = {surfaces!r}: must be 'both' or 'upper'")
        if not (math.isfinite(incidence) and abs(incidence) < 0.5):
            raise PistonInputError(
                f"piston theory: incidence = {incidence!r} rad: must be finite, |α| < 0.5")
        if wing is not None:
            from solver_core.resource_estimate import check_grid_model
            from solver_core.wing.definition import MAX_AERO_DIVISIONS, is_division_count
            nc = n_chord if n_chord is not None else wing.aero_mesh.n_chord
            ns = n_span if n_span is not None else wing.aero_mesh.n_span
            for name, value in (("n_chord", nc), ("n_span", ns)):
                # the wing file's bound: an override (a precompute's aero_mesh, qtable's
                # --aero-mesh) is no way around it
                if not is_division_count(value, MAX_AERO_DIVISIONS):
                    raise PistonInputError(f"piston theory mesh: {name} = {value!r}: must be an "
                                           f"integer in [1, {MAX_AERO_DIVISIONS}]")
            # before the mesh and its matrices are allocated
            check_grid_model("piston", int(nc), int(ns), source=getattr(wing, "source_path", ""))
            node_xy, quads = wing_planform_mesh(wing, n_chord, n_span)
            half_thickness_slope_x = wing.half_thickness_slope_x
        elif node_xy is None or quads is None:
            raise PistonInputError("piston theory: give a wing, or node_xy and quads")
        self.thickness = bool(thickness)
        self.order, self.van_dyke, self.incidence = order, bool(van_dyke), float(incidence)
        self.gamma, self.surfaces = float(gamma), surfaces
        self.points = np.asarray(node_xy, float)
        self.quads = np.asarray(quads, int)
        slope = half_thickness_slope_x if (self.thickness and half_thickness_slope_x) else None
        one = lambda x, y: np.ones_like(x)
        fs = [one]
        #: (least, greatest) half-thickness slope g at the quadrature points: the range over
        #: which pressure_matrix checks the bracket B stays positive
        self.slope_range = (0.0, 0.0)
        if slope is not None:
            sampled = {}

            def g_at(x, y):
                # the g and g² weights are evaluated at the same points: compute g once
                if sampled.get("x") is not x:
                    sampled["x"], sampled["g"] = x, np.asarray(slope(x, y), float)
                return sampled["g"]

            fs += [g_at, lambda x, y: g_at(x, y) ** 2]
        # B is a quadratic in g with Mach-dependent coefficients, so three Mach-free
        # matrices ∫N Nᵀ, ∫N g Nᵀ, ∫N g² Nᵀ serve every Mach number.
        mats = weighted_mass_matrices(self.points, self.quads, fs)
        self._c_one = mats[0]
        self._c_g, self._c_gg = (mats[1], mats[2]) if slope is not None else (None, None)
        if slope is not None and sampled.get("g") is not None and sampled["g"].size:
            g = sampled["g"]
            if not np.all(np.isfinite(g)):
                raise PistonInputError("piston theory: the wing's thickness slope is not finite "
                                       "at every quadrature point")
            self.slope_range = (float(g.min()), float(g.max()))

    def pressure_matrix(self, mach: float) -> sp.csr_matrix:
        """C_B = ∫ N B Nᵀ dA (m²), sparse (n_points, n_points), at Mach ``mach``."""
        c1, c2, c3 = piston_coefficients(mach, van_dyke=self.van_dyke, gamma=self.gamma)
        half = self.surfaces == "upper"
        alpha = -self.incidence if half else self.incidence
        # B = b0 + b1 g + b2 g²; for one surface g → g − α gives the α terms in b0, b1.
        b0 = c1 + (2 * c2 * mach * alpha if half else 0.0)
        b0 += 3 * c3 * mach**2 * alpha**2 if self.order == 3 else 0.0
        mat = b0 * self._c_one
        if self._c_g is not None:
            b1 = 2 * c2 * mach + (6 * c3 * mach**2 * alpha if (half and self.order == 3) else 0)
            b2 = 3 * c3 * mach**2 if self.order == 3 else 0.0
            self._check_bracket(mach, b0, b1, b2)
            mat = mat + b1 * self._c_g
            if self.order == 3:
                mat = mat + b2 * self._c_gg
        return (0.5 if half else 1.0) * mat

    def _check_bracket(self, mach: float, b0: float, b1: float, b2: float) -> None:
        """Refuse a Mach number at which B = b0 + b1·g + b2·g² is ≤ 0 somewhere on the wing.

        B is the local piston stiffness: the pressure a surface's downwash raises. The exact
        simple-wave piston keeps it positive (down to a vacuum); the first-order bracket
        1 + ((γ+1)/2)·M·g turns negative on an aft slope g < −2/((γ+1)M), where its series in
        M·g is long past its range, and the wing there would be pulled by its own motion
        (found by the fuzz campaign: a chord-fraction bevel on a pointed tip, slope growing
        toward the tip, gave negative outboard lift slopes and exit 0)."""
        g_low, g_high = self.slope_range
        candidates = [g_low, g_high]
        if b2 > 0.0 and g_low < -b1 / (2.0 * b2) < g_high:
            candidates.append(-b1 / (2.0 * b2))
        values = [b0 + b1 * g + b2 * g * g for g in candidates]
        worst = int(np.argmin(values))
        if values[worst] <= 0.0:
            raise PistonInputError(
                f"piston theory at Mach {mach:g} (order {self.order}): the wing's half-thickness "
                f"slope reaches dz/dx = {candidates[worst]:.4g}, where the pressure bracket B is "
                f"{values[worst]:.3g} <= 0 (the series in M·dz/dx is past its range: the surface "
                "would be pulled by its own motion); use a thinner section or a wider bevel, "
                "piston order 3, or the BEM")

    def force_per_dynamic_pressure(self, mach, reduced_frequency, semichord_ref,
                                   deflection, slope_x):
        """Net z-force / q (m²) at each node, (n_points, n_cases) complex (AeroModel)."""
        _check_k(reduced_frequency, semichord_ref)
        w, s = _check_motion(self.points.shape[0], deflection, slope_x)
        c_b = self.pressure_matrix(mach)
        return -(4.0 / mach) * (c_b @ (s + 1j * (reduced_frequency / semichord_ref) * w))

    def Q0_Q1(self, mach, semichord_ref, deflection, slope_x, modes_at_points=None):
        """(Q0, Q1) real (n, n) with Q(k) = Q0 + ik·Q1 (m² per unit modal coordinate²).

        ``deflection``, ``slope_x`` (n_points, n): the modes' w and ∂w/∂x at the nodes;
        ``modes_at_points`` (n_points, n) the weighting modes (default ``deflection``).
        """
        _check_k(0.0, semichord_ref)
        w, s = _check_motion(self.points.shape[0], deflection, slope_x)
        wi = w if modes_at_points is None else np.asarray(modes_at_points)
        c_b = self.pressure_matrix(mach)
        q0 = -(4.0 / mach) * (wi.T @ (c_b @ s))
        q1 = -(4.0 / (mach * semichord_ref)) * (wi.T @ (c_b @ w))
        return q0, q1


def structured_quads(n_chord: int, n_span: int) -> np.ndarray:
    """(n_chord·n_span, 4) counter-clockwise corner indices of a grid whose node
    (i chordwise, j spanwise) has index i·(n_span+1) + j (x aft, y outboard)."""
    i, j = np.meshgrid(np.arange(n_chord), np.arange(n_span), indexing="ij")
    base = (i * (n_span + 1) + j).ravel()
    return np.stack([base, base + n_span + 1, base + n_span + 2, base + 1], axis=1)


def wing_planform_mesh(wing, n_chord: int | None = None, n_span: int | None = None):
    """Nodes (n, 2) in m and counter-clockwise quads of the wing's planform grid.

    The grid of :func:`solver_core.wing.planform_grid` with the wing's aerodynamic
    mesh spacing and its thickness kinks (``chord_breaks``) as grid lines, so that the
    slope discontinuities of a double wedge never fall inside an element. Node (i span,
    j chord) has index i·(n_chord+1) + j.
    """
    from solver_core.wing import planform_grid

    nc = n_chord if n_chord is not None else wing.aero_mesh.n_chord
    ns = n_span if n_span is not None else wing.aero_mesh.n_span
    x, y = planform_grid(wing.planform, nc, ns, chord_spacing=wing.aero_mesh.clustering,
                         chord_breaks=wing.chord_breaks,
                         span_spacing=wing.aero_mesh.span_clustering)
    # structured_quads walks span-major here, which is clockwise in (x, y): reverse it
    quads = structured_quads(x.shape[0] - 1, x.shape[1] - 1)[:, [0, 3, 2, 1]]
    return np.column_stack([x.ravel(), y.ravel()]), quads


def piston_Q0_Q1(model: PistonAeroModel, mach: float, semichord_ref: float,
                 deflection: np.ndarray, slope_x: np.ndarray):
    """Q(k) = Q0 + ik·Q1 split of piston theory; see :meth:`PistonAeroModel.Q0_Q1`."""
    return model.Q0_Q1(mach, semichord_ref, deflection, slope_x)


def _check_k(k, b) -> None:
    if isinstance(k, bool) or not isinstance(k, (int, float, np.floating, np.integer)) \
            or not (math.isfinite(k) and k >= 0.0):
        raise PistonInputError(f"piston theory: reduced_frequency = {k!r}: must be finite ≥ 0")
    if isinstance(b, bool) or not isinstance(b, (int, float, np.floating, np.integer)) \
            or not (math.isfinite(b) and b > 0.0):
        raise PistonInputError(f"piston theory: semichord_ref = {b!r} m: must be finite > 0")


def _check_motion(n_points, deflection, slope_x):
    w = np.asarray(deflection)
    s = np.asarray(slope_x)
    for name, a in (("deflection", w), ("slope_x", s)):
        if a.ndim != 2 or a.shape[0] != n_points:
            raise PistonInputError(
                f"piston theory: {name} shape {a.shape}: must be ({n_points}, n_cases)")
        if not np.all(np.isfinite(a)):
            raise PistonInputError(f"piston theory: {name} has non-finite entries")
    if w.shape != s.shape:
        raise PistonInputError(f"piston theory: deflection {w.shape} and slope_x {s.shape} differ")
    return w, s
