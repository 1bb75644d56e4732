"""The modal model of a wing: natural frequencies and mode shapes on the planform.

This is what the aerodynamic coupling consumes (docs/NOTATION.md, "Structure").
"""
from __future__ import annotations

import hashlib
import io
import os
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np

from solver_core.fileio import atomic_write
from solver_core.structure.errors import StructureInputError
from solver_core.structure.sampling import interpolate, locate_points

__all__ = ["ModalModel", "ModeSample", "save_modes", "load_modes", "file_digest"]

_ARRAY_FIELDS = ("frequencies_hz", "modal_mass", "modal_stiffness", "node_xyz",
                 "displacement", "slope_x", "slope_y", "elements")


def file_digest(path: str | os.PathLike) -> str:
    """SHA-256 of a file's bytes, hex (first 16 characters), for ``source`` strings."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]


class ModeSample(NamedTuple):
    """Mode shapes at sample points, each (n_points, n_modes): deflection w (m per unit
    modal coordinate), slope_x = ∂w/∂x and slope_y = ∂w/∂y (per unit modal coordinate)."""

    deflection: np.ndarray
    slope_x: np.ndarray
    slope_y: np.ndarray


@dataclass(frozen=True, eq=False)
class ModalModel:
    """Natural modes of a plate model (SI units).

    frequencies_hz (n,): natural frequencies, ascending.
    modal_mass (n, n) = ΦᵀMΦ and modal_stiffness (n, n) = ΦᵀKΦ: the modes are
      mass-normalised, so modal_mass is the identity and modal_stiffness is
      diag(ω²) (rad²/s²) to round-off; both are kept as computed, not idealised.
    node_xyz (n_nodes, 3) m: structural nodes.
    displacement (n_nodes, n): w (m) per unit modal coordinate.
    slope_x, slope_y (n_nodes, n): ∂w/∂x = −r_y and ∂w/∂y = r_x from the nodal
      rotations (pyfe3d's plate has displacements u + z r_y, v − z r_x, and its
      transverse shear strains w,x + r_y, w,y − r_x vanish in the thin limit).
    elements (e, 4): node indices of the shell elements (−1 in column 3 for a
      triangle), used by :meth:`sample`.
    source: where the structure came from (file path and content hash).
    zero_energy_omega2: ω² (rad²/s²) at or below which a mode is a zero-energy motion at
      this model's precision (:data:`solver_core.structure.modes.ZERO_ENERGY_RATIO` times
      ‖K‖/‖M‖ of the solved eigenproblem); None for modes read from a file.
    """

    frequencies_hz: np.ndarray
    modal_mass: np.ndarray
    modal_stiffness: np.ndarray
    node_xyz: np.ndarray
    displacement: np.ndarray
    slope_x: np.ndarray
    slope_y: np.ndarray
    elements: np.ndarray
    source: str = ""
    zero_energy_omega2: float | None = None

    @property
    def n_modes(self) -> int:
        return int(self.frequencies_hz.shape[0])

    @property
    def omega(self) -> np.ndarray:
        """Circular natural frequencies ω (rad/s), (n,)."""
        return 2.0 * np.pi * self.frequencies_hz

    def unit_deflection_mass(self) -> np.ndarray:
        """(n,) kg: generalized mass of each mode scaled to max |w| = 1 m over the nodes."""
        peak = np.abs(self.displacement).max(axis=0)
        return np.diag(self.modal_mass) / np.where(peak > 0, peak, np.nan) ** 2

    def sample(self, x, y, *, tol: float = 1e-6) -> ModeSample:
        """Mode shapes at planform points ``x``, ``y`` (m, any equal shapes, flattened).

        Each point is located in the structural mesh (projected on the x-y plane) and
        the nodal w, ∂w/∂x, ∂w/∂y are interpolated with the element's shape functions.
        Raises :class:`~solver_core.structure.errors.SamplingError` for a point outside
        the structure (``tol`` is the allowed excursion in element natural coordinates).
        """
        points = np.column_stack([np.ravel(x), np.ravel(y)]).astype(float)
        element_index, weights = locate_points(self.node_xyz[:, :2], self.elements, points, tol=tol)
        return ModeSample(
            interpolate(self.elements, element_index, weights, self.displacement),
            interpolate(self.elements, element_index, weights, self.slope_x),
            interpolate(self.elements, element_index, weights, self.slope_y),
        )

    def save(self, path: str | os.PathLike) -> None:
        save_modes(self, path)


def save_modes(modes: ModalModel, path: str | os.PathLike) -> None:
    """Write ``modes`` to ``path`` as .npz (no pickle), atomically (temp file + os.replace)."""
    path = Path(path)
    buffer = io.BytesIO()
    arrays = {name: np.asarray(getattr(modes, name)) for name in _ARRAY_FIELDS}
    np.savez(buffer, source=np.array(modes.source), **arrays)
    atomic_write(path, lambda tmp: Path(tmp).write_bytes(buffer.getvalue()))


def load_modes(path: str | os.PathLike) -> ModalModel:
    """Read a file written by :func:`save_modes`; a missing or malformed file → InputError."""
    try:
        with np.load(path, allow_pickle=False) as data:
            values = {name: np.array(data[name]) for name in _ARRAY_FIELDS}
            source = str(data["source"])
    except FileNotFoundError:
        raise StructureInputError(f"modes file {str(path)!r}: not found") from None
    except (KeyError, ValueError, OSError) as exc:
        raise StructureInputError(f"modes file {str(path)!r}: not a modes .npz file ({exc})") from None
    return ModalModel(source=source, **values)
