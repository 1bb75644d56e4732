"""Fuzz campaign of the ``flutter-core`` command line (issue 15, section 6).

    python bench/fuzz_inputs.py [--cases N] [--kinds wing bdf op4 npz paths args] [--seed S]
        [--workers 2] [--time-limit 10] [--memory-mb 1536] [--subprocess-every 1000]
        [--results out/fuzz] [--reproducers 25]
    python bench/fuzz_inputs.py --replay out/fuzz/traceback/wing-1

Draws N cases (default 100,000, shared equally among the kinds) with hypothesis, from
generators of wing YAMLs, BDF decks, OUTPUT4 files, Q-table npz files, output and input
paths and command-line arguments (``fuzz_*.py`` beside this script), runs each in one of
``--workers`` processes under a memory cap and a wall-time limit, and prints the counts per
kind and outcome: ok, clean_error (good); traceback, warning_noise, wrong_number,
unclear_error, destroyed_or_touched, resource, crash (bad; ``fuzz_run.py`` defines them).
Every ``--subprocess-every``-th case of a kind is also run through a real interpreter
(``python -m solver_core``). The bad results are grouped into distinct defects (the kind and
the detail without numbers and paths, ``fuzz_tally.py``); for each bad class the most
frequent are printed with their counts, and the first case of each distinct defect is saved
(up to ``--reproducers`` per class) under ``--results`` (``<class>/<kind>-<n>/``:
case.json, README.txt, the input files), each folder written atomically, with
``summary.json``. Exit status 1 when any case (or subprocess run) had a bad outcome, else 0.
"""
from __future__ import annotations

import argparse
import json
import math
import resource
import shutil
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(1, str(HERE.parent))

from fuzz_case import load_reproducer  # noqa: E402
from fuzz_run import BAD, GOOD  # noqa: E402
from fuzz_tally import Tally  # noqa: E402
from fuzz_worker import KINDS  # noqa: E402

DEFAULT_SEED = 20261215


def parse_args(argv=None):
    p = argparse.ArgumentParser(prog="fuzz_inputs.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--cases", type=int, default=100_000, help="cases in all (default 100000)")
    p.add_argument("--kinds", nargs="+", choices=KINDS, default=list(KINDS), help="input kinds")
    p.add_argument("--seed", type=int, default=DEFAULT_SEED, help=f"run seed (default {DEFAULT_SEED})")
    p.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    p.add_argument("--time-limit", type=float, default=10.0, help="wall time per case, s (default 10)")
    p.add_argument("--memory-mb", type=int, default=1536, help="address-space cap per worker, MiB")
    p.add_argument("--subprocess-every", type=int, default=1000,
                   help="every N-th case of a kind also through a real interpreter (0: none)")
    p.add_argument("--results", default="out/fuzz", help="reproducers and summary (default out/fuzz)")
    p.add_argument("--reproducers", type=int, default=25,
                   help="reproducers saved per bad class: the first case of each distinct defect (default 25)")
    p.add_argument("--chunk", type=int, default=200, help="cases per hypothesis run (default 200)")
    p.add_argument("--replay", metavar="FOLDER", help="run one saved reproducer and print what it does")
    args = p.parse_args(argv)
    if args.cases < 1 or args.workers < 1 or args.time_limit <= 0 or args.chunk < 1:
        p.error("--cases, --workers, --chunk must be >= 1 and --time-limit > 0")
    return args


def counts_per_kind(total: int, kinds) -> dict:
    share = math.ceil(total / len(kinds))
    return {kind: share for kind in kinds}


def replay(folder: str, time_limit: float, memory_mb: int) -> int:
    from fuzz_worker import run_case, set_limits
    from solver_core.cli import main

    case = load_reproducer(Path(folder))
    set_limits(memory_mb << 20)
    resource.setrlimit(resource.RLIMIT_CPU, (int(time_limit) + 1, int(time_limit) + 2))
    with tempfile.TemporaryDirectory(prefix="fuzz-replay-") as tmp:
        result = run_case(case, Path(tmp) / "case", main)
    print(f"{case.kind}: {case.label}\n  flutter-core {' '.join(case.argv)}")
    print(f"outcome: {result['outcome']}  {result['detail']}")
    if result["log"]:
        print(result["log"])
    return 0 if result["outcome"] in GOOD else 1


def main(argv=None) -> int:
    args = parse_args(argv)
    if args.replay:
        return replay(args.replay, args.time_limit, args.memory_mb)
    from fuzz_pool import Pool
    from solver_core.fileio import atomic_write

    results = Path(args.results)
    results.mkdir(parents=True, exist_ok=True)
    for name in BAD:
        shutil.rmtree(results / name, ignore_errors=True)
    plan = counts_per_kind(args.cases, args.kinds)
    total = sum(plan.values())
    print(f"fuzz_inputs: seed {args.seed} (chunk seeds sha256('{args.seed}/<kind>/<n>')), {total} cases: "
          + ", ".join(f"{k} {n}" for k, n in plan.items()))
    print(f"  {args.workers} workers, {args.time_limit:g} s and {args.memory_mb} MiB per case, every "
          f"{args.subprocess_every or 'no'}-th case also through python -m solver_core, "
          f"{args.chunk} cases per hypothesis run", flush=True)
    pool = Pool(workers=args.workers, time_limit=args.time_limit, memory_mb=args.memory_mb,
                subprocess_every=args.subprocess_every, chunk_size=args.chunk)
    tally = Tally(results, args.reproducers)
    start = last = time.monotonic()
    for r in pool.run(plan, args.seed):
        tally.add(r)
        now = time.monotonic()
        if now - last >= 15:
            last = now
            print(f"  {tally.total}/{total} cases, {tally.total / (now - start):.1f}/s, {tally.bad} bad, "
                  f"{pool.restarts} worker restarts", file=sys.stderr, flush=True)
    wall = time.monotonic() - start
    print(f"\n{tally.total} cases in {wall:.0f} s: {tally.total / wall:.1f} cases/s ({args.workers} workers); "
          f"{pool.restarts} worker restarts")
    print(tally.timing() + "\n")
    print(tally.report(args.kinds))
    summary = {"seed": args.seed, "cases": tally.total, "seconds": round(wall, 1), "workers": args.workers,
               "time_limit": args.time_limit, "memory_mb": args.memory_mb, **tally.summary()}
    atomic_write(results / "summary.json", lambda p: Path(p).write_text(json.dumps(summary, indent=1) + "\n"))
    print(f"\nsummary: {results / 'summary.json'}")
    return 1 if tally.bad else 0


if __name__ == "__main__":
    sys.exit(main())
