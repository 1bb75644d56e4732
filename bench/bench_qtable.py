"""Q-table speed (issue 12): one assembly pass per Mach number against one per (M, k).

    .venv/bin/python bench/bench_qtable.py [--repeat N] [--skip-reference-table]

On the bundled wing (config/wings/ha145_aluminium.yaml, 10 modes, the precompute node's
15 reduced frequencies, its 18 × 24 aerodynamic mesh), every figure the median wall time of
``--repeat`` runs in this process, kernels compiled beforehand, with the machine's load
average printed beside it, and every ratio formed from figures of this same run:

1. one Mach number (1.3), aerodynamic part of a table (model built fresh each run, so
   nothing is cached: assembly, factorisation, solves, generalized forces): all 15 k
   against one k (k = 0.2), by the batched pass and by the reference path (one S per pass,
   ``reference_assembly=True``, which is what every table used before); also the batched
   15 k on one thread against the default thread count;
2. one (M, k) = (1.3, 0.2) at ~2,000 surface elements (24 × 41 mesh): assembly,
   factorisation and one solve, batched against reference;
3. growth (issue 12, part 3): the aerodynamic part against the number of k at one Mach
   number (1, 2, 4, 8, 15 of the table's largest k) and against the number of Mach numbers
   (1, 2, 4, all 15 k), one run each;
4. the bundled 11 × 15 table as the precompute node builds it (structure, spline, all
   Mach numbers; ``build_or_reuse`` with reuse off), batched, and by the reference path
   unless ``--skip-reference-table`` (it takes minutes);
5. (issue 12, part 2) the same table on a local Dask cluster of 2 worker processes (one
   thread each, cluster start and stop included) against the in-process batched build on
   the default threads, measured one after the other in this run; the two tables' content
   hashes are compared.

Targets (issue 12): 15 k ≤ 2 × one k; one (M, k) at 2,000 elements ≤ 1.5 s incl. the solve;
the 11 × 15 table ≤ 60 s on 2 cores (goal 30 s).
"""
from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

import numba
import numpy as np

from solver_core.aero.bem.direct import DirectBemAeroModel
from solver_core.coupling.generalized_forces import generalized_forces_at_frequencies
from solver_core.coupling.shape_transfer import modes_at_points
from solver_core.structure.wing_model import wing_modes
from solver_core.wing import load_wing
from timing import median_seconds

ROOT = Path(__file__).resolve().parents[1]
WING = ROOT / "config/wings/ha145_aluminium.yaml"
KS = (0.0, 0.002, 0.005, 0.01, 0.02, 0.03, 0.05, 0.08, 0.12, 0.2, 0.3, 0.45, 0.7, 1.0, 1.5)
MACH = 1.3
ONE_K = 0.2
BIG_MESH = (24, 41)


def load() -> str:
    return "load average " + " ".join(f"{x:.2f}" for x in os.getloadavg())


def one_mach(wing, modal, ks, repeat, machs=(MACH,), **options) -> float:
    """Median seconds of the aerodynamic part of the table rows of ``machs`` (one Mach
    number unless told otherwise)."""
    b = 0.5 * wing.reference_chord

    def run():
        model = DirectBemAeroModel(wing, **options)
        modes = modes_at_points(modal, model.points, n_modes=10)
        return [generalized_forces_at_frequencies(model, modes, m, ks, b) for m in machs]
    return median_seconds(run, repeat)[0]


def big_case(wing, repeat, **options) -> float:
    """Median seconds of one (M, k) at ~2,000 elements: assembly, factorisation, one solve."""
    b = 0.5 * wing.reference_chord

    def run():
        model = DirectBemAeroModel(wing, n_chord=BIG_MESH[0], n_span=BIG_MESH[1], **options)
        n = model.points.shape[0]
        return model.force_per_dynamic_pressure(MACH, ONE_K, b, np.ones(n), np.zeros(n))
    return median_seconds(run, repeat)[0]


def bundled_table(repeat, reference: bool, workers=None) -> float:
    from flutter_ros.make_flights import DEFAULT_TABLE_REQUEST
    from flutter_ros.table_build import build_or_reuse
    from solver_core.coupling import table_builder

    original = table_builder.make_aero_model

    def make(wing, method, thickness, **options):
        return original(wing, method, thickness, **options, reference_assembly=True)

    with tempfile.TemporaryDirectory() as tmp:
        def run():
            if reference:
                table_builder.make_aero_model = make
            try:
                return build_or_reuse(DEFAULT_TABLE_REQUEST(), Path(tmp) / "t.npz",
                                      reuse=False, workers=workers)
            finally:
                table_builder.make_aero_model = original
        return median_seconds(run, repeat)[0]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--skip-reference-table", action="store_true",
                    help="do not build the 11 x 15 table by the reference path (minutes)")
    ap.add_argument("--sections", type=int, nargs="+", default=[1, 2, 3, 4, 5],
                    metavar="N", help="which of the five figures to measure (default all)")
    args = ap.parse_args()
    wing = load_wing(WING)
    modal = wing_modes(wing, 10)
    threads = numba.get_num_threads()
    print(f"bench_qtable: {wing.name}, M = {MACH}, {len(KS)} k, {threads} Numba threads, "
          f"median of {args.repeat}; start {load()}")
    small = load_wing(WING)
    one_mach(small, modal, [0.0, ONE_K], 1, n_chord=3, n_span=2)          # compile
    one_mach(small, modal, [ONE_K], 1, n_chord=3, n_span=2, reference_assembly=True)

    if 1 in args.sections:
        section_one(wing, modal, args.repeat, threads)
    if 2 in args.sections:
        section_two(wing, args.repeat)
    if 3 in args.sections:
        section_three(wing, modal)
    if 4 in args.sections:
        section_four(args.repeat, args.skip_reference_table, threads)
    if 5 in args.sections:
        section_five(args.repeat, threads)
    print(f"bench_qtable: end {load()}; {os.cpu_count()} cores")


def section_one(wing, modal, repeat, threads) -> None:
    t15 = one_mach(wing, modal, KS, repeat)
    t1 = one_mach(wing, modal, [ONE_K], repeat)
    r15 = one_mach(wing, modal, KS, max(1, repeat // 2), reference_assembly=True)
    r1 = one_mach(wing, modal, [ONE_K], repeat, reference_assembly=True)
    t15_one = one_mach(wing, modal, KS, repeat, threads=1)
    print(f"1. one Mach number, aerodynamic part ({load()}):")
    print(f"   batched:   15 k {t15:7.2f} s   1 k {t1:6.2f} s   15 k / 1 k = {t15 / t1:5.2f} "
          f"(target <= 2)")
    print(f"   reference: 15 k {r15:7.2f} s   1 k {r1:6.2f} s   15 k / 1 k = {r15 / r1:5.2f}")
    print(f"   batched 15 k / reference 1 k = {t15 / r1:5.2f};  reference 15 k / batched 15 k "
          f"= {r15 / t15:5.2f}")
    print(f"   batched 15 k on 1 thread {t15_one:6.2f} s: {threads} threads are "
          f"{t15_one / t15:4.2f} x faster")


def section_two(wing, repeat) -> None:
    tb = big_case(wing, repeat)
    rb = big_case(wing, max(1, repeat // 2), reference_assembly=True)
    print(f"2. one (M, k) at ~2,000 elements {BIG_MESH}, incl. factorisation and solve "
          f"({load()}):")
    print(f"   batched {tb:6.2f} s (target <= 1.5 s)   reference {rb:6.2f} s   "
          f"ratio {rb / tb:4.2f}")


def section_three(wing, modal) -> None:
    print(f"3. growth, aerodynamic part, batched ({load()}):")
    counts = (1, 2, 4, 8, 15)
    times = [one_mach(wing, modal, KS[-n:] if n < len(KS) else KS, 1) for n in counts]
    print("   n_k at M = 1.3:   " + "  ".join(f"{n} k {x:5.2f} s" for n, x in zip(counts, times))
          + f"   (15 k / 1 k = {times[-1] / times[0]:4.2f})")
    machs = (1.3, 1.6, 2.2, 3.0)
    times = [one_mach(wing, modal, KS, 1, machs=machs[:n]) for n in (1, 2, 4)]
    print("   n_mach, 15 k:     " + "  ".join(f"{n} M {x:5.2f} s" for n, x in zip((1, 2, 4), times))
          + f"   (per Mach {times[0]:4.2f} / {times[1] / 2:4.2f} / {times[2] / 4:4.2f} s)")


def section_four(repeat, skip_reference, threads) -> None:
    tt = bundled_table(repeat, reference=False)
    line = f"   batched {tt:6.1f} s (target <= 60 s, goal 30 s)"
    if not skip_reference:
        rt = bundled_table(1, reference=True)
        line += f"   reference {rt:6.1f} s   ratio {rt / tt:4.2f}"
    print(f"4. bundled 11 x 15 table, structure to file, {threads} threads ({load()}):")
    print(line)


def section_five(repeat, threads) -> None:
    from flutter_ros.make_flights import DEFAULT_TABLE_REQUEST
    from flutter_ros.table_build import build_or_reuse

    tables = {}

    def timed(workers):
        with tempfile.TemporaryDirectory() as tmp:
            def run():
                tables[workers] = build_or_reuse(DEFAULT_TABLE_REQUEST(), Path(tmp) / "t.npz",
                                                 reuse=False, workers=workers)[0]
            return median_seconds(run, repeat)[0]

    serial = timed(None)
    load_serial = load()
    on_dask = timed(2)
    same = tables[None].content_hash == tables[2].content_hash
    print(f"5. bundled 11 x 15 table, in process ({threads} threads; {load_serial}) against a "
          f"local Dask cluster of 2 workers x 1 thread ({load()}):")
    print(f"   in process {serial:6.1f} s   Dask {on_dask:6.1f} s   ratio {on_dask / serial:4.2f}; "
          f"content hash {'identical' if same else 'DIFFERENT'} ({tables[2].content_hash[:12]})")


if __name__ == "__main__":
    main()
