"""Interpolation of Q(M, k) inside a table, never outside it.

In k: cubic splines (not-a-knot) on Q^R = Re Q and on Q^I/k = Im Q / k, the two quantities
the p-k equations use (docs/FLUTTER.md); a piston-theory table Q = Q0 + ik Q1 is then
reproduced exactly. Where the grid holds k = 0, Q^I/k there is the slope at k = 0 of the
cubic spline through Im Q (the limit of Im Q / k), computed from the data.

In Mach: cubic spline (linear for two Mach numbers) on β·Q with β = sqrt(M² − 1) when
every Mach of the table is supersonic (supersonic Q varies roughly like 1/β), on Q
itself otherwise (e.g. a Mach 0 Nastran table). A one-Mach table answers only at its Mach.

Both splines are linear in the data, so the table is stored as spline coefficients per Mach
(``coef_real``, ``coef_imag_over_k``: (n_m, 4, n_k − 1, n, n), scipy's PPoly order, highest
power first) and a Mach number selects a weighted sum of them (:meth:`QTableInterpolator.slice`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from solver_core.errors import InputError
from solver_core.numtext import given
from solver_core.tables.qtable import QTable

__all__ = ["QTableInterpolator", "OutOfTableError", "MachSlice"]

#: Relative slack at the grid ends (round-off only; nothing is extrapolated).
_EDGE_SLACK = 1e-12

#: Mach slices kept by :meth:`QTableInterpolator.slice` (the monitor's sample and its
#: matched-point iterates).
_SLICE_CACHE_SIZE = 8


class OutOfTableError(InputError):
    """A Mach number or reduced frequency lies outside the table; nothing is extrapolated.

    The message quotes the value as given (its text when it was read from an argument, else
    every digit of the float) and the table's ends exactly: a value just outside is never
    shown rounded onto the end it lies beyond."""

    def __init__(self, quantity: str, value: float, lo: float, hi: float):
        self.quantity, self.value, self.lo, self.hi = quantity, float(value), float(lo), float(hi)
        super().__init__(f"{quantity} = {given(value)} is outside the Q table range "
                         f"[{given(self.lo)}, {given(self.hi)}]: refusing to extrapolate")


def _spline_coefficients(x: np.ndarray, y: np.ndarray, kind: str = "cubic") -> np.ndarray:
    """PPoly coefficients (4, len(x) − 1, ...) of the not-a-knot cubic spline through y(x)
    along axis 0, or of the broken line (``kind`` "linear"; also for two points), padded
    to cubic form."""
    if x.size == 2 or kind == "linear":
        slope = np.diff(y, axis=0) / np.diff(x).reshape((-1,) + (1,) * (y.ndim - 1))
        zeros = np.zeros_like(slope)
        return np.stack([zeros, zeros, slope, y[:-1]])
    return CubicSpline(x, y, axis=0, bc_type="not-a-knot").c


@dataclass(frozen=True)
class MachSlice:
    """The k-splines of one Mach number: Q^R(k) and Q^I(k)/k as piecewise cubics.

    ``k_grid`` (n_k,), ``coef_real`` and ``coef_imag_over_k`` (4, n_k − 1, n, n), real;
    Q(k) = Q^R(k) + i k (Q^I/k)(k), m² per unit coordinate, at Mach ``mach``.
    """

    mach: float
    k_grid: np.ndarray
    coef_real: np.ndarray
    coef_imag_over_k: np.ndarray

    def _locate(self, k: float) -> tuple[int, float]:
        lo, hi = self.k_grid[0], self.k_grid[-1]
        slack = _EDGE_SLACK * max(1.0, hi)
        if not (lo - slack <= k <= hi + slack):
            raise OutOfTableError("reduced frequency k", k, lo, hi)
        i = int(np.clip(np.searchsorted(self.k_grid, k) - 1, 0, self.k_grid.size - 2))
        return i, k - self.k_grid[i]

    def parts(self, k: float) -> tuple[np.ndarray, np.ndarray]:
        """(Q^R(k), Q^I(k)/k), each (n, n) real."""
        i, t = self._locate(k)
        cr, ci = self.coef_real[:, i], self.coef_imag_over_k[:, i]
        return (((cr[0] * t + cr[1]) * t + cr[2]) * t + cr[3],
                ((ci[0] * t + ci[1]) * t + ci[2]) * t + ci[3])

    def Q(self, k: float) -> np.ndarray:
        """Q(M, k) (n, n) complex, m² per unit coordinate."""
        real, imag_over_k = self.parts(k)
        return real + 1j * k * imag_over_k


class QTableInterpolator:
    """Q(M, k) anywhere inside ``table``; :class:`OutOfTableError` outside it.

    Attributes used by the flutter kernels: ``k_grid`` (n_k,), ``mach_grid`` (n_m,),
    ``coef_real``/``coef_imag_over_k`` (n_m, 4, n_k − 1, n, n) of β_j·Q at each Mach M_j,
    and the modal matrices of the table (SI). ``k_interpolation`` "linear" replaces the cubic
    splines in k by broken lines (what Nastran's p-k does with a short k list); the default is
    the table's ``metadata["k_interpolation"]`` when present (the Nastran import sets "linear":
    a cubic through a sparse MKAERO k list can overshoot), else "cubic".
    """

    def __init__(self, table: QTable, *, mach_tolerance: float = 1e-9, k_interpolation: str | None = None):
        self.table = table
        self.mach_grid = np.asarray(table.mach, dtype=float)
        self.k_grid = np.asarray(table.reduced_frequency, dtype=float)
        self.mach_tolerance = float(mach_tolerance)
        if k_interpolation is None:
            k_interpolation = str(table.metadata.get("k_interpolation", "cubic"))
        if k_interpolation not in ("cubic", "linear"):
            raise InputError(f"k_interpolation = {k_interpolation!r}: must be 'cubic' or 'linear'")
        self.k_interpolation = k_interpolation
        self.supersonic = bool(np.all(self.mach_grid > 1.0))
        scale = self._scale(self.mach_grid)                       # (n_m,)
        scaled = table.Q * scale[:, None, None, None]             # (n_m, n_k, n, n)
        k = self.k_grid
        real = scaled.real
        imag_over_k = np.empty_like(real)
        positive = k > 0
        imag_over_k[:, positive] = scaled.imag[:, positive] / k[positive, None, None]
        if not positive[0]:
            # k = 0 on the grid: the limit of Im Q / k is the slope of Im Q at k = 0.
            for j in range(self.mach_grid.size):
                imag_over_k[j, 0] = _spline_coefficients(k, scaled.imag[j])[2, 0]
        self.coef_real = np.stack([_spline_coefficients(k, real[j], k_interpolation)
                                   for j in range(real.shape[0])])
        self.coef_imag_over_k = np.stack([_spline_coefficients(k, imag_over_k[j], k_interpolation)
                                          for j in range(real.shape[0])])
        # (n_m, everything else) views: a Mach slice is one vector-matrix product
        self._flat_real = self.coef_real.reshape(self.mach_grid.size, -1)
        self._flat_imag = self.coef_imag_over_k.reshape(self.mach_grid.size, -1)
        if self.mach_grid.size >= 2:
            self._mach_coef = _spline_coefficients(self.mach_grid, np.eye(self.mach_grid.size))
        self.modal_mass = np.asarray(table.modal_mass)
        self.modal_stiffness = np.asarray(table.modal_stiffness)
        self.modal_damping = np.asarray(table.modal_damping)
        self.semichord_ref = float(table.semichord_ref)
        self.n_modes = table.n_modes
        self._slices: dict[float, MachSlice] = {}

    def _scale(self, mach):
        if self.supersonic:
            return np.sqrt(np.asarray(mach, dtype=float) ** 2 - 1.0)
        return np.ones_like(np.asarray(mach, dtype=float))

    @property
    def mach_range(self) -> tuple[float, float]:
        return float(self.mach_grid[0]), float(self.mach_grid[-1])

    @property
    def k_range(self) -> tuple[float, float]:
        return float(self.k_grid[0]), float(self.k_grid[-1])

    def mach_weights(self, mach: float) -> np.ndarray:
        """(n_m,) weights w_j with β(M)·Q(M) = Σ_j w_j β_j Q(M_j) (cubic spline cardinals)."""
        value, mach = mach, float(mach)
        lo, hi = self.mach_range
        if self.mach_grid.size == 1:
            if not (abs(mach - lo) <= self.mach_tolerance) or not np.isfinite(mach):
                raise OutOfTableError("Mach", value, lo, hi)
            return np.ones(1)
        slack = _EDGE_SLACK * max(1.0, hi)
        if not (lo - slack <= mach <= hi + slack):
            raise OutOfTableError("Mach", value, lo, hi)
        i = int(np.clip(np.searchsorted(self.mach_grid, mach) - 1, 0, self.mach_grid.size - 2))
        t = mach - self.mach_grid[i]
        c = self._mach_coef[:, i]
        return ((c[0] * t + c[1]) * t + c[2]) * t + c[3]

    def slice(self, mach: float) -> MachSlice:
        """The k-splines at one Mach number (weights applied, 1/β(M) folded in).

        The last few slices are kept (keyed by the exact Mach value): a monitor sample asks
        for the same Mach several times (flutter point, divergence, modal damping), and each
        slice is an (n_m) x (4 (n_k − 1) n²) product. The slice arrays are read-only.
        """
        key = float(mach)
        cached = self._slices.get(key)
        if cached is not None:
            return cached
        w = self.mach_weights(mach) / float(self._scale(mach))
        shape = self.coef_real.shape[1:]
        real, imag = (w @ self._flat_real).reshape(shape), (w @ self._flat_imag).reshape(shape)
        real.flags.writeable = False
        imag.flags.writeable = False
        result = MachSlice(key, self.k_grid, real, imag)
        if len(self._slices) >= _SLICE_CACHE_SIZE:
            self._slices.pop(next(iter(self._slices)))     # oldest first (dict order)
        self._slices[key] = result
        return result

    def Q(self, mach: float, k: float) -> np.ndarray:
        """Q(M, k) (n, n) complex, m² per unit coordinate; OutOfTableError outside the table."""
        return self.slice(mach).Q(float(k))
