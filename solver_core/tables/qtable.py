"""The Q table: generalized aerodynamic forces Q_hh(M, k) with the modal matrices.

One table holds everything the flutter solvers need for one wing (docs/QTABLE_FORMAT.md):

    mach                  (n_m,)            free-stream Mach numbers, strictly increasing
    reduced_frequency     (n_k,)            k = ω b_ref / V, strictly increasing, >= 0
    Q                     (n_m, n_k, n, n)  complex, m² per unit modal coordinate (modes in m);
                                            modal force f = q Q(M, k) ξ, q = ½ρV² (docs/NOTATION.md)
    modal_mass            (n, n)            M_hh, kg (per unit coordinate², modes in m)
    modal_stiffness       (n, n)            K_hh, N/m
    modal_damping         (n, n)            B_hh, N·s/m (viscous; zeros when none)
    semichord_ref         float             b_ref, m
    natural_frequencies_hz (n,)             Hz

Saving and loading (atomic write, no pickle, content hash) live in :mod:`.qtable_io`.
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg

from solver_core.tables.qtable_schema import (AERO_METHODS, FORMAT_VERSION, MAX_HEADER_CHARS,
                                              MAX_HEADER_DEPTH, TableError, check_dimensions,
                                              check_header, check_values, header_depth,
                                              shown_python)

__all__ = ["QTable", "TableError", "FORMAT_VERSION", "AERO_METHODS", "content_hash_of",
           "in_vacuo_frequencies_hz", "RIGID_TOL", "FREQUENCY_RTOL", "DIAGONAL_TOL", "SYMMETRY_TOL"]

#: A mode whose ω² (eigenvalue of K_hh ξ = ω² M_hh ξ) lies within RIGID_TOL·max|ω²| of zero is
#: a rigid-body mode (free-free models: round-off leaves |ω²| ~ 1e-12..1e-9 of the largest);
#: below −RIGID_TOL·max|ω²| the stiffness is negative: statically unstable. In frequency:
#: a rigid-body mode is below 1e-4 of the highest frequency.
RIGID_TOL = 1e-8
#: natural_frequencies_hz[i] against sqrt(K_ii/M_ii)/(2π) (diagonal modal matrices): relative
#: tolerance on ω² (1e-6 on the frequency); the bundled table agrees to 2e-9.
FREQUENCY_RTOL = 2e-6
#: Modal matrices count as diagonal when every off-diagonal entry is within DIAGONAL_TOL of the
#: largest diagonal entry (modal coordinates; FE projections leave ~1e-13).
DIAGONAL_TOL = 1e-6
#: M_hh and K_hh must be symmetric to this fraction of their largest entry (room for matrices
#: assembled elsewhere and written with 7 significant digits).
SYMMETRY_TOL = 1e-6


def _as_real_array(name: str, value: Any, ndim: int) -> np.ndarray:
    """``value`` as a float64 array of ``ndim`` dimensions, finite, within its range
    (qtable_schema.check_values)."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TableError(f"Q table: {name}: not a real array ({exc})") from None
    if arr.ndim != ndim:
        raise TableError(f"Q table: {name}: shape {arr.shape}: expected {ndim} dimension(s)")
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise TableError(f"Q table: {name}{list(bad)} = {arr[tuple(bad)]}: not finite")
    _values_in_range(name, arr)
    return arr


def _values_in_range(name: str, arr: np.ndarray) -> None:
    try:
        check_values(name, arr)
    except TableError as exc:
        raise TableError(f"Q table: {exc}") from None


def _plain(value: Any) -> Any:
    """A numpy scalar or 0-d array as the Python value it holds; anything else unchanged."""
    if isinstance(value, np.generic) or (isinstance(value, np.ndarray) and value.ndim == 0):
        return value.item()
    return value


def _is_diagonal(matrix: np.ndarray) -> bool:
    """Every off-diagonal entry within DIAGONAL_TOL of the largest diagonal one."""
    off = matrix - np.diag(np.diag(matrix))
    return bool(np.abs(off).max(initial=0.0) <= DIAGONAL_TOL * np.abs(np.diag(matrix)).max())


def _omega2(mass: np.ndarray, stiffness: np.ndarray) -> tuple[np.ndarray, bool]:
    """In-vacuo ω² (rad²/s²) of K ξ = ω² M ξ and whether M, K are diagonal: K_ii/M_ii per
    mode when they are, else the generalized eigenvalues, ascending."""
    if _is_diagonal(mass) and _is_diagonal(stiffness):
        return np.diag(stiffness) / np.diag(mass), True
    return scipy.linalg.eigh(0.5 * (stiffness + stiffness.T), 0.5 * (mass + mass.T),
                             eigvals_only=True), False


def in_vacuo_frequencies_hz(mass: np.ndarray, stiffness: np.ndarray) -> np.ndarray:
    """The natural frequencies (Hz, shape (n,)) a table of these modal matrices carries: per
    mode sqrt(K_ii/M_ii)/(2π) when M_hh and K_hh are diagonal (modal coordinates, in their own
    order, which need not be ascending); else the in-vacuo frequencies of K ξ = ω² M ξ,
    ascending. Rigid-body round-off (ω² slightly below 0) gives 0. M_hh symmetric positive
    definite."""
    omega2, _ = _omega2(np.asarray(mass, dtype=float), np.asarray(stiffness, dtype=float))
    return np.sqrt(np.clip(omega2, 0.0, None)) / (2 * np.pi)


def _check_symmetric(name: str, matrix: np.ndarray) -> None:
    with np.errstate(all="ignore"):      # 1e308 − (−1e308) is inf: asymmetric, said below
        gap = np.abs(matrix - matrix.T)
    if not gap.max(initial=0.0) <= SYMMETRY_TOL * np.abs(matrix).max():
        i, j = np.unravel_index(int(np.argmax(gap)), gap.shape)
        raise TableError(f"Q table: {name}[{i}, {j}] = {float(matrix[i, j])!r} but {name}[{j}, {i}] "
                         f"= {float(matrix[j, i])!r}: must be symmetric")


def _check_structure(mass: np.ndarray, stiffness: np.ndarray, frequencies: np.ndarray) -> None:
    """M_hh symmetric positive definite; K_hh symmetric positive semi-definite with at least one
    elastic mode (ω² > RIGID_TOL·max|ω²|) and no negative ω² beyond round-off; the natural
    frequencies >= 0 and, when M and K are diagonal, f_i = sqrt(K_ii/M_ii)/(2π)."""
    _check_symmetric("modal_mass", mass)
    try:
        np.linalg.cholesky(0.5 * (mass + mass.T))
    except np.linalg.LinAlgError:
        raise TableError("Q table: modal_mass: not positive definite") from None
    _check_symmetric("modal_stiffness", stiffness)
    n = mass.shape[0]
    # overflow and underflow (a denormal M_ii) show as non-finite results, refused below
    with np.errstate(all="ignore"):
        try:
            omega2, diagonal = _omega2(mass, stiffness)
        except (np.linalg.LinAlgError, ValueError):
            omega2, diagonal = np.full(n, np.nan), False
    if not np.all(np.isfinite(omega2)):
        raise TableError("Q table: modal_stiffness / modal_mass: the in-vacuo eigenvalues "
                         "K ξ = ω² M ξ overflow (entries too large or too small to compute with)")
    top = float(np.abs(omega2).max())
    low = int(np.argmin(omega2))
    if omega2[low] < -RIGID_TOL * top:
        where = (f"modal_stiffness[{low}, {low}] = {float(stiffness[low, low])!r}" if diagonal else
                 f"modal_stiffness: eigenvalue ω² = {omega2[low]:.6g} rad²/s² of K ξ = ω² M ξ")
        raise TableError(f"Q table: {where}: negative stiffness (ω² < 0; a rigid-body mode has "
                         f"|ω²| <= {RIGID_TOL:g} of the largest, {top:.6g} rad²/s²): the structure "
                         "is statically unstable at zero airspeed, it has no flutter speed")
    if not np.any(omega2 > RIGID_TOL * top):
        raise TableError(f"Q table: modal_stiffness: no elastic mode (all {n} modes have zero "
                         "stiffness): a structure without stiffness has no flutter speed")
    negative = np.flatnonzero(frequencies < 0)
    if negative.size:
        i = int(negative[0])
        raise TableError(f"Q table: natural_frequencies_hz[{i}] = {float(frequencies[i])!r}: "
                         "must be >= 0 (Hz)")
    if diagonal:
        # per mode: the table's frequencies label its modes (lowest_modes, vg); a rigid-body
        # mode's frequency may be 0 whatever its round-off stiffness
        expected = np.sqrt(np.clip(omega2, 0.0, None)) / (2 * np.pi)
        with np.errstate(all="ignore"):
            given2 = (2 * np.pi * frequencies) ** 2
            bad = ~(np.abs(given2 - omega2) <= FREQUENCY_RTOL * np.abs(omega2) + RIGID_TOL * top)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise TableError(
                f"Q table: natural_frequencies_hz[{i}] = {float(frequencies[i])!r}: inconsistent with the "
                f"modal matrices, sqrt(modal_stiffness[{i}, {i}] / modal_mass[{i}, {i}]) / 2π = "
                f"{expected[i]:.9g} Hz (tolerance {FREQUENCY_RTOL / 2:g} relative)")


def _check_header_fields(header: dict) -> None:
    """The header fields by the file schema (qtable_schema), and the header's JSON form
    within the size and depth a file may hold (so that nothing unloadable is written)."""
    try:
        check_header(header, show=shown_python)
    except TableError as exc:
        raise TableError(f"Q table: {exc}") from None
    try:
        text = json.dumps(header, sort_keys=True, allow_nan=False)
    except (TypeError, ValueError, RecursionError) as exc:
        raise TableError(f"Q table: metadata: not JSON-serialisable ({exc})") from None
    if len(text) > MAX_HEADER_CHARS or header_depth(text) > MAX_HEADER_DEPTH:
        raise TableError(f"Q table: header: more than {MAX_HEADER_CHARS} characters or "
                         f"{MAX_HEADER_DEPTH} levels of nesting as JSON (metadata too large)")


@dataclass(frozen=True, eq=False)
class QTable:
    """Generalized aerodynamic forces over a (Mach, k) grid plus the modal matrices (SI).

    Construction validates every field and raises :class:`TableError` naming the field:
    the header fields by the file schema (:mod:`.qtable_schema`: types, choices, b_ref within
    :data:`~.qtable_schema.SEMICHORD_RANGE_M`), the dimensions within its limits, shapes,
    finiteness, increasing grids, M_hh symmetric positive definite, K_hh symmetric positive
    semi-definite with at least one elastic mode (rigid-body modes allowed, a negative
    stiffness is statically unstable and refused), and natural frequencies >= 0, equal to
    sqrt(K_ii/M_ii)/(2π) for diagonal modal matrices (see :data:`FREQUENCY_RTOL`).
    ``method`` is "bem", "piston" or "nastran"; ``thickness`` says whether the thickness
    correction was on; ``wing_hash`` identifies the wing definition that produced the table
    (sha256 hex, or "" when unknown); ``metadata`` is any JSON-serialisable dict
    (e.g. ``{"regime": "subsonic"}`` for a Mach 0 Nastran table).
    """

    mach: np.ndarray
    reduced_frequency: np.ndarray
    Q: np.ndarray
    modal_mass: np.ndarray
    modal_stiffness: np.ndarray
    modal_damping: np.ndarray
    semichord_ref: float
    natural_frequencies_hz: np.ndarray
    method: str
    thickness: bool
    wing_hash: str = ""
    code_version: str = ""
    units: str = "SI"
    description: str = ""
    metadata: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        set_ = lambda name, v: object.__setattr__(self, name, v)  # noqa: E731 (frozen dataclass)
        for name in ("semichord_ref", "method", "thickness", "wing_hash", "code_version", "units",
                     "description"):
            set_(name, _plain(getattr(self, name)))
        _check_header_fields(self.header())
        mach = _as_real_array("mach", self.mach, 1)
        k = _as_real_array("reduced_frequency", self.reduced_frequency, 1)
        if mach.size < 1 or k.size < 2:
            raise TableError(f"Q table: needs >= 1 Mach and >= 2 reduced frequencies, "
                             f"got mach {mach.shape}, reduced_frequency {k.shape}")
        for name, arr in (("mach", mach), ("reduced_frequency", k)):
            if np.any(np.diff(arr) <= 0):
                i = int(np.argmax(np.diff(arr) <= 0))
                raise TableError(f"Q table: {name}[{i + 1}] = {arr[i + 1]} after {arr[i]}: "
                                 "must be strictly increasing")
        try:
            Q = np.array(self.Q, dtype=complex)
        except (TypeError, ValueError) as exc:
            raise TableError(f"Q table: Q: not a complex array ({exc})") from None
        if Q.ndim != 4 or Q.shape[:2] != (mach.size, k.size) or Q.shape[2] != Q.shape[3]:
            raise TableError(f"Q table: Q: shape {Q.shape}: expected (n_mach, n_k, n, n) = "
                             f"({mach.size}, {k.size}, n, n)")
        n = Q.shape[2]
        if n < 1:
            raise TableError("Q table: Q: no modes (n = 0)")
        try:
            check_dimensions({"n_mach": mach.size, "n_k": k.size, "n": n})
        except TableError as exc:
            raise TableError(f"Q table: {exc}") from None
        if not np.all(np.isfinite(Q)):
            bad = tuple(np.argwhere(~np.isfinite(Q))[0])
            raise TableError(f"Q table: Q{list(bad)} = {Q[bad]}: not finite")
        _values_in_range("Q", Q)
        mats = {}
        for name in ("modal_mass", "modal_stiffness", "modal_damping"):
            arr = _as_real_array(name, getattr(self, name), 2)
            if arr.shape != (n, n):
                raise TableError(f"Q table: {name}: shape {arr.shape}: expected ({n}, {n}) to match Q")
            mats[name] = arr
        fn = _as_real_array("natural_frequencies_hz", self.natural_frequencies_hz, 1)
        if fn.shape != (n,):
            raise TableError(f"Q table: natural_frequencies_hz: shape {fn.shape}: expected ({n},)")
        _check_structure(mats["modal_mass"], mats["modal_stiffness"], fn)
        for name, arr in (("mach", mach), ("reduced_frequency", k), ("Q", Q),
                          ("natural_frequencies_hz", fn), *mats.items()):
            arr.setflags(write=False)
            set_(name, arr)
        set_("semichord_ref", float(self.semichord_ref))
        set_("metadata", dict(self.metadata))

    @property
    def n_modes(self) -> int:
        """Number of modes n."""
        return int(self.Q.shape[2])

    def lowest_modes(self, n: int) -> "QTable":
        """The same table restricted to its ``n`` lowest-frequency modes: Q, the modal matrices
        and the frequencies of those modes (generalized forces of a mode subset are exactly the
        sub-blocks, the modes being fixed). Used to check mode truncation."""
        if not 1 <= n <= self.n_modes:
            raise TableError(f"Q table: lowest_modes n = {n}: must be 1 .. {self.n_modes}")
        keep = np.sort(np.argsort(self.natural_frequencies_hz, kind="stable")[:n])
        block = np.ix_(keep, keep)
        return QTable(mach=self.mach, reduced_frequency=self.reduced_frequency,
                      Q=self.Q[:, :, keep][:, :, :, keep], modal_mass=self.modal_mass[block],
                      modal_stiffness=self.modal_stiffness[block],
                      modal_damping=self.modal_damping[block], semichord_ref=self.semichord_ref,
                      natural_frequencies_hz=self.natural_frequencies_hz[keep],
                      method=self.method, thickness=self.thickness, wing_hash=self.wing_hash,
                      code_version=self.code_version, units=self.units,
                      description=self.description, metadata=self.metadata)

    @property
    def content_hash(self) -> str:
        """sha256 (hex) over every array and every metadata field, as stored on disk."""
        return content_hash_of(self.arrays(), self.header())

    def arrays(self) -> dict[str, np.ndarray]:
        """The numeric arrays by their on-disk names (Q split into real and imaginary parts)."""
        return {
            "mach": self.mach, "reduced_frequency": self.reduced_frequency,
            "Q_real": np.ascontiguousarray(self.Q.real), "Q_imag": np.ascontiguousarray(self.Q.imag),
            "modal_mass": self.modal_mass, "modal_stiffness": self.modal_stiffness,
            "modal_damping": self.modal_damping, "natural_frequencies_hz": self.natural_frequencies_hz,
        }

    def header(self) -> dict[str, Any]:
        """The non-array fields (JSON header on disk)."""
        return {
            "format_version": FORMAT_VERSION, "semichord_ref": self.semichord_ref,
            "method": self.method, "thickness": self.thickness, "wing_hash": self.wing_hash,
            "code_version": self.code_version, "units": self.units,
            "description": self.description, "metadata": self.metadata,
        }


def content_hash_of(arrays: dict[str, np.ndarray], header: dict[str, Any]) -> str:
    """sha256 hex digest over the arrays (name, dtype, shape, little-endian bytes) and the
    header (canonical JSON, sorted keys); the same bytes whatever the platform."""
    h = hashlib.sha256()
    for name in sorted(arrays):
        arr = np.ascontiguousarray(arrays[name], dtype="<f8")
        h.update(f"{name}|{arr.dtype.str}|{arr.shape}|".encode())
        h.update(arr.tobytes())
    h.update(json.dumps(header, sort_keys=True, allow_nan=False).encode())
    return h.hexdigest()
