"""The mean-plane supersonic BEM as an :class:`solver_core.aero.model.AeroModel` (eqs. 7–19,
23–28, 31): the independent check of the product's closed-surface direct BEM
(:mod:`solver_core.aero.bem.direct`, which ``method="bem"`` uses).

Formulation (docs/BEM.md). On the mean plane of the thin wing, eq. 9 with E = ½ reads
2π Φ(P) = −Σ ∫ K1 Ψ' H/R' dΣ (the doublet kernel vanishes on the plane), for the half space
above the plane and, mirrored, below it. Split into the symmetric part (thickness; Ψ' = 0 off
the wing, so Φ_s is a direct evaluation, no solve) and the antisymmetric part (motion,
eq. 31: Ψ'_a = i(k/b) w + ∂w/∂x on the wing; off the wing the potential jump is zero and the
upwash is unknown on the diaphragms: beside a streamwise tip and ahead of a subsonic leading
edge). Subsonic trailing edges (wake acting on the wing) are refused. Unknowns: Φ_a at the wing nodes (zero on a
streamwise tip edge) and Ψ'_a at the diaphragm nodes, ordered by X; the system is block
lower triangular and solved by block forward substitution
(:mod:`solver_core.aero.bem.common.linear_solver`). The half wing
is mirrored about y = 0 (symmetric flow, the root plane a wall).

Force points are the wing's planform nodes; the force is eq. 27 with the eq. 23 factor.
The assembled operator is cached per (Mach, k, b_ref).
"""
from __future__ import annotations

import math

import numpy as np

from solver_core.aero.bem.common.forces import PlanformForces
from solver_core.aero.bem.common.linear_solver import BlockTriangularOperator
from solver_core.aero.bem.common.operator_cache import LruCache, grid_model_check
from solver_core.aero.bem.common.planform import build_surface_mesh
from solver_core.aero.bem.mean_plane.diaphragm_influence import column_source_influence_matrix
from solver_core.aero.bem.mean_plane.diaphragms import (ColumnPanelSet, build_leading_edge_diaphragm,
                                                        build_tip_diaphragm)
from solver_core.aero.bem.mean_plane.source_influence import source_influence_matrix
from solver_core.aero.bem.mean_plane.thickness_drag import thickness_drag
from solver_core.aero.thickness import GAMMA_AIR
from solver_core.errors import InputError
from solver_core.numtext import given

__all__ = ["MeanPlaneBemAeroModel", "MeanPlaneBemInputError", "MIN_MACH", "MAX_MACH", "KERNELS"]

#: Lowest free-stream Mach number: linear supersonic theory needs β = √(M² − 1) well away
#: from 0 (perturbations scale with 1/β; below M ≈ 1.05 the flow is transonic and nonlinear).
MIN_MACH = 1.05
#: Highest Mach number accepted (beyond it linear theory is of no use: hypersonic).
MAX_MACH = 20.0
KERNELS = ("exact", "constant")
_CACHE_SIZE = 6


class MeanPlaneBemInputError(InputError):
    """Invalid argument of the BEM model (Mach, k, b, kernel, motion arrays, panel geometry)."""


def check_mach(mach) -> float:
    """``mach`` as a float if the supersonic BEM can stand behind it (MIN_MACH ≤ M ≤ MAX_MACH);
    MeanPlaneBemInputError naming the value otherwise (also the CLI's check before a model
    is built)."""
    if isinstance(mach, bool) or not isinstance(mach, (int, float, np.floating)) \
            or not math.isfinite(mach):
        raise MeanPlaneBemInputError(f"BEM: mach = {mach!r}: must be a finite number")
    if mach <= 1.0:
        raise MeanPlaneBemInputError(f"BEM: mach = {given(mach)}: the supersonic BEM needs M > 1 "
                                     f"(subsonic flow is outside this method)")
    if mach < MIN_MACH:
        raise MeanPlaneBemInputError(f"BEM: mach = {given(mach)}: too close to 1 for linear supersonic "
                                     f"theory; must be >= {MIN_MACH}")
    if mach > MAX_MACH:
        raise MeanPlaneBemInputError(f"BEM: mach = {given(mach)}: must be <= {MAX_MACH}")
    return float(mach)


def check_reduced_frequency(k, b) -> tuple[float, float]:
    """(k, b) as floats: reduced frequency k ≥ 0 and reference semichord b > 0 (m), finite;
    MeanPlaneBemInputError naming the value otherwise."""
    for name, value in (("reduced_frequency", k), ("semichord_ref", b)):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)) \
                or not math.isfinite(value):
            raise MeanPlaneBemInputError(f"BEM: {name} = {value!r}: must be a finite number")
    if k < 0.0:
        raise MeanPlaneBemInputError(f"BEM: reduced_frequency = {given(k)}: must be >= 0")
    if b <= 0.0:
        raise MeanPlaneBemInputError(f"BEM: semichord_ref = {given(b)}: must be > 0")
    return float(k), float(b)


class _Operator:
    """Everything that depends on (M, k, b): influence matrices and the factorised system."""

    def __init__(self, model: "MeanPlaneBemAeroModel", mach: float, k_over_b: float) -> None:
        mesh = model.mesh
        beta = math.sqrt(mach * mach - 1.0)
        te_sweep = model.wing.planform.trailing_edge_sweep
        if mach * math.cos(te_sweep) <= 1.0:
            # A trailing edge inside the Mach cone lets the wake act on the wing; not modelled.
            raise MeanPlaneBemInputError(
                f"BEM: mach = {mach:g} with trailing-edge sweep {math.degrees(te_sweep):.2f} deg: "
                f"M cos(sweep) = {mach * math.cos(te_sweep):.4g} <= 1, a subsonic trailing edge "
                f"(Mach-inclined to the flow); the wake is not modelled, use a higher Mach number")
        self.beta = beta
        self.k_over_b = k_over_b
        kappa = mach * k_over_b / beta
        wing_panels = mesh.panels(beta)
        diaphragms = [d for d in (build_leading_edge_diaphragm(mesh, beta),
                                  build_tip_diaphragm(mesh, beta)) if d is not None]
        self.diaphragms = diaphragms
        # Potential jump zero on edges next to a diaphragm (subsonic tip and leading edges).
        zero = mesh.tip_edge.copy()
        for d in diaphragms:
            zero[d.wing_node[d.wing_node >= 0]] = True
        free_w = np.flatnonzero(~zero)
        n_w = mesh.n_nodes
        col_x = [mesh.x[free_w] / beta]
        col_y = [mesh.y[free_w]]
        if diaphragms:
            # Diaphragm upwash constant per element, collocated at the element centroids.
            parts = [d.panels(beta) for d in diaphragms]
            dia_panels = ColumnPanelSet(*(np.concatenate([getattr(p, f) for p in parts])
                                          for f in ("x1", "x2", "ylo1", "yhi1", "ylo2", "yhi2")),
                                        np.zeros((sum(len(p) for p in parts), 4), np.int64))
            n_d = len(dia_panels)
            dia_panels.nodes = np.repeat(np.arange(n_d)[:, None], 4, axis=1)
            col_x.append(0.5 * (dia_panels.x1 + dia_panels.x2))
            col_y.append(0.25 * (dia_panels.ylo1 + dia_panels.yhi1 + dia_panels.ylo2
                                 + dia_panels.yhi2))
        else:
            n_d = 0
        cx = np.concatenate(col_x)
        cy = np.concatenate(col_y)
        n_a = free_w.size
        self.free_w = free_w
        g_w, _ = source_influence_matrix(cx, cy, wing_panels, n_w, kappa, mach,
                                         kernel=model.kernel)
        self.g_w = g_w                                       # (n_a + n_d, n_w)
        # Wing rows: 2π Φ_i + Σ G_d Ψ_d = −Σ G_w Ψ_w, explicit in Φ (no wing–wing coupling on
        # the mean plane). Diaphragm rows: Σ G_d Ψ_d = −Σ G_w Ψ_w, causal in X: block forward
        # substitution, one block per diaphragm column. Together the block lower-triangular
        # system of eq. 18.
        self.n_a, self.n_d = n_a, n_d
        if n_d:
            g_d = column_source_influence_matrix(cx, cy, dia_panels, n_d, kappa, mach)
            self.g_wd = g_d[:n_a]
            dx, dy = cx[n_a:], cy[n_a:]
            self.order = np.lexsort((dy, np.round(dx, 12)))
            self.system = BlockTriangularOperator(g_d[n_a:][np.ix_(self.order, self.order)])
        else:
            self.system = None

    def potential(self, psi_wing: np.ndarray, n_w: int) -> np.ndarray:
        """Φ_a (n_w, m) at the wing nodes for upwash Ψ'_a (n_w, m) at the wing nodes."""
        rhs = -(self.g_w @ psi_wing)
        rhs_w = rhs[: self.n_a]
        if self.n_d:
            psi_d = np.empty((self.n_d, rhs.shape[1]), complex)
            psi_d[self.order] = self.system.solve(rhs[self.n_a:][self.order])
            rhs_w = rhs_w - self.g_wd @ psi_d
        phi = np.zeros((n_w, psi_wing.shape[1]), complex)
        phi[self.free_w] = rhs_w / (2.0 * math.pi)
        return phi


class MeanPlaneBemAeroModel(PlanformForces):
    """Supersonic BEM on the wing's aerodynamic mesh (AeroModel interface).

    ``thickness`` applies the eq. 23 factor (normal Mach number M cos Λ_LE) to the lifting
    pressure; ``kernel`` "exact" integrates K1 (eq. 10) over each element, "constant" freezes
    it at the element centroid (the paper's eq. 12). Mesh divisions default to the wing's.
    """

    method = "bem"
    #: which BEM (recorded in Q tables as metadata["bem_formulation"])
    formulation = "mean-plane"

    def __init__(self, wing, *, n_chord: int | None = None, n_span: int | None = None,
                 thickness: bool = True, kernel: str = "exact", clustering: str | None = None,
                 gamma: float = GAMMA_AIR) -> None:
        if kernel not in KERNELS:
            raise MeanPlaneBemInputError(f"BEM: kernel = {kernel!r}: must be one of {', '.join(KERNELS)}")
        self.wing = wing
        self.kernel = kernel
        self.thickness = bool(thickness)
        self.gamma = float(gamma)
        self.mesh = build_surface_mesh(wing, n_chord, n_span, clustering=clustering)
        # the dense matrices, before any is allocated (the mesh itself is small)
        self._resources = grid_model_check("mean-plane", wing, self.mesh)
        self._resources()
        self.points = np.column_stack([self.mesh.x, self.mesh.y])
        self._ops = LruCache(_CACHE_SIZE)

    @property
    def force_mesh(self):
        return self.mesh

    # --- cached pieces -----------------------------------------------------------------
    def operator(self, mach: float, k_over_b: float) -> _Operator:
        key = (round(float(mach), 12), round(float(k_over_b), 12))
        def build():
            self._ops.make_room(self._resources)
            return _Operator(self, mach, k_over_b)
        return self._ops.get(key, build)

    # --- solutions ----------------------------------------------------------------------
    def potential(self, mach: float, reduced_frequency: float, semichord_ref: float,
                  deflection, slope_x) -> np.ndarray:
        """Φ_a = φ/U (m) at the wing nodes, (n_points, n_cases) complex, for the motions."""
        mach = check_mach(mach)
        k, b = check_reduced_frequency(reduced_frequency, semichord_ref)
        w, wx = self._check_motion(deflection, slope_x)
        psi = 1j * (k / b) * w + wx                           # eq. 31 on the mean plane
        return self.operator(mach, k / b).potential(psi, self.mesh.n_nodes)

    def force_per_dynamic_pressure(self, mach, reduced_frequency, semichord_ref,
                                   deflection, slope_x) -> np.ndarray:
        """Net z-force / q (m²) at the force points, (n_points, n_cases) complex (eq. 27)."""
        w = np.asarray(deflection)
        phi = self.potential(mach, reduced_frequency, semichord_ref, deflection, slope_x)
        C, D = self.force_matrices(mach)
        kb = float(reduced_frequency) / float(semichord_ref)
        f = 4.0 * (1j * kb * (C @ phi) + D @ phi)
        return f[:, 0] if w.ndim == 1 else f

    def thickness_potential(self, mach: float, x=None, y=None) -> np.ndarray:
        """Steady symmetric potential Φ_s = φ_s/U (m) of the thickness (no solve).

        At the wing nodes, or at the planform points ``x``, ``y`` (m, arrays) if given:
        Φ_s = −(1/2π) ∫ Ψ'_s/R' dΣ with Ψ'_s = dz_t/dx (eq. 9, symmetric part, mirrored).
        """
        mach = check_mach(mach)
        beta = math.sqrt(mach * mach - 1.0)
        mesh = self.mesh
        slope = self.wing.half_thickness_slope_x
        # Slopes just inside each element's corners (moved toward the centroid, which stays
        # inside any convex element): a ridge on an element edge has two values. The step,
        # 1e-3 of the element, stays clear of the wing's kink tolerance (it returns the mean
        # slope within ~1e-9 of a kink).
        y1, y2, xf1, xa1, xf2, xa2 = mesh.element_geometry()
        eps = 1e-3
        cx = np.stack([xf1, xa1, xa2, xf2], axis=1)
        cy = np.stack([y1, y1, y2, y2], axis=1)
        cx = cx + eps * (cx.mean(axis=1, keepdims=True) - cx)
        cy = cy + eps * (cy.mean(axis=1, keepdims=True) - cy)
        strength = slope(cx, cy).astype(complex)
        px = mesh.x if x is None else np.asarray(x, float).ravel()
        py = mesh.y if y is None else np.asarray(y, float).ravel()
        _, r = source_influence_matrix(px / beta, py, mesh.panels(beta), mesh.n_nodes,
                                       0.0, mach, corner_strength=strength)
        return (-r / (2.0 * math.pi)).real

    def thickness_drag_per_dynamic_pressure(self, mach: float) -> float:
        """Linear-theory wave drag / q (m²) of the thickness of the half wing, both surfaces.

        D/q = 2∫C_p,s dz_t/dx dA = −4∫σ ∂Φ_s/∂x dA, integrated by parts along x inside each
        element (σ is smooth there; kinks lie on grid lines), with Φ_s evaluated directly at
        Gauss points of the element edges — no interpolation of Φ_s (:func:`thickness_drag`).
        """
        return thickness_drag(self.mesh, lambda x, y: self.thickness_potential(mach, x, y),
                              self.wing.half_thickness_slope_x)

    def _check_motion(self, deflection, slope_x):
        w = np.asarray(deflection)
        wx = np.asarray(slope_x)
        n = self.mesh.n_nodes
        if w.shape != wx.shape or w.ndim not in (1, 2) or w.shape[0] != n:
            raise MeanPlaneBemInputError(f"BEM: deflection/slope_x shapes {w.shape}, {wx.shape}: must both "
                                         f"be ({n},) or ({n}, n_cases)")
        if not (np.all(np.isfinite(w)) and np.all(np.isfinite(wx))):
            raise MeanPlaneBemInputError("BEM: deflection/slope_x contain non-finite values")
        w = w.reshape(n, -1).astype(complex)
        wx = wx.reshape(n, -1).astype(complex)
        return w, wx
