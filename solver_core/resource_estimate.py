"""Memory and time a model will need, estimated from its mesh and checked before allocating.

Each estimate is a fit of peak memory (the growth of the process's peak virtual size, which
is what an address-space limit counts and what the allocations ask for, whether or not
every page is later touched) and wall time, measured on this project's machines (2 cores)
by ``bench/bench_resources.py`` on the HA145 wing, with about 10 % added to the largest
measured ratio. N is the number of mesh nodes, (n_chord + 1)(n_span + 1) for a planform
grid (an upper bound: a pointed tip merges nodes):

=====================  ==========================  ==============================  =========
model                  memory (bytes)              measured (peak growth / N)      time (s)
=====================  ==========================  ==============================  =========
plate structure        1.0e5 · N                   87-92 kB/node, 117-6305 nodes    1e-3·N
direct BEM operator    320 · N²                    293-295 B/N², 475-4941 nodes     2.2e-5·N²
mean-plane BEM         110 · N²  (thickness drag)  103 B/N² (1271); operator 41     2.5e-6·N²
piston theory          3.3e3 · N                   2.3-3.1 kB/node, to 160801       1.7e-5·N
plate spline           42·n_s² + 48·n_s·n_a        41-44 B/n_s², 425-6305 nodes     1e-10·n_s³
=====================  ==========================  ==============================  =========

(BEM: at Mach 2, one (M, k) operator; the direct BEM's dense matrices are of the closed
surface's 2N nodes. Check of the fit well beyond the meshes it came from: ``steady`` on the
HA145 wing with a 60 × 80 direct-BEM mesh, N = 4941, estimated 7.27 GiB, peaked at 6.91 GiB
resident and took 534 s on 2 busy cores, hence the time constant of twice the bench's.) Before allocating, :func:`require` compares an estimate with the
memory this process may still use (:func:`available_memory`): the machine's
``MemAvailable`` (/proc/meminfo), or the environment variable
``FLUTTER_CORE_MEMORY_LIMIT`` (bytes, or with a suffix k, M, G, T, KiB, MiB, GiB, TiB) as a
budget for the whole process, and never more than the address-space limit (``ulimit -v``)
leaves. Above it: one :class:`ResourceLimitError` line giving the estimate, the memory
available, where that figure comes from, and the largest mesh of the same proportions that
fits.
"""
from __future__ import annotations

import math
import os
import re
import resource
from dataclasses import dataclass
from typing import Callable

from solver_core.errors import InputError
from solver_core.input_file import describe_size

__all__ = ["Estimate", "ResourceLimitError", "ENV_VAR", "available_memory", "require",
           "grid_nodes", "structure_estimate", "direct_bem_estimate",
           "mean_plane_bem_estimate", "piston_estimate", "spline_estimate",
           "check_structure", "check_grid_model", "largest_fitting_mesh"]

ENV_VAR = "FLUTTER_CORE_MEMORY_LIMIT"

STRUCTURE_BYTES_PER_NODE = 1.0e5
STRUCTURE_SECONDS_PER_NODE = 1.0e-3
DIRECT_BEM_BYTES_PER_NODE2 = 320.0
DIRECT_BEM_SECONDS_PER_NODE2 = 2.2e-5
MEAN_PLANE_BYTES_PER_NODE2 = 110.0
MEAN_PLANE_SECONDS_PER_NODE2 = 2.5e-6
PISTON_BYTES_PER_NODE = 3.3e3
PISTON_SECONDS_PER_NODE = 1.7e-5
SPLINE_BYTES_PER_NODE2 = 42.0
SPLINE_BYTES_PER_PAIR = 48.0
SPLINE_SECONDS_PER_NODE3 = 1.0e-10


class ResourceLimitError(InputError):
    """A model would need more memory than this process may use; nothing was allocated."""


@dataclass(frozen=True)
class Estimate:
    """Peak memory ``bytes`` and wall time ``seconds`` of building ``what``."""

    what: str
    bytes: float
    seconds: float


def grid_nodes(n_chord: int, n_span: int) -> int:
    """Nodes of a planform grid of n_chord × n_span divisions: (n_chord+1)(n_span+1)."""
    return (int(n_chord) + 1) * (int(n_span) + 1)


def structure_estimate(n_nodes: int) -> Estimate:
    """Plate model assembly and eigen-solve of ``n_nodes`` nodes (module table)."""
    return Estimate(f"the plate model of {n_nodes} nodes", STRUCTURE_BYTES_PER_NODE * n_nodes,
                    STRUCTURE_SECONDS_PER_NODE * n_nodes)


def direct_bem_estimate(n_nodes: int) -> Estimate:
    """One (Mach, k) operator of the direct BEM on a planform mesh of ``n_nodes`` nodes."""
    n2 = float(n_nodes) ** 2
    return Estimate(f"the direct BEM on {n_nodes} planform nodes",
                    DIRECT_BEM_BYTES_PER_NODE2 * n2, DIRECT_BEM_SECONDS_PER_NODE2 * n2)


def mean_plane_bem_estimate(n_nodes: int) -> Estimate:
    """The mean-plane BEM's largest step (thickness drag; an operator needs less)."""
    n2 = float(n_nodes) ** 2
    return Estimate(f"the mean-plane BEM on {n_nodes} planform nodes",
                    MEAN_PLANE_BYTES_PER_NODE2 * n2, MEAN_PLANE_SECONDS_PER_NODE2 * n2)


def piston_estimate(n_nodes: int) -> Estimate:
    """Piston theory's sparse matrices on ``n_nodes`` planform nodes."""
    return Estimate(f"piston theory on {n_nodes} planform nodes", PISTON_BYTES_PER_NODE * n_nodes,
                    PISTON_SECONDS_PER_NODE * n_nodes)


def spline_estimate(n_structure: int, n_aero: int) -> Estimate:
    """The infinite plate spline through ``n_structure`` nodes to ``n_aero`` points (dense)."""
    return Estimate(f"the plate spline of {n_structure} structural nodes to {n_aero} points",
                    SPLINE_BYTES_PER_NODE2 * float(n_structure) ** 2
                    + SPLINE_BYTES_PER_PAIR * float(n_structure) * n_aero,
                    SPLINE_SECONDS_PER_NODE3 * float(n_structure) ** 3)


_SUFFIX = {"": 1, "b": 1, "k": 1e3, "m": 1e6, "g": 1e9, "t": 1e12,
           "kib": 2**10, "mib": 2**20, "gib": 2**30, "tib": 2**40}


def _parse_limit(text: str) -> float:
    match = re.fullmatch(r"\s*([0-9]+(?:\.[0-9]*)?(?:[eE][-+]?[0-9]+)?)\s*([A-Za-z]*)\s*", text)
    suffix = match.group(2).lower() if match else None
    if match is None or suffix not in _SUFFIX or not math.isfinite(float(match.group(1))) \
            or float(match.group(1)) <= 0:
        raise InputError(f"environment variable {ENV_VAR} = {text!r}: must be a memory size > 0 "
                         "in bytes, or with a suffix k, M, G, T, KiB, MiB, GiB, TiB (e.g. 8GiB)")
    return float(match.group(1)) * _SUFFIX[suffix]


def _status_kib(key: str) -> float | None:
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith(key + ":"):
                    return float(line.split()[1]) * 1024.0
    except OSError:
        return None
    return None


def _mem_available() -> float | None:
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except OSError:
        return None
    return None


def available_memory() -> tuple[float, str]:
    """(bytes this process may still allocate, where that figure comes from).

    ``FLUTTER_CORE_MEMORY_LIMIT`` set: that budget less the process's resident size; else
    ``MemAvailable`` of /proc/meminfo. Either way no more than the address-space limit
    (RLIMIT_AS, ``ulimit -v``) less the process's virtual size. Unknown: infinity."""
    candidates: list[tuple[float, str]] = []
    env = os.environ.get(ENV_VAR)
    if env is not None and env.strip():
        used = _status_kib("VmRSS") or 0.0
        candidates.append((_parse_limit(env) - used, f"{ENV_VAR}={env.strip()} less the "
                                                     f"{describe_size(used)} in use"))
    else:
        free = _mem_available()
        if free is not None:
            candidates.append((free, f"MemAvailable in /proc/meminfo; set {ENV_VAR} to change"))
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    if soft != resource.RLIM_INFINITY:
        size = _status_kib("VmSize") or 0.0
        candidates.append((soft - size, f"the address-space limit (ulimit -v) "
                                        f"{describe_size(soft)} less the {describe_size(size)} mapped"))
    if not candidates:
        return math.inf, "no limit known"
    free, how = min(candidates)
    return max(free, 0.0), how


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.2g} s"
    if seconds < 7200:
        return f"{seconds / 60:.2g} min"
    if seconds < 2 * 86400:
        return f"{seconds / 3600:.2g} h"
    return f"{seconds / 86400:.2g} days"


def largest_fitting_mesh(n_chord: int, n_span: int, nodes_of: Callable[[int, int], Estimate],
                         budget: float) -> tuple[int, int] | None:
    """The largest (n_chord·s, n_span·s), 0 < s <= 1 (each at least 1), whose estimate
    ``nodes_of(nc, ns).bytes`` fits ``budget``; None when even 1 × 1 does not."""
    def fits(scale: float) -> tuple[int, int] | None:
        nc, ns = max(1, int(n_chord * scale)), max(1, int(n_span * scale))
        return (nc, ns) if nodes_of(nc, ns).bytes <= budget else None

    if fits(0.0) is None:
        return None
    low, high = 0.0, 1.0
    for _ in range(40):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if fits(mid) else (low, mid)
    return fits(low)


def require(estimate: Estimate, *, source: str = "", mesh: tuple[int, int] | None = None,
            mesh_name: str = "mesh", estimate_of: Callable[[int, int], Estimate] | None = None
            ) -> None:
    """Raise :class:`ResourceLimitError` when ``estimate`` exceeds :func:`available_memory`.

    ``mesh`` (n_chord, n_span) and ``estimate_of`` (the estimate as a function of the
    mesh) let the message name the largest mesh of the same proportions that fits."""
    free, how = available_memory()
    if estimate.bytes <= free:
        return
    prefix = f"{source}: " if source else ""
    where = f"{mesh_name} {mesh[0]} x {mesh[1]}: " if mesh else ""
    text = (f"{prefix}{where}{estimate.what} needs about {describe_size(estimate.bytes)} of "
            f"memory (and ~{_duration(estimate.seconds)}), more than the "
            f"{describe_size(free)} available ({how})")
    if mesh is not None and estimate_of is not None:
        best = largest_fitting_mesh(mesh[0], mesh[1], estimate_of, free)
        text += ("; no mesh fits" if best is None else
                 f"; the largest {mesh_name} of these proportions that fits is "
                 f"{best[0]} x {best[1]}")
    raise ResourceLimitError(text)


def check_structure(n_chord: int, n_span: int, *, source: str = "") -> None:
    """:func:`require` for the plate model of a wing's n_chord × n_span structural mesh."""
    def of(nc: int, ns: int) -> Estimate:
        return structure_estimate(grid_nodes(nc, ns))
    require(of(n_chord, n_span), source=source, mesh=(n_chord, n_span),
            mesh_name="structural mesh", estimate_of=of)


_GRID_MODELS = {"direct": direct_bem_estimate, "mean-plane": mean_plane_bem_estimate,
                "piston": piston_estimate}


def check_grid_model(model: str, n_chord: int, n_span: int, *, source: str = "") -> None:
    """:func:`require` for an aerodynamic ``model`` ("direct", "mean-plane", "piston") on
    an n_chord × n_span aerodynamic mesh."""
    estimate = _GRID_MODELS[model]

    def of(nc: int, ns: int) -> Estimate:
        return estimate(grid_nodes(nc, ns))
    require(of(n_chord, n_span), source=source, mesh=(n_chord, n_span),
            mesh_name="aerodynamic mesh", estimate_of=of)
