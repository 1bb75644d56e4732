"""What the two BEM models (mean-plane and direct) share around their solves: a small LRU
cache of assembled operators, and the planform force matrices of eq. 27 with the eq. 23
thickness factor, cached per Mach number."""
from __future__ import annotations

from collections import OrderedDict
from typing import Callable, Hashable

from solver_core.aero.bem.pressure import force_matrices
from solver_core.aero.thickness import wing_pressure_factor

__all__ = ["LruCache", "PlanformForces", "grid_model_check"]


def grid_model_check(model: str, wing, mesh) -> Callable[[], None]:
    """A call that raises :class:`solver_core.resource_estimate.ResourceLimitError` when the
    memory of ``model`` ("direct", "mean-plane") on ``mesh`` (its planform grid) exceeds
    what this process may still use, naming the largest mesh of these proportions that
    fits (:mod:`solver_core.resource_estimate`)."""
    from solver_core.resource_estimate import check_grid_model

    n_span, n_chord = (int(n) - 1 for n in mesh.grid_x.shape)
    source = getattr(wing, "source_path", "")
    return lambda: check_grid_model(model, n_chord, n_span, source=source)


class LruCache:
    """At most ``size`` values by key; :meth:`get` builds a missing one and drops the least
    recently used beyond ``size`` (an assembled BEM operator is tens of MB at 2000 elements)."""

    def __init__(self, size: int) -> None:
        self.size = int(size)
        self._items: OrderedDict = OrderedDict()

    def get(self, key: Hashable, build: Callable[[], object]):
        value = self._items.get(key)
        if value is None:
            value = build()
            self._items[key] = value
            while len(self._items) > self.size:
                self._items.popitem(last=False)
        else:
            self._items.move_to_end(key)
        return value

    def __len__(self) -> int:
        return len(self._items)

    def make_room(self, check: Callable[[], None]) -> None:
        """Run ``check`` (a resource check that raises when the next value would not fit in
        memory); when it fails and values are held, drop them all and check again, so a
        long table build degrades to rebuilding operators instead of failing."""
        from solver_core.resource_estimate import ResourceLimitError

        try:
            check()
        except ResourceLimitError:
            if not self._items:
                raise
            self._items.clear()
            import gc
            gc.collect()
            check()


class PlanformForces:
    """Mixin: eq. 23 factor and eq. 27 force matrices on the planform mesh ``force_mesh``.

    Needs ``wing``, ``thickness``, ``gamma`` and ``force_mesh`` on the model."""

    def pressure_factor(self, mach: float):
        """Callable F(x, y) of eq. 23 (normal Mach number), or None without thickness."""
        if not self.thickness:
            return None
        return wing_pressure_factor(self.wing, mach, gamma=self.gamma)

    def force_matrices(self, mach: float):
        """(C, D) of eq. 27 on ``force_mesh`` (with the eq. 23 factor at ``mach``), cached."""
        forces = self.__dict__.setdefault("_forces", {})
        key = round(float(mach), 12) if self.thickness else None
        if key not in forces:
            forces[key] = force_matrices(self.force_mesh, self.pressure_factor(mach))
        return forces[key]
