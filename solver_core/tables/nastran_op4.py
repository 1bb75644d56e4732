"""Import of Nastran modal matrices (OUTPUT4) into a Q table.

Nastran writes, for h-set (modal) coordinates: KHH stiffness, MHH mass, BHH viscous damping
(when present) and QHH/QHHL, the generalized aerodynamic forces per unit dynamic pressure
(force = q·QHH·u_h, the convention of docs/NOTATION.md; Nastran's p-k equation
[M p² + (B − ρc̄V Q^I/(4k)) p + (K − q Q^R)] u = 0 with c̄ = 2b is the one of docs/FLUTTER.md),
for the (Mach, k) pairs of the MKAERO entries: one n×n block per pair, side by side
(n rows, n·n_pairs columns). The k list, Mach list and reference chord live in the deck, not
in the OP4 file, so they are arguments here (docs/QTABLE_FORMAT.md, "Nastran import").
The file is read by :mod:`solver_core.tables.op4_reader` (exactly, or refused).

Units: Nastran's generalized coordinate is dimensionless (the modes carry the length), so
K and M carry energy units (force·length per unit coordinate²) and QHH length³. Converted to
SI: K, M, B × F·L (F, L = SI size of the deck's force and length units), Q × L³.

What is refused beyond the file's syntax (each a physical range or a property every modal
model has): arguments outside :data:`REFERENCE_CHORD_RANGE_M`, :data:`REDUCED_FREQUENCY_RANGE`,
:data:`MACH_RANGE`; a complex KHH, MHH or BHH; MHH not symmetric positive definite, KHH not
symmetric positive semi-definite, BHH not symmetric (to :data:`SYMMETRY_TOLERANCE`); any
entry beyond :data:`MAX_MAGNITUDE_SI`; a natural frequency above :data:`MAX_FREQUENCY_HZ`.
"""
from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from solver_core import __version__
from solver_core.numtext import given
from solver_core.tables.op4_reader import read_op4
from solver_core.tables.qtable import QTable, TableError, in_vacuo_frequencies_hz
from solver_core.units import FOOT, INCH, LBF, MILLIMETRE

__all__ = ["import_op4", "UNIT_SYSTEMS", "REFERENCE_CHORD_RANGE_M", "REDUCED_FREQUENCY_RANGE",
           "MACH_RANGE", "MAX_MAGNITUDE_SI", "MAX_FREQUENCY_HZ", "SYMMETRY_TOLERANCE"]

#: Deck unit systems: (SI size of the force unit in N, of the length unit in m).
UNIT_SYSTEMS = {"lbf-in-s": (LBF, INCH), "lbf-ft-s": (LBF, FOOT), "N-m-s": (1.0, 1.0),
                "N-mm-s": (1.0, MILLIMETRE)}
#: AERO REFC accepted, m: from a 1 mm wind-tunnel strip to a 1 km chord (every aircraft and
#: model lies far inside; 1e308 in used to be accepted and overflowed in the K method).
REFERENCE_CHORD_RANGE_M = (1e-3, 1e3)
#: MKAERO reduced frequencies k = ω·REFC/(2V) accepted: Nastran decks list 0.0001 ... 10;
#: above 100 the wave length of the motion is a small fraction of the chord.
REDUCED_FREQUENCY_RANGE = (0.0, 100.0)
#: MKAERO Mach numbers accepted (linear potential aerodynamics is not used above 10).
MACH_RANGE = (0.0, 10.0)
#: Largest |entry| of KHH, MHH, BHH, QHH in SI accepted: generalized matrices of any mode
#: normalisation (unit peak in m, in or mm, unit modal mass) stay below 1e25; beyond 1e30 the
#: entries are not a structure's, and the flutter solvers' products would overflow near 1e308.
MAX_MAGNITUDE_SI = 1e30
#: Highest natural frequency accepted, Hz (a flutter model's modes lie below a few kHz).
MAX_FREQUENCY_HZ = 1e5
#: Relative asymmetry accepted in MHH, KHH, BHH: |A - Aᵀ| <= tolerance · max |A|. Nastran
#: writes both triangles of a symmetric matrix from the same value; 1e-6 leaves room for
#: matrices assembled elsewhere and written with 7 significant digits.
SYMMETRY_TOLERANCE = 1e-6


def _option(name: str, value, low: float, high: float, unit: str = "") -> float:
    """``value`` as a float when it is a finite number in [low, high]; else TableError quoting
    the value as given (:func:`solver_core.numtext.given`)."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise TableError(f"{name} = {given(value)}: not a number") from None
    if not (math.isfinite(number) and low <= number <= high):
        raise TableError(f"{name} = {given(value)}: must be within "
                         f"{low:g} and {high:g}{unit}")
    return number


def _check_matrices(label: str, mats: dict[str, np.ndarray], names: tuple[str, ...]) -> None:
    """The real modal matrices ``names`` (those present): real, symmetric, bounded."""
    for name in names:
        if name not in mats:
            continue
        A = mats[name]
        if np.iscomplexobj(A):
            raise TableError(f"{label}: {name} is complex: a modal {name[0]} matrix is real")
        scale = float(np.abs(A).max())
        asym = np.abs(A - A.T)
        if asym.max() > SYMMETRY_TOLERANCE * scale:
            i, j = np.unravel_index(int(np.argmax(asym)), A.shape)
            raise TableError(f"{label}: {name} is not symmetric: row {i + 1} column {j + 1} = "
                             f"{A[i, j]!r}, row {j + 1} column {i + 1} = {A[j, i]!r}")


def _check_magnitude(label: str, name: str, A_si: np.ndarray, unit: str) -> None:
    big = np.abs(A_si) > MAX_MAGNITUDE_SI
    if big.any():
        i, j = np.argwhere(big)[0]
        raise TableError(f"{label}: {name} row {i + 1} column {j + 1}: |entry| = "
                         f"{abs(A_si[i, j]):.3e} {unit} in SI: beyond {MAX_MAGNITUDE_SI:g}, not a "
                         "modal matrix of a structure")


def import_op4(path: str | os.PathLike, *, reduced_frequencies, mach=(0.0,), reference_chord=None,
               semichord=None, units: str = "lbf-in-s", qhh_name: str | None = None,
               order: str = "mach-major", regime: str | None = None,
               k_interpolation: str = "linear", description: str = "") -> QTable:
    """A :class:`QTable` (SI, method "nastran") from an OUTPUT4 file.

    ``reduced_frequencies``: the MKAERO k list (k = ω c̄/(2V)), in the file's block order;
    ``mach``: the MKAERO Mach list; ``reference_chord`` c̄ (AERO REFC) or ``semichord`` b = c̄/2,
    in the deck's length unit; ``units``: one of :data:`UNIT_SYSTEMS`; ``qhh_name``: the
    aerodynamic matrix (default QHHL, else QHH); ``order``: "mach-major" (all k of the first
    Mach, then the next) or "k-major"; ``regime``: stored in metadata (default "subsonic" when
    every Mach < 1, "supersonic" when every Mach > 1, else "mixed"); ``k_interpolation``:
    stored in metadata as the interpolator's default ("linear", as Nastran's p-k, or "cubic").
    """
    if k_interpolation not in ("linear", "cubic"):
        raise TableError(f"k_interpolation = {k_interpolation!r}: must be 'linear' or 'cubic'")
    path = Path(path)
    if units not in UNIT_SYSTEMS:
        raise TableError(f"units = {units!r}: must be one of {sorted(UNIT_SYSTEMS)}")
    force, length = UNIT_SYSTEMS[units]
    if (reference_chord is None) == (semichord is None):
        raise TableError("give exactly one of reference_chord (REFC) and semichord")
    low, high = (v / length for v in REFERENCE_CHORD_RANGE_M)
    unit_name = units.split("-")[1]                 # the deck's length unit: in, ft, m, mm
    if semichord is None:
        b = 0.5 * _option("reference chord REFC (--refc)", reference_chord, low, high,
                          f" {unit_name} (1 mm to 1 km)")
    else:
        b = _option("semichord (--semichord)", semichord, low / 2, high / 2,
                    f" {unit_name} (0.5 mm to 500 m)")
    ks = np.array([_option(f"reduced frequency k[{i}] (--k)", k, *REDUCED_FREQUENCY_RANGE)
                   for i, k in enumerate(np.ravel(np.asarray(reduced_frequencies, dtype=object)))])
    machs = np.array([_option(f"Mach number [{i}] (--mach)", m, *MACH_RANGE)
                      for i, m in enumerate(np.ravel(np.asarray(mach, dtype=object)))])
    if order not in ("mach-major", "k-major"):
        raise TableError(f"order = {order!r}: must be 'mach-major' or 'k-major'")
    if qhh_name is not None and not (isinstance(qhh_name, str) and 1 <= len(qhh_name.strip()) <= 8):
        # an empty name is not "the default": the user asked for a matrix and named none
        raise TableError(f"aerodynamic matrix name (--qhh) = {qhh_name!r}: must be an OUTPUT4 "
                         "matrix name of 1 to 8 characters")
    label = f"OUTPUT4 file {str(path)!r}"
    mats = read_op4(path)
    for name in ("KHH", "MHH"):
        if name not in mats:
            raise TableError(f"{label}: no {name} matrix (found {', '.join(sorted(mats))})")
    names = [qhh_name.strip().upper()] if qhh_name is not None else ["QHHL", "QHH"]
    found = [nm for nm in names if nm in mats]
    if not found:
        raise TableError(f"{label}: no {' or '.join(names)} matrix (found {', '.join(sorted(mats))})")
    K, M = mats["KHH"], mats["MHH"]
    n = K.shape[0]
    for name in ("KHH", "MHH", "BHH"):
        if name in mats and mats[name].shape != (n, n):
            raise TableError(f"{label}: KHH {K.shape}, {name} {mats[name].shape}: the modal matrices "
                             "must be square and of one size")
    _check_matrices(label, mats, ("KHH", "MHH", "BHH"))
    qhh = np.asarray(mats[found[0]], dtype=complex)
    n_pairs = machs.size * ks.size
    if qhh.shape != (n, n * n_pairs):
        raise TableError(f"{label}: {found[0]} shape {qhh.shape}: expected ({n}, {n * n_pairs}) "
                         f"for {n} modes × {machs.size} Mach × {ks.size} k (check --k and --mach)")
    blocks = qhh.reshape(n, n_pairs, n).transpose(1, 0, 2)     # (pair, i, j)
    if order == "mach-major":
        Q = blocks.reshape(machs.size, ks.size, n, n)
    else:
        Q = blocks.reshape(ks.size, machs.size, n, n).transpose(1, 0, 2, 3)
    B = mats["BHH"] if "BHH" in mats else np.zeros((n, n))
    energy = force * length
    K_si, M_si, B_si, Q_si = K * energy, M * energy, B * energy, Q * length**3
    for name, A, unit in (("KHH", K_si, "N·m"), ("MHH", M_si, "kg·m²"), ("BHH", B_si, "N·m·s"),
                          (found[0], qhh * length**3, "m³")):
        _check_magnitude(label, name, A, unit)
    try:
        np.linalg.cholesky(0.5 * (M_si + M_si.T))
    except np.linalg.LinAlgError:
        raise TableError(f"{label}: MHH is not positive definite") from None
    # a KHH that is not positive semi-definite (statically unstable without air) is refused
    # by QTable's structure check below, with the tolerance every table gets
    with np.errstate(invalid="ignore"):
        fn = in_vacuo_frequencies_hz(M_si, K_si)
    if np.nanmax(fn, initial=0.0) > MAX_FREQUENCY_HZ:
        raise TableError(f"{label}: KHH and MHH give a natural frequency of "
                         f"{np.nanmax(fn):.6g} Hz: above {MAX_FREQUENCY_HZ:g} Hz, not a flutter "
                         "model's mode")
    if regime is None:
        regime = "subsonic" if np.all(machs < 1) else "supersonic" if np.all(machs > 1) else "mixed"
    try:
        return _as_table(machs, ks, Q_si, M_si, K_si, B_si, b * length, fn, description, path,
                         regime, units, found[0], order, k_interpolation)
    except TableError as exc:
        # QTable's checks (statically unstable, asymmetric, ...) name the field: add the file
        raise TableError(f"{label}: {exc}") from None


def _as_table(machs, ks, Q_si, M_si, K_si, B_si, semichord, fn, description, path, regime, units,
              aero_matrix, order, k_interpolation) -> QTable:
    return QTable(
        mach=machs, reduced_frequency=ks, Q=Q_si, modal_mass=M_si, modal_stiffness=K_si,
        modal_damping=B_si, semichord_ref=semichord,
        # per mode, in the file's order (sorted eigenvalues would mislabel the modes of a KHH
        # that is not in ascending order: lowest_modes would keep the wrong ones)
        natural_frequencies_hz=fn, method="nastran",
        thickness=False, wing_hash="", code_version=__version__,
        description=description or f"imported from {path.name}",
        metadata={"regime": regime, "source": str(path.name), "deck_units": units,
                  "aero_matrix": aero_matrix, "block_order": order, "k_interpolation": k_interpolation,
                  "generalized_coordinate": "dimensionless (Nastran): M kg·m², K N·m, Q m³"})
