"""Building (or reusing) a Q table for a wing file, without ROS — used by the precompute
node and the demo. All numerics are solver_core's (:func:`build_qtable`).

A table on disk is reused when it loads and validates and was made from the same wing
(content hash of the definition), with the same method, thickness flag, Mach list,
k list and number of modes; otherwise it is rebuilt and written atomically
(:func:`solver_core.tables.save_table`).

Where the table may be written (:func:`check_output`, the project's one output guard
:mod:`solver_core.output_paths` with the precompute's rule): a regular file or a new name,
never the wing file, in a directory that already exists or in missing directories that are
created only inside the working directory. A params file therefore cannot make the node
create directory trees elsewhere.
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional, Sequence

import numpy as np

from solver_core import defaults
from solver_core.aero.registry import DEFAULT_BEM_FORMULATION, DEFAULT_METHOD
from solver_core.output_paths import OutputPathError, check_output as check_output_path

__all__ = ["TableRequest", "build_or_reuse", "matches_request", "announcement", "check_output",
           "OutputPathError"]


@dataclass(frozen=True)
class TableRequest:
    """What to build: wing YAML, Mach and k lists, "bem" or "piston", thickness, modes."""

    wing: str
    machs: Sequence[float]
    ks: Sequence[float]
    method: str = DEFAULT_METHOD
    thickness: bool = True
    n_modes: int = defaults.N_MODES
    aero_mesh: Optional[tuple[int, int]] = None
    #: with method "bem": "direct" (the paper's closed-surface BEM) or "mean-plane"
    bem_formulation: str = DEFAULT_BEM_FORMULATION


def table_formulation(table) -> Optional[str]:
    """The BEM formulation a table was built with (None for piston and Nastran tables).

    Tables written before ``metadata["bem_formulation"]`` was recorded were built with the
    mean-plane method unless their ``aero_options`` asked for "direct"."""
    if table.method != "bem":
        return None
    meta = table.metadata
    return meta.get("bem_formulation") or meta.get("aero_options", {}).get("formulation",
                                                                             "mean-plane")


def _matches(table, request: TableRequest, wing_hash: str) -> Optional[str]:
    """None if ``table`` answers ``request``; else what differs."""
    checks = [
        ("wing hash", table.wing_hash, wing_hash),
        ("method", table.method, request.method),
        ("thickness", bool(table.thickness), bool(request.thickness)),
        ("modes", table.n_modes, int(request.n_modes)),
    ]
    if request.method == "bem":
        checks.append(("BEM formulation", table_formulation(table), request.bem_formulation))
    for name, have, want in checks:
        if have != want:
            return f"{name} {have!r} != {want!r}"
    for name, have, want in (("mach", table.mach, request.machs),
                             ("k", table.reduced_frequency, request.ks)):
        want = np.asarray(want, dtype=float)
        if have.shape != want.shape or not np.allclose(have, want, rtol=0, atol=1e-12):
            return f"{name} list {have.tolist()} != {want.tolist()}"
    mesh = table.metadata.get("aero_options", {})
    if request.aero_mesh is not None and (mesh.get("n_chord"), mesh.get("n_span")) != tuple(request.aero_mesh):
        return f"aero mesh {mesh} != {request.aero_mesh}"
    return None


def matches_request(path: str | os.PathLike, request: TableRequest):
    """The table at ``path`` if it loads, validates and answers ``request``; else None."""
    from solver_core.errors import FlutterCoreError
    from solver_core.tables import load_table
    from solver_core.wing import load_wing

    try:
        table = load_table(path)
        return table if _matches(table, request, load_wing(request.wing).content_hash) is None else None
    except (FlutterCoreError, OSError):
        return None


def check_output(output: str | os.PathLike, *, workdir: str | os.PathLike | None = None,
                 inputs: Sequence[str | os.PathLike] = ()) -> Path:
    """The table path ``output`` (absolute, the directory part resolved) if the precompute
    may write it: :func:`solver_core.output_paths.check_output` with the precompute's rule
    for missing directories — they are created only inside ``workdir`` (default: the
    working directory) — and ``~`` expanded. ``inputs`` (the wing file) are never replaced.
    Raises :class:`OutputPathError` "precompute: output = '…': <reason>"."""
    return check_output_path(output, label="precompute: output", inputs=inputs,
                             create_within=workdir if workdir is not None else os.getcwd(),
                             expand_user=True)


def build_or_reuse(request: TableRequest, output: str | os.PathLike, *, reuse: bool = True,
                   progress: Optional[Callable[[int, int, float, float, float], None]] = None,
                   log: Callable[[str], None] = lambda s: None,
                   workers: Optional[int] = None, scheduler: Optional[str] = None):
    """(QTable, path, reused) for ``request`` at ``output``.

    ``progress(done, total, mach, k, elapsed_s)`` is called after each (M, k) point of a
    serial build, after each Mach row (all its k at once) of a sweep. ``workers`` (a local
    Dask cluster of that many processes) or ``scheduler`` (an existing cluster's address)
    run the Mach rows on Dask (:mod:`solver_core.coupling.table_sweep`; the same table).
    Raises solver_core errors (InputError subclasses) for a bad wing, grid or cluster and,
    before anything is built or created, for an ``output`` outside the allowed places
    (:func:`check_output`).
    """
    from solver_core.coupling.table_builder import check_grid, plan_qtable
    from solver_core.coupling.table_sweep import check_cluster_options
    from solver_core.errors import InputError
    from solver_core.tables import TableError, load_table, save_table
    from solver_core.wing import load_wing

    if int(request.n_modes) < 1:
        raise InputError(f"precompute: n_modes = {request.n_modes}: must be >= 1")
    check_grid("mach", request.machs, minimum=1.0, strict_min=True, min_count=1)
    check_grid("reduced_frequency", request.ks, minimum=0.0, strict_min=False, min_count=2)
    check_cluster_options(workers, scheduler or None, prefix="precompute: ")
    output = check_output(output, inputs=[request.wing])
    wing = load_wing(request.wing)
    if reuse and output.is_file():
        try:
            existing = load_table(output)
            why = _matches(existing, request, wing.content_hash)
        except TableError as exc:
            why = f"unreadable ({exc})"
        if why is None:
            log(f"reusing {output} (hash {existing.content_hash[:12]})")
            return existing, output, True
        log(f"rebuilding {output}: {why}")
    from solver_core.structure.wing_model import wing_modes

    start = time.perf_counter()
    modal = wing_modes(wing, int(request.n_modes))
    options: dict = {}
    if request.method == "bem":
        options["formulation"] = request.bem_formulation
    if request.aero_mesh is not None:
        options |= {"n_chord": int(request.aero_mesh[0]), "n_span": int(request.aero_mesh[1])}
    plan = plan_qtable(wing, modal, request.machs, request.ks, method=request.method,
                       thickness=request.thickness, n_modes=int(request.n_modes),
                       aero_options=options, label=Path(request.wing).name,
                       threads=1 if workers else None,
                       description=f"flutter_ros precompute {Path(request.wing).name}")
    from solver_core.coupling.table_sweep import table_rows

    n_k = plan.reduced_frequency.size

    def row_done(done, total, label, mach, elapsed):
        if progress is not None:
            progress(done * n_k, total * n_k, mach, float(plan.reduced_frequency[-1]), elapsed)

    rows = table_rows([plan], workers=workers, scheduler=scheduler or None, start=start,
                      point_progress=progress, row_progress=row_done,
                      announce=lambda text: log(f"sweeping {text}"))[0]
    table = plan.table(rows)
    output.parent.mkdir(parents=True, exist_ok=True)
    path = save_table(table, output)
    log(f"built {path} in {time.perf_counter() - start:.1f} s (hash {table.content_hash[:12]})")
    return table, path, False


def announcement(table, path: str | os.PathLike) -> dict:
    """The /flutter/table notice: path, content hash, Mach range, modes, method, thickness."""
    return {"path": str(Path(path).resolve()), "content_hash": table.content_hash,
            "mach_range": [float(table.mach[0]), float(table.mach[-1])],
            "modes": int(table.n_modes), "method": table.method,
            "thickness": bool(table.thickness), "wing_hash": table.wing_hash}
