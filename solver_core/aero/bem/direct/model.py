"""The direct BEM as an :class:`solver_core.aero.model.AeroModel` (eqs. 7–19, 23–28, 31).

For one wing: the closed surface (:mod:`.surface`); per Mach number the steady system
(thickness problem, Ψ' = −N_X/β on each element); per (Mach, k/b) the unsteady system
(motion problem, eq. 31 with each surface's normal: Ψ' = N_Z (i(k/b) w + ∂w/∂x)), both
solved for the nodal potentials of the upper and lower surfaces, and forces at the planform
nodes by eqs. 26–28 with the eq. 23 factor (see :mod:`.loads` and docs/DIRECT_BEM.md).
PG length unit ℓ = 1 m, so S = i (k/b) M/β (b in m) and Φ = φ/U in m.

Assembly: :func:`.influence_k.assemble_frequencies` (one pass over the element pairs for
any number of reduced frequencies of one Mach number; :meth:`forces_at_frequencies` uses it
for a table's whole k vector, :meth:`operator` for one k); ``reference_assembly=True`` takes
:func:`.influence.assemble` (one S per pass, complex kernels: the reference path the
batched one is tested against) for every operator instead.
"""
from __future__ import annotations

import math

import numpy as np

from solver_core.aero.bem.common.forces import PlanformForces
from solver_core.aero.bem.common.operator_cache import LruCache, grid_model_check
from solver_core.aero.bem.direct.errors import DirectBemInputError
from solver_core.aero.bem.direct.formulation import DEFAULT_FORMULATION, DirectBemFormulation
from solver_core.aero.bem.direct.influence import assemble
from solver_core.aero.bem.direct.influence_k import (assemble_frequencies, bytes_per_frequency,
                                                     harmonic_s)
from solver_core.aero.bem.direct.loads import planform_forces, thickness_drag_from_potential
from solver_core.aero.bem.direct.surface import build_closed_surface
from solver_core.aero.bem.direct.system import DirectSystem
from solver_core.aero.thickness import GAMMA_AIR
from solver_core.numtext import given

__all__ = ["DirectBemAeroModel", "DirectBemInputError", "DirectBemFormulation", "MIN_MACH",
           "MAX_MACH", "MAX_PG_SLOPE", "MAX_WARP"]

#: Lowest Mach number: linear supersonic theory needs β well away from 0.
MIN_MACH = 1.05
MAX_MACH = 20.0
#: Largest Prandtl–Glauert slope β·|dz/dx| of an element: at 1 it is Mach-inclined (R' = 0 on
#: it); near 1 the element integrals lose their meaning for linear theory.
MAX_PG_SLOPE = 0.9
#: Largest distance of an element corner from the element's plane, relative to its size.
MAX_WARP = 0.02
#: Smallest thickness-to-chord ratio (largest of each span row) the closed-surface integrals
#: are trusted for: measured on a rectangle (M = 2, A = 2) C_Lα +0.2 % at 0.2 %, +5.7 % at
#: 0.15 %, +16 % at 0.12 %, +30 % at 0.1 % thickness, not mended by finer chordwise meshes
#: (docs/DIRECT_BEM.md §9); the 0.57 % delta of Table 4 is well clear.
MIN_THICKNESS_RATIO = 0.002
_CACHE = 6


def _number(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not math.isfinite(value):
        raise DirectBemInputError(f"direct BEM: {name} = {value!r}: must be a finite number")
    return float(value)


def check_mach(mach) -> float:
    m = _number("mach", mach)
    if m <= 1.0:
        raise DirectBemInputError(f"direct BEM: mach = {given(mach)}: needs supersonic flow, M > 1")
    if m < MIN_MACH:
        raise DirectBemInputError(f"direct BEM: mach = {given(mach)}: too close to 1 for linear "
                                  f"supersonic theory; must be >= {MIN_MACH}")
    if m > MAX_MACH:
        raise DirectBemInputError(f"direct BEM: mach = {given(mach)}: must be <= {MAX_MACH}")
    return m


class DirectBemAeroModel(PlanformForces):
    """Direct BEM on the upper, lower and tip surfaces of the real wing (AeroModel).

    ``thickness`` applies the eq. 23 factor to the motion pressure (the thickness geometry
    itself is always in the mesh); ``kernel`` "exact" integrates K1, K2 over each element,
    "constant" freezes them at the element centroid (eq. 12). Divisions default to the
    wing's aero mesh. The formulation choices ``convective_coefficient``, ``conormal_term``,
    ``span_collocation``, ``tip_edge_closure`` and ``free_term`` (:mod:`.formulation`;
    defaults the derived ones) are kept in :attr:`options` and recorded in Q tables
    (:attr:`formulation_options`). Raises DirectBemInputError for Mach-inclined or warped
    elements and for options outside their choices.
    """

    method = "bem"
    #: which BEM (recorded in Q tables as metadata["bem_formulation"])
    formulation = "direct"

    def __init__(self, wing, *, n_chord: int | None = None, n_span: int | None = None,
                 thickness: bool = True, kernel: str = "exact", clustering: str | None = None,
                 gamma: float = GAMMA_AIR,
                 convective_coefficient: float = DEFAULT_FORMULATION.convective_coefficient,
                 conormal_term: bool = DEFAULT_FORMULATION.conormal_term,
                 span_collocation: str = DEFAULT_FORMULATION.span_collocation,
                 tip_edge_closure: bool = DEFAULT_FORMULATION.tip_edge_closure,
                 free_term: float = DEFAULT_FORMULATION.free_term,
                 reference_assembly: bool = False, threads: int | None = None) -> None:
        if kernel not in ("exact", "constant"):
            raise DirectBemInputError(f"direct BEM: kernel = {kernel!r}: must be 'exact' or "
                                      f"'constant'")
        self.options = DirectBemFormulation(convective_coefficient, conormal_term,
                                            span_collocation, tip_edge_closure, free_term)
        if not isinstance(reference_assembly, bool):
            raise DirectBemInputError(f"direct BEM: reference_assembly = {reference_assembly!r}: "
                                      "must be True or False")
        if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int)
                                    or threads < 1):
            raise DirectBemInputError(f"direct BEM: threads = {threads!r}: must be a whole "
                                      "number >= 1")
        self.reference_assembly = reference_assembly
        self.threads = threads
        self.wing = wing
        self.kernel = kernel
        self.thickness = bool(thickness)
        self.gamma = float(gamma)
        self.surface = build_closed_surface(wing, n_chord, n_span, clustering=clustering,
                                            span_collocation=self.options.span_collocation)
        # the dense matrices, before any is allocated (the mesh itself is small)
        self._resources = grid_model_check("direct", wing, self.surface.plan)
        self._resources()
        self._check_thickness()
        plan = self.surface.plan
        self.points = np.column_stack([plan.x, plan.y])
        self._ops = LruCache(_CACHE)
        self._steady: dict = {}

    @property
    def formulation_options(self) -> dict:
        """The formulation choices as a Q table records them (metadata "formulation_options")."""
        return self.options.as_metadata()

    # --- geometry checks ----------------------------------------------------------------
    def _check_thickness(self) -> None:
        plan = self.surface.plan
        t = plan.z_upper - plan.z_lower
        for row in plan.node_of:
            chord = float(plan.x[row].max() - plan.x[row].min())
            if chord <= 1e-9 * float(plan.x.max() - plan.x.min() + 1e-300):
                continue                         # the point tip of a delta
            ratio = float(t[row].max()) / chord
            if ratio < MIN_THICKNESS_RATIO:
                y = float(plan.y[row[0]])
                raise DirectBemInputError(
                    f"direct BEM: span station y = {y:.4g} m: thickness/chord = {ratio:.3g}: "
                    f"must be >= {MIN_THICKNESS_RATIO} for the closed-surface integrals (use "
                    f"the mean-plane BEM, formulation 'mean-plane', for so thin a section)")

    def _check_geometry(self, mach: float) -> None:
        beta = math.sqrt(mach * mach - 1.0)
        fr = self.surface.pg_frames(beta)
        slope = np.abs(fr["plane"][:, 1])
        e = int(np.argmax(slope))
        if slope[e] >= MAX_PG_SLOPE:
            raise DirectBemInputError(
                f"direct BEM: element {e}: Prandtl-Glauert slope beta*|dz/dx| = {slope[e]:.3g} "
                f"at mach = {mach:g}: must be < {MAX_PG_SLOPE} (the element is (nearly) "
                f"Mach-inclined)")
        corners = fr["X"][self.surface.elements]
        size = np.max(np.linalg.norm(corners - corners.mean(axis=1)[:, None, :], axis=2), axis=1)
        rel = fr["warp"] / np.maximum(size, 1e-300)
        e = int(np.argmax(rel))
        if rel[e] > MAX_WARP:
            raise DirectBemInputError(
                f"direct BEM: element {e}: corners {rel[e]:.3g} element sizes off their plane: "
                f"must be <= {MAX_WARP} (refine the mesh)")

    # --- cached pieces ------------------------------------------------------------------
    def _assemble(self, mach: float, k_over_b):
        """(P2, B, r_thick) stacked over ``k_over_b`` (1/m) at ``mach``, by the batched pass or,
        with ``reference_assembly``, by the reference path one k at a time."""
        s = harmonic_s(mach, k_over_b)
        if self.reference_assembly:
            parts = [assemble(self.surface, mach, 1j * float(sj), kernel=self.kernel,
                              formulation=self.options) for sj in s]
            return tuple(np.stack([part[m] for part in parts]) for m in range(3))
        P2, B, rt, _ = assemble_frequencies(self.surface, mach, s, kernel=self.kernel,
                                            formulation=self.options, threads=self.threads)
        return P2, B, rt

    def steady(self, mach: float):
        """(system, B, r_thick) of the steady problem at ``mach``."""
        key = round(mach, 12)
        if key not in self._steady:
            self._check_geometry(mach)
            self._ops.make_room(self._resources)
            P2, B, rt = self._assemble(mach, [0.0])
            self._steady[key] = (DirectSystem(self.surface, P2[0], self.options), B[0], rt[0])
        return self._steady[key]

    def operator(self, mach: float, k_over_b: float):
        """(system, B) of the motion problem at (mach, k/b), cached."""
        if k_over_b == 0.0:
            system, B, _ = self.steady(mach)
            return system, B
        key = (round(mach, 12), round(k_over_b, 12))

        def build():
            self._check_geometry(mach)
            self._ops.make_room(self._resources)
            P2, B, _ = self._assemble(mach, [k_over_b])
            return DirectSystem(self.surface, P2[0], self.options), B[0]

        return self._ops.get(key, build)

    def frequencies_per_pass(self, n_k: int) -> int:
        """How many reduced frequencies one assembly pass holds at once: all ``n_k`` when
        their matrices (:func:`.influence_k.bytes_per_frequency` each) fit in half of the
        memory left beside one operator's estimate, else fewer (at least one)."""
        from solver_core.resource_estimate import available_memory, direct_bem_estimate

        free, _ = available_memory()
        one = direct_bem_estimate(self.surface.plan.n_nodes).bytes
        fit = int(0.5 * (free - one) // bytes_per_frequency(self.surface))
        return max(1, min(int(n_k), fit))

    def forces_at_frequencies(self, mach, reduced_frequencies, semichord_ref, deflection,
                              slope_x) -> np.ndarray:
        """Net z-force / q (m²) at the planform force points for every reduced frequency k of
        ``reduced_frequencies`` at one Mach number: (n_k, n_points, n_cases) complex, entry j
        what :meth:`force_per_dynamic_pressure` gives at k_j (same checks). The influence
        matrices of all k come from one assembly pass (in chunks of
        :meth:`frequencies_per_pass`); each k is factorised and solved on its own and not
        cached (a steady k = 0 fills the steady cache, which the thickness drag shares)."""
        mach = check_mach(mach)
        b = _number("semichord_ref", semichord_ref)
        if b <= 0.0:
            raise DirectBemInputError(f"direct BEM: semichord_ref = {given(semichord_ref)}: must be > 0")
        ks = [_number("reduced_frequency", k) for k in np.ravel(reduced_frequencies)]
        for k, shown in zip(ks, np.ravel(reduced_frequencies)):
            if k < 0.0:
                raise DirectBemInputError(f"direct BEM: reduced_frequency = {given(shown)}: "
                                          "must be >= 0")
        w, wx = self._check_motion(deflection, slope_x)
        matrices = self.force_matrices(mach)
        out = np.empty((len(ks), self.points.shape[0], w.shape[1]), complex)
        self._check_geometry(mach)
        todo = [j for j, k in enumerate(ks)
                if not (k == 0.0 and round(mach, 12) in self._steady)]
        per_pass = self.frequencies_per_pass(len(todo))
        for j in set(range(len(ks))) - set(todo):
            system, B, _ = self.steady(mach)
            out[j] = self._motion_forces(system, B, ks[j] / b, w, wx, matrices)
        for start in range(0, len(todo), per_pass):
            chunk = todo[start:start + per_pass]
            self._ops.make_room(self._resources)
            P2, B, rt = self._assemble(mach, [ks[j] / b for j in chunk])
            for m, j in enumerate(chunk):
                system = DirectSystem(self.surface, P2[m], self.options)
                if ks[j] == 0.0:
                    self._steady[round(mach, 12)] = (system, B[m], rt[m])
                out[j] = self._motion_forces(system, B[m], ks[j] / b, w, wx, matrices)
            del P2, B, rt
        return out

    def _motion_forces(self, system, B, k_over_b, w, wx, matrices):
        phi = system.solve(B @ (1j * k_over_b * w + wx))      # eq. 31 per unit N_Z
        return planform_forces(self.surface, phi, k_over_b, matrices)

    @property
    def force_mesh(self):
        return self.surface.plan

    # --- solutions ----------------------------------------------------------------------
    def potential(self, mach, reduced_frequency, semichord_ref, deflection, slope_x):
        """Φ (m) at all surface nodes (upper block, then lower), (n_surface, n_cases) complex."""
        mach = check_mach(mach)
        k = _number("reduced_frequency", reduced_frequency)
        b = _number("semichord_ref", semichord_ref)
        if k < 0.0:
            raise DirectBemInputError(f"direct BEM: reduced_frequency = {given(reduced_frequency)}: "
                                      "must be >= 0")
        if b <= 0.0:
            raise DirectBemInputError(f"direct BEM: semichord_ref = {given(semichord_ref)}: must be > 0")
        w, wx = self._check_motion(deflection, slope_x)
        system, B = self.operator(mach, k / b)
        psi = 1j * (k / b) * w + wx          # eq. 31 per unit N_Z (B carries N_Z)
        return system.solve(B @ psi)

    def force_per_dynamic_pressure(self, mach, reduced_frequency, semichord_ref,
                                   deflection, slope_x) -> np.ndarray:
        """Net z-force / q (m²) at the planform force points, (n_points, n_cases) complex."""
        phi = self.potential(mach, reduced_frequency, semichord_ref, deflection, slope_x)
        kb = float(reduced_frequency) / float(semichord_ref)
        f = planform_forces(self.surface, phi, kb, self.force_matrices(float(mach)))
        return f[:, 0] if np.asarray(deflection).ndim == 1 else f

    def thickness_potential(self, mach) -> np.ndarray:
        """Steady potential Φ (m) of the thickness at all surface nodes (real)."""
        mach = check_mach(mach)
        system, _, rt = self.steady(mach)
        return system.solve(rt).real

    def thickness_drag_per_dynamic_pressure(self, mach) -> float:
        """Linear-theory wave drag / q (m²) of the half wing's thickness, both surfaces."""
        return thickness_drag_from_potential(self.surface, self.wing,
                                             self.thickness_potential(mach))

    def _check_motion(self, deflection, slope_x):
        w = np.asarray(deflection)
        wx = np.asarray(slope_x)
        n = self.points.shape[0]
        if w.shape != wx.shape or w.ndim not in (1, 2) or w.shape[0] != n:
            raise DirectBemInputError(f"direct BEM: deflection/slope_x shapes {w.shape}, "
                                      f"{wx.shape}: must both be ({n},) or ({n}, n_cases)")
        if not (np.all(np.isfinite(w)) and np.all(np.isfinite(wx))):
            raise DirectBemInputError("direct BEM: deflection/slope_x contain non-finite values")
        return w.reshape(n, -1).astype(complex), wx.reshape(n, -1).astype(complex)
