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

from solver_core.errors import InputError

__all__ = ["QTable", "TableError", "FORMAT_VERSION", "AERO_METHODS", "content_hash_of"]

#: Version of the on-disk layout; loading refuses any other (docs/QTABLE_FORMAT.md, version policy).
FORMAT_VERSION = 1
#: The aerodynamic methods a table may come from.
AERO_METHODS = ("bem", "piston", "nastran")


class TableError(InputError):
    """A Q table (in memory or on disk) is malformed; the message names the field and value."""


def _as_real_array(name: str, value: Any, ndim: int) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TableError(f"Q table: {name}: not a real array ({exc})") from None
    if arr.ndim != ndim:
        raise TableError(f"Q table: {name}: shape {arr.shape}: expected {ndim} dimension(s)")
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise TableError(f"Q table: {name}{list(bad)} = {arr[tuple(bad)]}: not finite")
    return arr


@dataclass(frozen=True, eq=False)
class QTable:
    """Generalized aerodynamic forces over a (Mach, k) grid plus the modal matrices (SI).

    Construction validates every field and raises :class:`TableError` naming the field.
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
        if mach[0] < 0:
            raise TableError(f"Q table: mach[0] = {mach[0]}: must be >= 0")
        if k[0] < 0:
            raise TableError(f"Q table: reduced_frequency[0] = {k[0]}: must be >= 0")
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
        if not np.all(np.isfinite(Q)):
            bad = tuple(np.argwhere(~np.isfinite(Q))[0])
            raise TableError(f"Q table: Q{list(bad)} = {Q[bad]}: not finite")
        mats = {}
        for name in ("modal_mass", "modal_stiffness", "modal_damping"):
            arr = _as_real_array(name, getattr(self, name), 2)
            if arr.shape != (n, n):
                raise TableError(f"Q table: {name}: shape {arr.shape}: expected ({n}, {n}) to match Q")
            mats[name] = arr
        try:
            np.linalg.cholesky(0.5 * (mats["modal_mass"] + mats["modal_mass"].T))
        except np.linalg.LinAlgError:
            raise TableError("Q table: modal_mass: not positive definite") from None
        fn = _as_real_array("natural_frequencies_hz", self.natural_frequencies_hz, 1)
        if fn.shape != (n,):
            raise TableError(f"Q table: natural_frequencies_hz: shape {fn.shape}: expected ({n},)")
        b = float(self.semichord_ref)
        if not (np.isfinite(b) and b > 0):
            raise TableError(f"Q table: semichord_ref = {self.semichord_ref}: must be a finite length > 0 (m)")
        if self.method not in AERO_METHODS:
            raise TableError(f"Q table: method = {self.method!r}: must be one of {AERO_METHODS}")
        if self.units != "SI":
            raise TableError(f"Q table: units = {self.units!r}: tables are stored in SI only "
                             "(convert at import, see docs/QTABLE_FORMAT.md)")
        try:
            json.dumps(self.metadata, allow_nan=False)
        except (TypeError, ValueError) as exc:
            raise TableError(f"Q table: metadata: not JSON-serialisable ({exc})") from None
        for name, arr in (("mach", mach), ("reduced_frequency", k), ("Q", Q),
                          ("natural_frequencies_hz", fn), *mats.items()):
            arr.setflags(write=False)
            set_(name, arr)
        set_("semichord_ref", b)
        set_("thickness", bool(self.thickness))
        for name in ("wing_hash", "code_version", "description"):
            set_(name, str(getattr(self, name)))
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
