"""Import of Nastran modal matrices (OUTPUT4) into a Q table, through pyNastran's reader.

Nastran writes, for h-set (modal) coordinates: KHH stiffness, MHH mass, BHH viscous damping
(when present) and QHH/QHHL, the generalized aerodynamic forces per unit dynamic pressure
(force = q·QHH·u_h, the convention of docs/NOTATION.md; Nastran's p-k equation
[M p² + (B − ρc̄V Q^I/(4k)) p + (K − q Q^R)] u = 0 with c̄ = 2b is the one of docs/FLUTTER.md),
for the (Mach, k) pairs of the MKAERO entries: one n×n block per pair, side by side
(n rows, n·n_pairs columns). The k list, Mach list and reference chord live in the deck, not
in the OP4 file, so they are arguments here (docs/QTABLE_FORMAT.md, "Nastran import").

Units: Nastran's generalized coordinate is dimensionless (the modes carry the length), so
K and M carry energy units (force·length per unit coordinate²) and QHH length³. Converted to
SI: K, M, B × F·L (F, L = SI size of the deck's force and length units), Q × L³.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from solver_core import __version__
from solver_core.tables.qtable import QTable, TableError, in_vacuo_frequencies_hz
from solver_core.units import FOOT, INCH, LBF, MILLIMETRE

__all__ = ["import_op4", "UNIT_SYSTEMS"]

#: Deck unit systems: (SI size of the force unit in N, of the length unit in m).
UNIT_SYSTEMS = {"lbf-in-s": (LBF, INCH), "lbf-ft-s": (LBF, FOOT), "N-m-s": (1.0, 1.0),
                "N-mm-s": (1.0, MILLIMETRE)}


def _read(path: Path) -> dict[str, np.ndarray]:
    if not path.is_file():
        raise TableError(f"OUTPUT4 file {path}: does not exist")
    try:
        from pyNastran.op4.op4 import read_op4
        raw = read_op4(str(path))
    except Exception as exc:  # pyNastran raises many types for a malformed file
        raise TableError(f"OUTPUT4 file {path}: cannot be read as OUTPUT4 ({type(exc).__name__}: {exc})") from None
    out = {}
    for name, matrix in raw.items():
        data = getattr(matrix, "data", matrix)
        if isinstance(data, tuple):   # older pyNastran: (form, array)
            data = data[1]
        if hasattr(data, "toarray"):
            data = data.toarray()
        out[name.strip().upper()] = np.asarray(data)
    return out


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
        raise TableError(f"import-nastran: k_interpolation = {k_interpolation!r}: must be 'linear' or 'cubic'")
    path = Path(path)
    if units not in UNIT_SYSTEMS:
        raise TableError(f"import-nastran: units = {units!r}: must be one of {sorted(UNIT_SYSTEMS)}")
    force, length = UNIT_SYSTEMS[units]
    if (reference_chord is None) == (semichord is None):
        raise TableError("import-nastran: give exactly one of reference_chord (REFC) and semichord")
    b = 0.5 * float(reference_chord) if semichord is None else float(semichord)
    if not (np.isfinite(b) and b > 0):
        raise TableError(f"import-nastran: reference chord = {2 * b}: must be a length > 0")
    ks = np.asarray(reduced_frequencies, dtype=float).ravel()
    machs = np.atleast_1d(np.asarray(mach, dtype=float))
    if order not in ("mach-major", "k-major"):
        raise TableError(f"import-nastran: order = {order!r}: must be 'mach-major' or 'k-major'")
    mats = _read(path)
    for name in ("KHH", "MHH"):
        if name not in mats:
            raise TableError(f"OUTPUT4 file {path}: no {name} matrix (found {sorted(mats)})")
    names = [qhh_name.upper()] if qhh_name else ["QHHL", "QHH"]
    found = [nm for nm in names if nm in mats]
    if not found:
        raise TableError(f"OUTPUT4 file {path}: no {' or '.join(names)} matrix (found {sorted(mats)})")
    qhh = np.asarray(mats[found[0]], dtype=complex)
    K, M = np.asarray(mats["KHH"], float), np.asarray(mats["MHH"], float)
    n = K.shape[0]
    if K.shape != (n, n) or M.shape != (n, n):
        raise TableError(f"OUTPUT4 file {path}: KHH {K.shape} and MHH {M.shape} must be square and equal")
    n_pairs = machs.size * ks.size
    if qhh.shape != (n, n * n_pairs):
        raise TableError(f"OUTPUT4 file {path}: {found[0]} shape {qhh.shape}: expected ({n}, {n * n_pairs}) "
                         f"for {n} modes × {machs.size} Mach × {ks.size} k (check --k and --mach)")
    blocks = qhh.reshape(n, n_pairs, n).transpose(1, 0, 2)     # (pair, i, j)
    if order == "mach-major":
        Q = blocks.reshape(machs.size, ks.size, n, n)
    else:
        Q = blocks.reshape(ks.size, machs.size, n, n).transpose(1, 0, 2, 3)
    B = np.asarray(mats["BHH"], float) if "BHH" in mats else np.zeros((n, n))
    energy = force * length
    K_si, M_si, B_si, Q_si = K * energy, M * energy, B * energy, Q * length**3
    try:
        np.linalg.cholesky(0.5 * (M_si + M_si.T))
    except np.linalg.LinAlgError:
        raise TableError(f"OUTPUT4 file {path}: MHH is not positive definite") from None
    if regime is None:
        regime = "subsonic" if np.all(machs < 1) else "supersonic" if np.all(machs > 1) else "mixed"
    return QTable(
        mach=machs, reduced_frequency=ks, Q=Q_si, modal_mass=M_si, modal_stiffness=K_si,
        modal_damping=B_si, semichord_ref=b * length,
        # per mode, in the file's order (sorted eigenvalues would mislabel the modes of a KHH
        # that is not in ascending order: lowest_modes would keep the wrong ones)
        natural_frequencies_hz=in_vacuo_frequencies_hz(M_si, K_si), method="nastran",
        thickness=False, wing_hash="", code_version=__version__,
        description=description or f"imported from {path.name}",
        metadata={"regime": regime, "source": str(path.name), "deck_units": units,
                  "aero_matrix": found[0], "block_order": order, "k_interpolation": k_interpolation,
                  "generalized_coordinate": "dimensionless (Nastran): M kg·m², K N·m, Q m³"})
