"""The p-k method at one speed for one (Mach, density): roots, damping, frequencies.

Flutter equation (Hassig; Rodden & Johnson, MSC Nastran Aeroelastic User's Guide, PK method),
written for the modal force f = q·Q(M, k)·ξ of docs/NOTATION.md and e^{st}:

    [M s² + (B − (ρ b V / 2)·Q^I(k)/k) s + K(1 + i g_s) − q Q^R(k)] ξ = 0,   q = ½ρV²,

with k = b·Im(s)/V iterated per root to |Δk| < 1e-4 (docs/FLUTTER.md). The p-k damping of
a root is g = 2 Re(s)/Im(s) (Nastran's convention), its frequency Im(s)/2π.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from solver_core.errors import InputError
from solver_core.defaults import DENSITY_LIMITS
from solver_core.numtext import GivenNumber, given
from solver_core.flutter import _kernels
from solver_core.flutter.pk_reference import pk_newton_reference, pk_roots_reference
from solver_core.tables.interpolate import QTableInterpolator
from solver_core.tables.qtable import QTable

__all__ = ["PkState", "PkSolver", "modal_damping_at", "as_interpolator", "check_flight"]

#: Default tolerance on k between p-k iterations, and iteration cap (eigenvalue iteration).
TOL_K = 1e-4
MAX_ITER = 50
#: Iteration cap of the Newton continuation: a root that needs more goes to the eigenvalue
#: iteration (near a coalescence Newton converges only linearly).
NEWTON_MAX_ITER = 8
STATUS_TEXT = {_kernels.OK: "ok", _kernels.NOT_CONVERGED: "k iteration not converged",
               _kernels.ABOVE_TABLE: "k above the table", _kernels.BELOW_TABLE: "k below the table"}


def as_interpolator(source) -> QTableInterpolator:
    """A :class:`QTableInterpolator` from a table or an interpolator."""
    if isinstance(source, QTableInterpolator):
        return source
    if isinstance(source, QTable):
        return QTableInterpolator(source)
    raise InputError(f"flutter: table = {type(source).__name__}: expected a QTable or QTableInterpolator")


def check_flight(mach: float, density: float, structural_damping: float = 0.0) -> tuple[float, float, float]:
    """Validated (mach, density kg/m³, g_s); InputError naming the bad value. A Mach number
    read from an argument (:class:`~solver_core.numtext.GivenNumber`) is returned as it came,
    so a later out-of-table message still quotes its text."""
    given_values = mach, density, structural_damping       # quoted as given in the messages
    mach, density, g_s = float(mach), float(density), float(structural_damping)
    if not np.isfinite(mach) or mach < 0:
        raise InputError(f"flutter: mach = {given(given_values[0])}: must be a finite number >= 0")
    low, high = DENSITY_LIMITS
    if not (np.isfinite(density) and low <= density <= high):
        raise InputError(f"flutter: density = {given(given_values[1])}: must be a density from "
                         f"{low:g} to {high:g} kg/m³")
    if not np.isfinite(g_s) or g_s < 0 or g_s >= 1:
        raise InputError(f"flutter: structural_damping = {given(given_values[2])}: must be in "
                         "[0, 1)")
    return (given_values[0] if isinstance(given_values[0], GivenNumber) else mach), density, g_s


@dataclass
class PkState:
    """All roots at one speed. s (n,) complex rad/s; k (n,); damping g (n,) (NaN for a
    non-oscillatory root, a root above the table's k range or not converged); frequency_hz (n,); status (n,) codes (see STATUS_TEXT);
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


def _damping(s: np.ndarray) -> np.ndarray:
    oscillatory = s.imag > 1e-9 * np.abs(s)
    g = np.full(s.shape, np.nan)
    g[oscillatory] = 2.0 * s.real[oscillatory] / s.imag[oscillatory]
    return g


class PkSolver:
    """p-k roots of one table at one Mach number and density (SI).

    ``use_numba=False`` selects the plain numpy reference (the benchmark baseline).
    """

    def __init__(self, source, mach: float, density: float, *, structural_damping: float = 0.0,
                 tol_k: float = TOL_K, max_iter: int = MAX_ITER, use_numba: bool = True):
        self.interp = as_interpolator(source)
        self.mach, self.density, self.structural_damping = check_flight(mach, density, structural_damping)
        self.slice = self.interp.slice(self.mach)
        self.semichord = self.interp.semichord_ref
        self.M = np.ascontiguousarray(self.interp.modal_mass, dtype=float)
        self.B = np.ascontiguousarray(self.interp.modal_damping, dtype=float)
        self.K = np.ascontiguousarray(self.interp.modal_stiffness, dtype=float)
        self.M_inv = np.linalg.inv(self.M)
        self.tol_k, self.max_iter, self.use_numba = float(tol_k), int(max_iter), bool(use_numba)
        self.n = self.M.shape[0]

    def structural_start(self) -> tuple[np.ndarray, np.ndarray]:
        """In-vacuo roots s = iω (n,) in increasing ω and their mode vectors (n, n)."""
        w2, vec = scipy.linalg.eigh(self.K, self.M)
        omega = np.sqrt(np.clip(w2, 0.0, None))
        return 1j * omega, vec / np.linalg.norm(vec, axis=0)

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
            s, k, it, status, vec = pk_roots_reference(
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
            _kernels.pk_newton_kernel(*args, self.slice.k_grid, self.slice.coef_real,
                                      self.slice.coef_imag_over_k, self.density, self.semichord,
                                      speed, s0, v0, which, self.tol_k, NEWTON_MAX_ITER, s, k, it,
                                      status, vec)
        else:
            s, k, it, status, vec = pk_newton_reference(
                *args, self.slice, self.density, self.semichord, speed, s0, v0,
                tol_k=self.tol_k, max_iter=NEWTON_MAX_ITER, which=which)
        # roots outside the table's k range stay flagged (the eigenvalue iteration would only
        # say the same, at many times the cost); failures (including roots that collapsed onto
        # another one, which the Newton kernel flags) are redone
        redo_mask = status[which] == _kernels.NOT_CONVERGED
        if redo_mask.any():
            idx = which[redo_mask]
            kept_mask = status == _kernels.OK
            kept_mask[idx] = False
            r_s, r_k, r_it, r_status, r_vec = pk_roots_reference(
                *args, self.slice, self.density, self.semichord, speed, s0,
                tol_k=self.tol_k, max_iter=self.max_iter, roots=idx.tolist(), taken=s[kept_mask],
                mass_inverse=self.M_inv)
            s[idx], k[idx], it[idx], status[idx] = r_s[idx], r_k[idx], r_it[idx], r_status[idx]
            vec[:, idx] = r_vec[:, idx]
        return self._state(speed, s, k, it, status, vec)

    def _state(self, speed, s, k, it, status, vec) -> PkState:
        # no damping for a root outside the table's k range or not converged: never a number
        # that the table cannot stand behind
        g = _damping(s)
        g[(status == _kernels.ABOVE_TABLE) | (status == _kernels.NOT_CONVERGED)] = np.nan
        return PkState(speed, s, k, g, np.abs(s.imag) / (2 * np.pi), status, it, vec)


def modal_damping_at(source, mach: float, density: float, speed: float, *,
                     structural_damping: float = 0.0) -> PkState:
    """p-k damping g and frequencies (Hz) of every mode at one speed (m/s), roots started
    from the in-vacuo modes (classical eigenvalue iteration); see :class:`PkState`."""
    return PkSolver(source, mach, density, structural_damping=structural_damping).roots(speed)
