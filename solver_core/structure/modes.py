"""Natural modes of a :class:`PlateModel`: (K − ω² M) φ = 0 on the free DOF.

Steps: assemble (pyfe3d), drop constrained DOF, optionally keep only the transverse
DOF (w, r_x, r_y) of a flat plate, optionally Guyan-reduce to the model's analysis
set, solve the symmetric generalized eigenproblem (sparse shift-invert
``scipy.sparse.linalg.eigsh``; dense ``scipy.linalg.eigh`` for small reduced sets),
recover all DOF, mass-normalise.

Why transverse-only by default for flat plates: for a flat plate of symmetric
section (no offset, isotropic) bending (w, r_x, r_y) and membrane (u, v, r_z) are
exactly uncoupled, membrane modes carry no w and hence no aerodynamic force in
linearized theory; leaving them out keeps the modal basis to the modes that matter
(this is also what Nastran's ASET of component 3 does in the HA145 decks).
"""
from __future__ import annotations

import numpy as np
import scipy.linalg
from scipy.sparse import csc_matrix
from scipy.sparse.linalg import eigsh, splu

from solver_core.errors import ConvergenceError
from solver_core.resource_estimate import require, structure_estimate
from solver_core.structure.assembly import assemble
from solver_core.structure.errors import StructureInputError
from solver_core.structure.modal import ModalModel
from solver_core.structure.plate_model import DOF_PER_NODE, PlateModel

__all__ = ["solve_modes", "guyan_reduce", "below_zero_energy", "check_supported_modes", "DENSE_LIMIT",
           "ZERO_ENERGY_RATIO"]

#: Problems with at most this many DOF are solved densely (exact, no iteration).
DENSE_LIMIT = 400
#: Shift of the shift-invert Lanczos iteration, rad²/s²: slightly below zero so the
#: factorisation of K − σM exists even with rigid-body modes.
_SHIFT = -1.0
_BACKWARD_ERROR_TOLERANCE = 1e-10
#: ω² / (‖K‖_F/‖M‖_F) at or below which a mode is a zero-energy motion (a rigid-body mode or
#: a mechanism), not a vibration. Measured: a mechanism's computed ω² is 1e-17..3e-16 of the
#: ratio (round-off); the first bending mode of the HA145 plate is 8e-8 of it on an 8 x 8
#: mesh and falls as 1/n² with n divisions (2.7e-10 at 128 x 128), so 5e-12 at the
#: 1000 x 1000 a wing file allows: two decades above this bound, three below it.
ZERO_ENERGY_RATIO = 1e-13
_TRANSVERSE = (2, 3, 4)


def guyan_reduce(stiffness: csc_matrix, mass: csc_matrix, kept: np.ndarray):
    """Static (Guyan) condensation onto the DOF ``kept`` (bool, (n,)).

    With o the omitted DOF, T = [I; −K_oo⁻¹ K_oa] (rows ordered as the original DOF),
    K_r = Tᵀ K T, M_r = Tᵀ M T (dense, (n_a, n_a)). Returns (K_r, M_r, T (n, n_a)).
    """
    kept = np.asarray(kept, dtype=bool)
    a, o = np.flatnonzero(kept), np.flatnonzero(~kept)
    transform = np.zeros((kept.size, a.size))
    transform[a, np.arange(a.size)] = 1.0
    if o.size:
        k_oo = stiffness[o][:, o].tocsc()
        k_oa = stiffness[o][:, a].toarray()
        transform[o] = -splu(k_oo).solve(k_oa)
    k_red = transform.T @ (stiffness @ transform)
    m_red = transform.T @ (mass @ transform)
    return 0.5 * (k_red + k_red.T), 0.5 * (m_red + m_red.T), transform


def _frobenius(matrix) -> float:
    data = matrix.data if hasattr(matrix, "data") and hasattr(matrix, "nnz") else np.ravel(matrix)
    return float(np.sqrt(np.sum(np.abs(data) ** 2)))


def _connected_dof(model: PlateModel) -> np.ndarray:
    """(n_nodes·6,) bool: DOF of nodes that belong to an element or carry a mass.

    Unconnected grids are left out like Nastran's AUTOSPC does with singular DOF."""
    used = np.zeros(model.n_nodes, dtype=bool)
    used[model.elements[model.elements >= 0]] = True
    for point in model.point_masses:
        used[point.node] = True
    return np.repeat(used, DOF_PER_NODE)


def solve_modes(model: PlateModel, n_modes: int = 6, *, guyan: bool = True,
                include_membrane: bool | None = None, quad_shear: str = "mitc4") -> ModalModel:
    """The ``n_modes`` lowest natural modes of ``model``, mass-normalised.

    ``guyan``: honour the model's analysis set (Nastran ASET) by static condensation;
    with False the full free set is solved. ``include_membrane``: None solves only
    the transverse DOF when the plate is flat (module docstring), True keeps all six.
    ``quad_shear``: transverse shear of quadrilaterals, see :func:`.assembly.assemble`.
    Raises StructureInputError for n_modes out of range, ConvergenceError when an
    eigenpair's normwise backward error exceeds 1e-10.
    """
    if not isinstance(n_modes, (int, np.integer)) or n_modes < 1:
        raise StructureInputError(f"n_modes = {n_modes!r}: must be an integer >= 1")
    # a deck (or a model built in code) is checked here; a wing already at build_plate_model
    require(structure_estimate(model.n_nodes), source=model.source.split(" (")[0])
    stiffness, mass = assemble(model, quad_shear=quad_shear)
    n_dof = stiffness.shape[0]
    active = ~model.constrained.ravel() & _connected_dof(model)
    if include_membrane is None:
        include_membrane = not model.is_flat()
    if not include_membrane:
        transverse = np.zeros((model.n_nodes, DOF_PER_NODE), dtype=bool)
        transverse[:, list(_TRANSVERSE)] = True
        active &= transverse.ravel()
    active_idx = np.flatnonzero(active)
    k_act = stiffness[active_idx][:, active_idx].tocsc()
    m_act = mass[active_idx][:, active_idx].tocsc()

    if guyan and model.analysis_set is not None:
        kept = model.analysis_set.ravel()[active_idx]
        if not kept.any():
            raise StructureInputError("analysis set (ASET): no free degree of freedom is in it")
        k_solve, m_solve, transform = guyan_reduce(k_act, m_act, kept)
    else:
        k_solve, m_solve, transform = k_act, m_act, None
    n_solve = k_solve.shape[0]
    if n_modes >= n_solve:
        raise StructureInputError(f"n_modes = {n_modes}: the model has only {n_solve} "
                                  "degrees of freedom in the eigenproblem")

    if n_solve <= DENSE_LIMIT:
        k_dense = k_solve.toarray() if hasattr(k_solve, "toarray") else k_solve
        m_dense = m_solve.toarray() if hasattr(m_solve, "toarray") else m_solve
        # M may be singular (no drilling inertia, lumped mass), K + |σ|M is positive
        # definite: solve M φ = μ (K − σM) φ, μ = 1/(ω² − σ), largest μ first.
        try:
            mu, vectors = scipy.linalg.eigh(m_dense, k_dense - _SHIFT * m_dense,
                                            subset_by_index=[n_solve - n_modes, n_solve - 1])
        except np.linalg.LinAlgError:
            # K + |σ|M not positive definite: no stiffness and no mass in some direction (a
            # plate of round-off thickness, a DOF no element reaches): no modes to be had
            raise StructureInputError(
                f"{model.source or 'plate model'}: the stiffness and mass matrices have no "
                "positive definite combination: the model is degenerate (elements without "
                "thickness, unconnected degrees of freedom)") from None
        omega2 = 1.0 / mu + _SHIFT
    else:
        # Equilibrate with D = diag(K)^-1/2: same eigenvalues, better-conditioned
        # factorisation (translations and rotations differ by ~1/t² in scale).
        scale = 1.0 / np.sqrt(np.abs(k_solve.diagonal()) + np.finfo(float).tiny)
        d = csc_matrix((scale, (np.arange(n_solve), np.arange(n_solve))))
        # a fixed start vector: ARPACK's default is random, which made two builds of the same
        # table differ at 1e-9 and so changed its content hash (its identity) every time
        start = np.random.default_rng(20261213).standard_normal(n_solve)
        omega2, vectors = eigsh(d @ k_solve @ d, k=n_modes, M=d @ m_solve @ d,
                                sigma=_SHIFT, which="LM", v0=start)
        vectors = scale[:, None] * vectors
    order = np.argsort(omega2)
    omega2, vectors = omega2[order], vectors[:, order]

    # normwise backward error ‖Kφ − ω²Mφ‖ / ((‖K‖ + |ω²|‖M‖)‖φ‖): the relative
    # residual ‖r‖/‖Kφ‖ is not meaningful here because K mixes translations and
    # rotations whose scales differ by ~1/t².
    residual = k_solve @ vectors - (m_solve @ vectors) * omega2
    k_norm, m_norm = _frobenius(k_solve), _frobenius(m_solve)
    scale_r = (k_norm + np.abs(omega2) * m_norm) * np.linalg.norm(vectors, axis=0)
    worst = float((np.linalg.norm(residual, axis=0) / scale_r).max())
    if worst > _BACKWARD_ERROR_TOLERANCE:
        raise ConvergenceError(f"modes: eigenpair backward error {worst:.3g} > "
                               f"{_BACKWARD_ERROR_TOLERANCE:g}")

    vectors = vectors / np.sqrt(np.einsum("in,in->n", vectors, m_solve @ vectors))
    if transform is not None:
        vectors = transform @ vectors
    full = np.zeros((n_dof, n_modes))
    full[active_idx] = vectors
    deflection = full[2::DOF_PER_NODE]
    # sign convention: the largest |w| of each mode is positive
    peak = np.abs(deflection).argmax(axis=0)
    sign = np.sign(deflection[peak, np.arange(n_modes)])
    sign[sign == 0] = 1.0
    full *= sign
    omega2 = np.clip(omega2, 0.0, None)
    return ModalModel(
        frequencies_hz=np.sqrt(omega2) / (2.0 * np.pi),
        modal_mass=full.T @ (mass @ full),
        modal_stiffness=full.T @ (stiffness @ full),
        node_xyz=np.array(model.node_xyz, dtype=float),
        displacement=full[2::DOF_PER_NODE].copy(),
        slope_x=-full[4::DOF_PER_NODE].copy(),
        slope_y=full[3::DOF_PER_NODE].copy(),
        elements=np.array(model.elements),
        source=model.source,
        zero_energy_omega2=ZERO_ENERGY_RATIO * k_norm / m_norm if m_norm > 0.0 else None,
    )


def below_zero_energy(modal: ModalModel) -> np.ndarray:
    """(n_modes,) bool: ω² at or below ``modal.zero_energy_omega2``, what round-off leaves of
    zero in the model (all False for modes read from a file, whose bound is unknown)."""
    freq = np.asarray(modal.frequencies_hz, dtype=float)
    if modal.zero_energy_omega2 is None:
        return np.zeros(freq.shape, dtype=bool)
    return (2.0 * np.pi * freq) ** 2 <= modal.zero_energy_omega2


def check_supported_modes(modal: ModalModel, source: str) -> None:
    """Refuse zero-energy modes of a structure its supports hold (a deck with SPCs).

    A supported wing has no rigid-body mode. The eigensolver resolves ω² to about
    ε·‖K‖/‖M‖ absolute, so a mode at or below ``modal.zero_energy_omega2`` (450 times that)
    is zero as far as this model can tell: a motion no element resists (the fuzz campaign,
    run 5: a deck cut down to one root CTRIA3 that holds the rest by one shared GRID answered
    0 Hz with exit 0), or a part whose stiffness and mass are so far from the rest's that its
    frequency is lost in round-off (run 4: a GRID moved to x = 1024 in; its 0.004 Hz mode is
    below this model's 0.4 Hz zero, and the next mode's ω² and Rayleigh quotient differed by
    3.5e-4, as ε‖K‖/‖M‖ / ω² predicts). A free deck (no SPC) keeps its rigid-body modes.
    """
    zero = np.flatnonzero(below_zero_energy(modal))
    if zero.size:
        omega2 = (2.0 * np.pi * modal.frequencies_hz[zero[0]]) ** 2
        listed = ", ".join(f"{f:.6g}" for f in modal.frequencies_hz)
        raise StructureInputError(
            f"{source}: natural frequencies {listed} Hz: mode {zero[0] + 1} is no vibration "
            f"(omega^2 = {omega2:.3g} rad^2/s^2, at most {modal.zero_energy_omega2:.3g}, what round-off "
            "leaves of zero in this model) although the SPCs hold the deck: a motion that "
            "strains no element (a part attached by one GRID, a missing element, a triangle held "
            "at one corner only), or a part so much softer or heavier than the rest (a GRID far "
            "from the others) that its frequency is lost in round-off")

