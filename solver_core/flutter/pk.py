"""The p-k method at one speed for one (Mach, density): roots, damping, frequencies.

The flutter equation is the p-k equation of :mod:`.pk_matrices` (Hassig; Rodden & Johnson,
MSC Nastran Aeroelastic User's Guide, PK method), written for the modal force
f = q·Q(M, k)·ξ of docs/NOTATION.md and e^{st}:

    [M s² + (B − (ρ b V / 2)·Q^I(k)/k + g_s K/ω) s + K − q Q^R(k)] ξ = 0,   q = ½ρV²,

the structural damping g_s as the equivalent viscous term g_s K/ω (on a neutral root the
hysteretic i g_s K exactly), with k = b·Im(s)/V iterated per root to |Δk| < 1e-4
(docs/FLUTTER.md). The p-k damping of a root is g = 2 Re(s)/Im(s) (Nastran's convention),
its frequency Im(s)/2π.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from solver_core.errors import InputError
from solver_core.flutter import pk_newton
from solver_core.flutter.eigen_iteration import pk_roots_eigen
from solver_core.flutter.modal_system import ModalSystem, as_interpolator, check_flight
from solver_core.flutter.root_status import ABOVE_TABLE, NEGLIGIBLE_RTOL, NOT_CONVERGED, OK

__all__ = ["PkState", "PkSolver", "modal_damping_at", "pk_damping", "TOL_K"]

#: Default tolerance on k between p-k iterations, and iteration cap (eigenvalue iteration).
TOL_K = 1e-4
MAX_ITER = 50
#: Iteration cap of the Newton continuation: a root that needs more goes to the eigenvalue
#: iteration (near a coalescence Newton converges only linearly).
NEWTON_MAX_ITER = 8


@dataclass
class PkState:
    """All roots at one speed. s (n,) complex rad/s; k (n,); damping g (n,) (NaN for a
    non-oscillatory root, a root above the table's k range or not converged); frequency_hz (n,); status (n,) codes (:mod:`.root_status`);
    iterations (n,); vectors (n, n) unit mode shapes, column r for root r."""

    speed: float
    s: np.ndarray
    k: np.ndarray
    damping: np.ndarray
    frequency_hz: np.ndarray
    status: np.ndarray
    iterations: np.ndarray
    vectors: np.ndarray

    def permuted(self, order: np.ndarray) -> "PkState":
        """The same roots reordered: root r of the result is root order[r] of self."""
        return PkState(self.speed, self.s[order], self.k[order], self.damping[order],
                       self.frequency_hz[order], self.status[order], self.iterations[order],
                       self.vectors[:, order])


def pk_damping(s: np.ndarray) -> np.ndarray:
    """p-k damping g = 2 Re s / Im s of roots ``s`` (array), NaN for a non-oscillatory root."""
    oscillatory = s.imag > NEGLIGIBLE_RTOL * np.abs(s)
    g = np.full(s.shape, np.nan)
    g[oscillatory] = 2.0 * s.real[oscillatory] / s.imag[oscillatory]
    return g


class PkSolver(ModalSystem):
    """p-k roots of one table at one Mach number and density (SI): the table's
    :class:`ModalSystem` at ``mach`` and the p-k iteration at a speed.

    ``use_numba=False`` runs the numpy twins instead of the compiled Newton kernel (the
    benchmark baseline).
    """

    def __init__(self, source, mach: float, density: float, *, structural_damping: float = 0.0,
                 tol_k: float = TOL_K, max_iter: int = MAX_ITER, use_numba: bool = True):
        interp = as_interpolator(source)
        mach, self.density, self.structural_damping = check_flight(mach, density, structural_damping)
        super().__init__(interp, mach)
        self.M_inv = np.linalg.inv(self.M)
        self.tol_k, self.max_iter, self.use_numba = float(tol_k), int(max_iter), bool(use_numba)

    def roots(self, speed: float, previous: PkState | None = None, which=None) -> PkState:
        """p-k of every root at ``speed`` (m/s).

        From nothing (``previous`` None): Newton continuation from the in-vacuo roots (numba),
        or the classical eigenvalue iteration from them (use_numba False). From a nearby
        solution: Newton continuation of each root (numba kernel, or its numpy twin when
        use_numba is False). Roots that fail or collapse onto another root are redone with
        the eigenvalue iteration. ``which`` (continuation only)
        limits the work to those root indices; the others are copied from ``previous``.
        """
        speed = float(speed)
        if not np.isfinite(speed) or speed <= 0:
            raise InputError(f"flutter: speed = {speed}: must be a finite speed > 0 (m/s)")
        args = (self.M, self.B, self.K, self.structural_damping)
        if previous is None and self.use_numba:
            # continue from the in-vacuo roots; failures fall back to the eigenvalue iteration
            s_vac, v_vac = self.structural_start()
            n = self.n
            previous = PkState(0.0, s_vac, np.zeros(n), np.zeros(n), np.abs(s_vac.imag) / (2 * np.pi),
                               np.zeros(n, np.int64), np.zeros(n, np.int64), v_vac.astype(complex))
        if previous is None:
            s, k, it, status, vec = pk_roots_eigen(
                *args, self.slice, self.density, self.semichord, speed, self.structural_start()[0],
                tol_k=self.tol_k, max_iter=self.max_iter, mass_inverse=self.M_inv)
            return self._state(speed, s, k, it, status, vec)
        s0 = np.ascontiguousarray(previous.s, dtype=complex)
        v0 = np.ascontiguousarray(previous.vectors, dtype=complex)
        which = np.arange(self.n) if which is None else np.asarray(which, dtype=np.int64)
        if self.use_numba:
            s, k = s0.copy(), np.array(previous.k, dtype=float)
            it, status = np.zeros(self.n, np.int64), np.array(previous.status, dtype=np.int64)
            vec = v0.copy()
            pk_newton.pk_newton_kernel(*args, self.slice.k_grid, self.slice.coef_real,
                                       self.slice.coef_imag_over_k, self.density, self.semichord,
                                       speed, s0, v0, which, self.tol_k, NEWTON_MAX_ITER, s, k, it,
                                       status, vec)
        else:
            s, k, it, status, vec = pk_newton.pk_newton_numpy(
                *args, self.slice, self.density, self.semichord, speed, s0, v0,
                tol_k=self.tol_k, max_iter=NEWTON_MAX_ITER, which=which)
        # roots outside the table's k range stay flagged (the eigenvalue iteration would only
        # say the same, at many times the cost); failures (including roots that collapsed onto
        # another one, which the Newton kernel flags) are redone
        redo_mask = status[which] == NOT_CONVERGED
        if redo_mask.any():
            idx = which[redo_mask]
            kept_mask = status == OK
            kept_mask[idx] = False
            r_s, r_k, r_it, r_status, r_vec = pk_roots_eigen(
                *args, self.slice, self.density, self.semichord, speed, s0,
                tol_k=self.tol_k, max_iter=self.max_iter, roots=idx.tolist(), taken=s[kept_mask],
                mass_inverse=self.M_inv)
            s[idx], k[idx], it[idx], status[idx] = r_s[idx], r_k[idx], r_it[idx], r_status[idx]
            vec[:, idx] = r_vec[:, idx]
        return self._state(speed, s, k, it, status, vec)

    def _state(self, speed, s, k, it, status, vec) -> PkState:
        # no damping for a root outside the table's k range or not converged: never a number
        # that the table cannot stand behind
        g = pk_damping(s)
        g[(status == ABOVE_TABLE) | (status == NOT_CONVERGED)] = np.nan
        return PkState(speed, s, k, g, np.abs(s.imag) / (2 * np.pi), status, it, vec)


def modal_damping_at(source, mach: float, density: float, speed: float, *,
                     structural_damping: float = 0.0) -> PkState:
    """p-k damping g and frequencies (Hz) of every mode at one speed (m/s), the roots found
    from the in-vacuo modes (:meth:`PkSolver.roots` from nothing); see :class:`PkState`."""
    return PkSolver(source, mach, density, structural_damping=structural_damping).roots(speed)
