"""One Mach row of a Q table: Q_hh(M, k_j) for every reduced frequency of one Mach number.

The unit of work of a table build, serial or on a Dask cluster (:mod:`.table_sweep`): a
:class:`MachRowJob` holds everything a row needs (the aerodynamic model with its mesh, the
modes at its force points, the k grid, b_ref) and is picklable, so a worker computes
exactly what the serial loop of :func:`~.table_builder.build_qtable` computes, bit for bit.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from solver_core.coupling.generalized_forces import (generalized_forces,
                                                     generalized_forces_at_frequencies)
from solver_core.coupling.shape_transfer import ModesAtPoints

__all__ = ["MachRowJob"]


@dataclass(frozen=True)
class MachRowJob:
    """The Q rows of one wing: ``row(mach)`` is Q_hh (n_k, n_modes, n_modes) complex, m² per
    unit modal coordinate² (:func:`~.generalized_forces.generalized_forces`, eqs. 26–32).

    ``label`` names the wing in messages (its file name); ``threads``: Numba threads of the
    direct BEM's assembly on the process that computes the row (None: that process's
    setting; the result does not depend on it)."""

    aero_model: object
    modes: ModesAtPoints
    reduced_frequencies: tuple
    semichord_ref: float
    label: str = ""
    threads: Optional[int] = None

    @property
    def batched(self) -> bool:
        """True when the model assembles all k of a Mach number in one pass (the direct
        BEM); others are called once per k."""
        return hasattr(self.aero_model, "forces_at_frequencies")

    def row(self, mach: float,
            after_k: Optional[Callable[[int, float], None]] = None) -> np.ndarray:
        """Q_hh at ``mach`` for every k; ``after_k(j, k_j)`` after each k is done (for a
        batched model, after the whole row).

        Computed with one BLAS thread, whatever the process's setting: OpenBLAS splits the
        system's block products and the generalized-force products differently with its
        thread count, and the bundled table's Q came out 2e-15 apart (relative) between the
        2-thread main process and a Dask worker (which starts with one), so no two ways of
        building a table would give the same content hash. The assembly's Numba threads
        (``threads``) do not change the result."""
        from threadpoolctl import threadpool_limits

        if self.threads is not None:
            import numba

            numba.set_num_threads(min(int(self.threads), numba.config.NUMBA_NUM_THREADS))
        with threadpool_limits(limits=1, user_api="blas"):
            return self._row(float(mach), after_k)

    def _row(self, mach, after_k):
        ks = self.reduced_frequencies
        if self.batched:
            q = generalized_forces_at_frequencies(self.aero_model, self.modes, float(mach),
                                                  np.asarray(ks, float), self.semichord_ref)
            if after_k is not None:
                for j, k in enumerate(ks):
                    after_k(j, float(k))
            return q
        rows = []
        for j, k in enumerate(ks):
            rows.append(generalized_forces(self.aero_model, self.modes, float(mach), float(k),
                                           self.semichord_ref))
            if after_k is not None:
                after_k(j, float(k))
        return np.stack(rows)
