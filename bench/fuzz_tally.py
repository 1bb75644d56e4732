"""Counting a fuzz campaign's results: outcomes per kind, the distinct defects behind the bad
ones, one reproducer saved for each, the through-a-real-interpreter sample, case times.

A bad result's *signature* is its kind and its detail with the numbers, sandbox paths,
temporary names and long quoted values taken out, so that a thousand cases of one defect
("ValueError: array must not contain infs or NaNs [... nastran_op4.py, line #, ...]") count
as one, with its number of cases. The first case of each new signature of a class is saved
as a reproducer (:func:`fuzz_case.save_reproducer`), up to ``reproducers`` per class.
"""
from __future__ import annotations

import collections
import re
import statistics
from pathlib import Path

from fuzz_case import save_reproducer
from fuzz_run import BAD, GOOD, OUTCOMES

__all__ = ["Tally", "signature"]


def signature(kind: str, detail: str) -> str:
    """The defect a bad result's detail points at, without what varies between its cases."""
    text = re.sub(r"\(seed \d+, case \d+\)", "", detail)
    text = re.sub(r"\S*fuzz-sandboxes-[^/\s]+/[^/\s]+/", "<sandbox>/", text)
    text = re.sub(r"\.[\w-]{8}\.tmp", ".<tmp>.tmp", text)
    text = re.sub(r"'[^']{30,}'|\"[^\"]{30,}\"", "'...'", text)
    text = re.sub(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?", "#", text)
    return f"{kind}: {text.strip()[:150]}"


class Tally:
    """Counts of results by (kind, outcome), signatures of the bad ones, reproducers."""

    def __init__(self, results: Path, reproducers: int):
        self.results, self.reproducers = Path(results), reproducers
        self.counts = collections.Counter()
        self.sub_counts = collections.Counter()          # (kind, outcome, same as in process)
        self.signatures = {o: collections.Counter() for o in BAD}
        self.first = {o: {} for o in BAD}                  # signature -> (label, detail, folder)
        self.folders = collections.Counter()
        self.seconds = collections.defaultdict(list)

    def add(self, r) -> None:
        self.counts[(r.kind, r.outcome)] += 1
        self.seconds[r.kind].append(r.seconds)
        bad = [(r.outcome, r.detail)] if r.outcome in BAD else []
        if r.sub_outcome is not None:
            self.sub_counts[(r.kind, r.sub_outcome, r.sub_outcome == r.outcome)] += 1
            if r.sub_outcome in BAD:
                bad.append((r.sub_outcome, "through a real interpreter: " + r.sub_detail))
        for outcome, detail in bad:
            sig = signature(r.kind, detail)
            self.signatures[outcome][sig] += 1
            if sig in self.first[outcome]:
                continue
            folder = None
            if r.case is not None and len(self.first[outcome]) < self.reproducers:
                self.folders[(outcome, r.kind)] += 1
                folder = self.results / outcome / f"{r.kind}-{self.folders[(outcome, r.kind)]}"
                save_reproducer(folder, r.case, outcome, f"{detail} ({r.where})", r.log)
            self.first[outcome][sig] = (r.case.label if r.case else "?", detail, folder)

    @property
    def total(self) -> int:
        return sum(self.counts.values())

    @property
    def bad(self) -> int:
        return (sum(v for (k, o), v in self.counts.items() if o in BAD)
                + sum(v for (k, o, s), v in self.sub_counts.items() if o in BAD))

    def table(self, kinds) -> str:
        """Counts per kind (rows) and outcome (columns), with totals."""
        columns = [o for o in OUTCOMES if o in GOOD or any(self.counts[(k, o)] for k in kinds)]
        widths = [max(len(c), 6) + 2 for c in columns]
        lines = ["kind    " + "".join(c.rjust(w) for c, w in zip(columns, widths)) + "total".rjust(8)]
        for kind in list(kinds) + ["all"]:
            row = [sum(self.counts[(k, c)] for k in kinds) if kind == "all" else self.counts[(kind, c)]
                   for c in columns]
            lines.append(f"{kind:<8}" + "".join(str(v).rjust(w) for v, w in zip(row, widths))
                         + str(sum(row)).rjust(8))
        return "\n".join(lines)

    def report(self, kinds, top: int = 8) -> str:
        out = [self.table(kinds)]
        n_sub = sum(self.sub_counts.values())
        if n_sub:
            agree = sum(v for (k, o, same), v in self.sub_counts.items() if same)
            bad = sum(v for (k, o, same), v in self.sub_counts.items() if o in BAD)
            out.append(f"\nthrough a real interpreter: {n_sub} cases, {agree} with the in-process outcome, "
                       f"{bad} bad")
            out += [f"  {kind}: {v} x {o} through the interpreter, another outcome in process"
                    for (kind, o, same), v in sorted(self.sub_counts.items()) if not same]
        for outcome in BAD:
            sigs = self.signatures[outcome]
            if not sigs:
                continue
            out.append(f"\n{outcome}: {sum(sigs.values())} cases, {len(sigs)} distinct; the most frequent:")
            for sig, n in sigs.most_common(top):
                label, detail, folder = self.first[outcome][sig]
                out.append(f"  {n:5d} x [{sig.split(':', 1)[0]}] {label[:100]}\n"
                           f"          {detail[:220]}" + (f"\n          -> {folder}" if folder else ""))
        return "\n".join(out)

    def timing(self) -> str:
        every = [s for v in self.seconds.values() for s in v]
        if not every:
            return ""
        p99 = statistics.quantiles(every, n=100)[98] if len(every) > 1 else every[0]
        return (f"case wall time: median {statistics.median(every) * 1000:.0f} ms, p99 {p99:.2f} s, "
                f"max {max(every):.2f} s; per kind mean / sum: " + ", ".join(
                    f"{k} {statistics.mean(v) * 1000:.0f} ms / {sum(v):.0f} s" for k, v in self.seconds.items()))

    def summary(self) -> dict:
        return {"counts": {f"{k}/{o}": v for (k, o), v in sorted(self.counts.items())},
                "subprocess": {f"{k}/{o}/{'same' if s else 'differs'}": v
                               for (k, o, s), v in sorted(self.sub_counts.items())},
                "signatures": {o: [{"signature": sig, "cases": n, "reproducer": str(self.first[o][sig][2] or "")}
                                   for sig, n in self.signatures[o].most_common()] for o in BAD}}
