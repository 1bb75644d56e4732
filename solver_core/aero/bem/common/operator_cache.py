"""What the two BEM models (mean-plane and direct) share around their operators: a small LRU
cache of assembled operators, and the memory check that runs before one is assembled."""
from __future__ import annotations

from collections import OrderedDict
from typing import Callable, Hashable

__all__ = ["LruCache", "grid_model_check"]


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
