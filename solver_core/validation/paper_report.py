"""Print the paper-table results beside the paper's rows (one table, ft/s and Hz)."""
from __future__ import annotations

from typing import Sequence

from solver_core.validation.paper_cases import PAPER_CASES, VARIANTS
from solver_core.validation.paper_run import CaseResult

__all__ = ["format_paper_table", "format_si_table", "thickness_effects"]

_SOLVER_NAME = {"k": "K", "pk": "p-k"}


def _cell(v, f, width=12):
    if v is None:
        return "—".center(width)
    return f"{v:5.0f} / {f:3.0f}".center(width) if f is not None else f"{v:5.0f}".center(width)


def _result_cell(r: CaseResult | None, case) -> str:
    if r is None:
        return ""
    if r.error is not None:
        return "n/a" if r.error.startswith("no Nastran deck") else "refused"
    if r.flutter_speed is None:
        return "no flutter"
    dev = 100.0 * (r.flutter_speed / case.present_speed - 1.0)
    return f"{_cell(r.speed_ft_s, r.flutter_frequency).strip()} ({dev:+.1f} %)"


def format_paper_table(results: Sequence[CaseResult]) -> str:
    """Markdown table: paper rows, then ours (variant × solver); cells "V_f ft/s / f_f Hz",
    and for ours the speed's deviation from the paper's "present work" in %."""
    cases = [c for c in PAPER_CASES if any(r.case == c.key for r in results)]
    head = "| source | " + " | ".join(f"T{c.table} {c.title}" for c in cases) + " |"
    lines = [head, "|" + "---|" * (len(cases) + 1)]
    sources: list[str] = []
    for c in cases:
        sources += [row[0] for row in c.rows if row[0] not in sources]
    for source in sources:
        cells = []
        for c in cases:
            row = next((r for r in c.rows if r[0] == source), None)
            cells.append(_cell(row[1], row[2]) if row else "")
        lines.append(f"| {source} | " + " | ".join(cells) + " |")
    by_key = {(r.case, r.variant, r.solver, r.structure): r for r in results}
    rows = [(v, s, st) for st in ("plate", "deck") for v in VARIANTS for s in ("k", "pk")]
    for variant, solver, structure in rows:
        found = [by_key.get((c.key, variant.key, solver, structure)) for c in cases]
        if not any(found):
            continue
        cells = [_result_cell(r, c) for r, c in zip(found, cases)]
        label = variant.label + (", Nastran deck modes" if structure == "deck" else "")
        lines.append(f"| {label}, {_SOLVER_NAME[solver]} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def format_si_table(results: Sequence[CaseResult]) -> str:
    """Plain lines, SI: case, variant, solver, V_f m/s, f_f Hz, k_f, critical mode, table time."""
    lines = [f"{'case':10s} {'variant':16s} {'solver':6s} {'struct':5s} {'V_f m/s':>9s} "
             f"{'f_f Hz':>8s} {'k_f':>7s} {'mode':>4s} {'table s':>8s}"]
    for r in results:
        if r.error is not None and r.error.startswith("no Nastran deck"):
            continue
        if r.flutter_speed is None:
            what = "refused: " + r.error if r.error else r.message
            lines.append(f"{r.case:10s} {r.variant:16s} {r.solver:6s} {r.structure:5s} {what}")
            continue
        lines.append(f"{r.case:10s} {r.variant:16s} {r.solver:6s} {r.structure:5s} "
                     f"{r.flutter_speed:9.2f} {r.flutter_frequency:8.2f} "
                     f"{r.reduced_frequency:7.4f} {r.critical_mode:4d} {r.table_seconds:8.1f}")
    return "\n".join(lines)


def thickness_effects(results: Sequence[CaseResult]) -> list[tuple[str, str, str, float]]:
    """(case, thickness variant, solver, structure, V_f with / without − 1) for each pair:
    BEM (bem_thick, bem_thick_fs vs bem; mp_thick, mp_thick_fs vs mp) and piston
    (piston*_thick vs piston1)."""
    by_key = {(r.case, r.variant, r.solver, r.structure): r for r in results}
    out = []
    for (case, variant, solver, structure), r in by_key.items():
        if variant.startswith(("bem_thick", "mp_thick")):
            base = variant.split("_thick")[0]
        elif variant.startswith("piston") and variant.endswith("_thick"):
            base = "piston1"
        else:
            base = None
        ref = by_key.get((case, base, solver, structure)) if base else None
        if ref is None or r.flutter_speed is None or ref.flutter_speed is None:
            continue
        out.append((case, variant, solver, structure, r.flutter_speed / ref.flutter_speed - 1.0))
    return out
