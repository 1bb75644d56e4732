"""Fuzz campaign of the ``flutter-core`` command line (issue 15, section 6).

    python bench/fuzz_inputs.py [--cases N] [--kinds wing bdf op4 npz paths args] [--seed S]
        [--workers 2] [--time-limit 10] [--memory-mb 1536] [--subprocess-every 1000]
        [--results out/fuzz] [--reproducers 3]
    python bench/fuzz_inputs.py --replay out/fuzz/traceback/wing-1

Draws N cases (default 100,000, shared equally among the kinds) with hypothesis, from
generators of wing YAMLs, BDF decks, OUTPUT4 files, Q-table npz files, output and input
paths and command-line arguments (``fuzz_*.py`` beside this script), runs each in one of
``--workers`` processes under a memory cap and a wall-time limit, and prints the counts per
kind and outcome: ok, clean_error (good); traceback, warning_noise, wrong_number,
unclear_error, destroyed_or_touched, resource, crash (bad; ``fuzz_run.py`` defines them).
Every ``--subprocess-every``-th case of a kind is also run through a real interpreter
(``python -m solver_core``). For each bad class the first ``--reproducers`` cases of each
kind are saved under ``--results`` (``<class>/<kind>-<n>/``: case.json, README.txt, the
input files), each folder written atomically, with ``summary.json``. Exit status 1 when any
case (or subprocess run) had a bad outcome, else 0.
"""
from __future__ import annotations

import argparse
import collections
import json
import math
import resource
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(1, str(HERE.parent))

from fuzz_case import load_reproducer, save_reproducer  # noqa: E402
from fuzz_run import BAD, GOOD, OUTCOMES  # noqa: E402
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
    p.add_argument("--reproducers", type=int, default=3, help="saved per bad class and kind (default 3)")
    p.add_argument("--chunk", type=int, default=200, help="cases per hypothesis run (default 200)")
    p.add_argument("--replay", metavar="FOLDER", help="run one saved reproducer and print what it does")
    args = p.parse_args(argv)
    if args.cases < 1 or args.workers < 1 or args.time_limit <= 0 or args.chunk < 1:
        p.error("--cases, --workers, --chunk must be >= 1 and --time-limit > 0")
    return args


def counts_per_kind(total: int, kinds) -> dict:
    share = math.ceil(total / len(kinds))
    return {kind: share for kind in kinds}


def table(counts: collections.Counter, kinds) -> str:
    """Counts per kind (rows) and outcome (columns), with totals."""
    columns = [o for o in OUTCOMES if o in GOOD or any(counts[(k, o)] for k in kinds)]
    widths = [max(len(c), 6) + 2 for c in columns]
    lines = ["kind    " + "".join(c.rjust(w) for c, w in zip(columns, widths)) + "total".rjust(8)]
    for kind in list(kinds) + ["all"]:
        row = [sum(counts[(k, c)] for k in kinds) if kind == "all" else counts[(kind, c)] for c in columns]
        lines.append(f"{kind:<8}" + "".join(str(v).rjust(w) for v, w in zip(row, widths)) + str(sum(row)).rjust(8))
    return "\n".join(lines)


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
    counts, sub_counts = collections.Counter(), collections.Counter()
    kind_seconds = collections.defaultdict(list)
    saved = collections.defaultdict(list)
    seconds, first_bad = [], collections.defaultdict(list)
    start = last = time.monotonic()
    done = 0
    for r in pool.run(plan, args.seed):
        done += 1
        counts[(r.kind, r.outcome)] += 1
        seconds.append(r.seconds)
        kind_seconds[r.kind].append(r.seconds)
        bad = [(r.outcome, r.detail, r.log)] if r.outcome in BAD else []
        if r.sub_outcome is not None:
            sub_counts[(r.kind, r.sub_outcome, r.sub_outcome == r.outcome)] += 1
            if r.sub_outcome in BAD:
                bad.append((r.sub_outcome, "through a real interpreter: " + r.sub_detail, r.log))
        for outcome, detail, log in bad:
            key = (outcome, r.kind)
            if r.case is not None and len(saved[key]) < args.reproducers:
                folder = results / outcome / f"{r.kind}-{len(saved[key]) + 1}"
                save_reproducer(folder, r.case, outcome, f"{detail} ({r.where})", log)
                saved[key].append(folder)
                first_bad[outcome].append((r.kind, r.case.label, detail, folder))
        now = time.monotonic()
        if now - last >= 15:
            last = now
            n_bad = sum(v for (k, o), v in counts.items() if o in BAD)
            print(f"  {done}/{total} cases, {done / (now - start):.1f}/s, {n_bad} bad, "
                  f"{pool.restarts} worker restarts", file=sys.stderr, flush=True)
    wall = time.monotonic() - start
    print(f"\n{done} cases in {wall:.0f} s: {done / wall:.1f} cases/s ({args.workers} workers); "
          f"{pool.restarts} worker restarts")
    if seconds:
        qs = statistics.quantiles(seconds, n=100) if len(seconds) > 1 else [seconds[0]] * 99
        print(f"case wall time: median {statistics.median(seconds) * 1000:.0f} ms, p99 {qs[98]:.2f} s, "
              f"max {max(seconds):.2f} s")
    print("  per kind, mean / max / sum (s): " + "; ".join(
        f"{k} {statistics.mean(v):.3f} / {max(v):.1f} / {sum(v):.0f}" for k, v in kind_seconds.items()))
    print()
    print(table(counts, args.kinds))
    n_sub = sum(sub_counts.values())
    if n_sub:
        agree = sum(v for (k, o, same), v in sub_counts.items() if same)
        sub_bad = sum(v for (k, o, same), v in sub_counts.items() if o in BAD)
        print(f"\nthrough a real interpreter: {n_sub} cases, {agree} with the in-process outcome, {sub_bad} bad")
        for (kind, outcome, same), v in sorted(sub_counts.items()):
            if not same:
                print(f"  {kind}: {v} x {outcome} (in process: another outcome)")
    for outcome in BAD:
        if first_bad[outcome]:
            print(f"\n{outcome}: first reproducers")
            for kind, label, detail, folder in first_bad[outcome][:args.reproducers * 2]:
                print(f"  [{kind}] {label[:110]}\n      {detail[:240]}\n      -> {folder}")
    summary = {"seed": args.seed, "cases": done, "seconds": round(wall, 1), "workers": args.workers,
               "time_limit": args.time_limit, "memory_mb": args.memory_mb,
               "counts": {f"{k}/{o}": v for (k, o), v in sorted(counts.items())},
               "subprocess": {f"{k}/{o}/{'same' if s else 'differs'}": v for (k, o, s), v in sorted(sub_counts.items())},
               "reproducers": {f"{o}/{k}": [str(f) for f in fs] for (o, k), fs in sorted(saved.items())}}
    atomic_write(results / "summary.json", lambda p: Path(p).write_text(json.dumps(summary, indent=1) + "\n"))
    print(f"\nsummary: {results / 'summary.json'}")
    any_bad = any(o in BAD for (k, o) in counts) or any(o in BAD for (k, o, s) in sub_counts)
    return 1 if any_bad else 0


if __name__ == "__main__":
    sys.exit(main())
