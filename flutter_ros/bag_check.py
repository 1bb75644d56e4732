"""Comparing an output bag with a golden bag by decoded values (``flutter-replay --check``).

Per topic, the messages are compared in order: the counts must match; bag times and
DiagnosticArray header stamps in integer ns, within ``stamp_tol`` (default 0: exactly);
std_msgs/Float64 values within ``rtol``/``atol`` (NaN equals NaN, an infinity the same
infinity); flutter_ros_msgs/FlutterMargin field by field (header stamp in integer ns as
above, frame_id, level, flags, sample, critical_mode and table_hash exactly, the floats
within tolerance); and per status the level, name and hardware id exactly, the message with its
numbers masked (its numbers and every numeric key-value within ``rtol``/``atol``), the
set of keys exactly, and text values exactly, except ``table_path`` (machine-dependent:
only its file name is compared). Every difference is reported, not only the first.
"""
from __future__ import annotations

import math
import os
import re
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

from flutter_ros.bags import (DIAGNOSTIC_ARRAY, FLOAT64, FLUTTER_MARGIN, STRING, BagMessage,
                              decode, read_bag)
from flutter_ros.stamps import seconds_to_ns, stamp_ns

__all__ = ["Tolerances", "compare_bags"]

_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


@dataclass(frozen=True)
class Tolerances:
    """|a − b| <= atol + rtol·|b| for floats; ``stamp_tol`` s for bag times and header
    stamps (compared in integer ns; 0: exactly)."""

    rtol: float = 1e-6
    atol: float = 1e-9
    stamp_tol: float = 0.0

    @property
    def stamp_tol_ns(self) -> int:
        return seconds_to_ns(self.stamp_tol, "stamp_tol")

    def close(self, a: float, b: float) -> bool:
        """True when ``a`` matches golden ``b``: NaN only NaN, an infinity only the same
        infinity (inf − inf is NaN, which no tolerance admits), finite values within
        tolerance."""
        if a == b:
            return True
        if math.isnan(a) or math.isnan(b):
            return math.isnan(a) and math.isnan(b)
        if math.isinf(a) or math.isinf(b):
            return False
        return abs(a - b) <= self.atol + self.rtol * abs(b)


def _by_topic(messages: list[BagMessage]) -> dict[str, list[BagMessage]]:
    out = defaultdict(list)
    for m in messages:
        out[m.topic].append(m)
    return out


def _as_number(text: str):
    try:
        return float(text)
    except ValueError:
        return None


def _compare_text(where: str, a: str, b: str, tol: Tolerances, diffs: list[str]) -> None:
    if _NUMBER.sub("#", a) != _NUMBER.sub("#", b):
        diffs.append(f"{where}: {a!r} != golden {b!r}")
        return
    for x, y in zip(_NUMBER.findall(a), _NUMBER.findall(b)):
        if not tol.close(float(x), float(y)):
            diffs.append(f"{where}: number {x} != golden {y} in {a!r}")


def _compare_status(where: str, s, g, tol: Tolerances, diffs: list[str]) -> None:
    for field in ("level", "name", "hardware_id"):
        if getattr(s, field) != getattr(g, field):
            diffs.append(f"{where}.{field}: {getattr(s, field)!r} != golden {getattr(g, field)!r}")
    _compare_text(f"{where}.message", s.message, g.message, tol, diffs)
    sv = {kv.key: kv.value for kv in s.values}
    gv = {kv.key: kv.value for kv in g.values}
    for key in sorted(set(sv) ^ set(gv)):
        side = "output only" if key in sv else "golden only"
        diffs.append(f"{where}: key {key!r} {side} ({sv.get(key, gv.get(key))!r})")
    for key in sorted(set(sv) & set(gv)):
        a, b = sv[key], gv[key]
        if key == "table_path":
            a, b = os.path.basename(a), os.path.basename(b)
        na, nb = _as_number(a), _as_number(b)
        if na is not None and nb is not None:
            if not tol.close(na, nb):
                diffs.append(f"{where}[{key}]: {a} != golden {b} "
                             f"(diff {na - nb:.3g}, rtol {tol.rtol:g}, atol {tol.atol:g})")
        elif a != b:
            diffs.append(f"{where}[{key}]: {a!r} != golden {b!r}")


def _compare_margin(where: str, a, b, tol: Tolerances, diffs: list[str]) -> None:
    from flutter_ros.margin_msg import FIELDS

    ta, tb = stamp_ns(a.header.stamp), stamp_ns(b.header.stamp)
    if abs(ta - tb) > tol.stamp_tol_ns:
        diffs.append(f"{where}.header.stamp: {ta} ns != golden {tb} ns (diff {ta - tb} ns)")
    if a.header.frame_id != b.header.frame_id:
        diffs.append(f"{where}.header.frame_id: {a.header.frame_id!r} != golden "
                     f"{b.header.frame_id!r}")
    for name in FIELDS:
        x, y = getattr(a, name), getattr(b, name)
        if isinstance(y, float):
            if not tol.close(float(x), y):
                diffs.append(f"{where}.{name}: {x!r} != golden {y!r}")
        elif x != y:
            diffs.append(f"{where}.{name}: {x!r} != golden {y!r}")


def _compare_message(where: str, m: BagMessage, g: BagMessage, tol: Tolerances,
                     diffs: list[str]) -> None:
    if m.msgtype != g.msgtype:
        diffs.append(f"{where}: type {m.msgtype} != golden {g.msgtype}")
        return
    if abs(m.timestamp - g.timestamp) > tol.stamp_tol_ns:
        diffs.append(f"{where}: bag time {m.timestamp} ns != golden {g.timestamp} ns")
    a, b = decode(m), decode(g)
    if m.msgtype == FLOAT64:
        if not tol.close(float(a.data), float(b.data)):
            diffs.append(f"{where}: {a.data!r} != golden {b.data!r} (diff {a.data - b.data:.3g})")
    elif m.msgtype == DIAGNOSTIC_ARRAY:
        ta, tb = stamp_ns(a.header.stamp), stamp_ns(b.header.stamp)
        if abs(ta - tb) > tol.stamp_tol_ns:
            diffs.append(f"{where}.header.stamp: {ta} ns != golden {tb} ns "
                         f"(diff {ta - tb} ns)")
        if len(a.status) != len(b.status):
            diffs.append(f"{where}: {len(a.status)} statuses != golden {len(b.status)}")
        for i, (s, gs) in enumerate(zip(a.status, b.status)):
            _compare_status(f"{where}.status[{i}]", s, gs, tol, diffs)
    elif m.msgtype == FLUTTER_MARGIN:
        _compare_margin(where, a, b, tol, diffs)
    elif m.msgtype == STRING:
        if a.data != b.data:
            diffs.append(f"{where}: {a.data!r} != golden {b.data!r}")
    elif m.data != g.data:
        diffs.append(f"{where}: bytes differ ({m.msgtype} compared raw)")


def compare_bags(out_bag: str | os.PathLike, golden_bag: str | os.PathLike,
                 tolerances: Tolerances = Tolerances()) -> list[str]:
    """Every difference between ``out_bag`` and ``golden_bag`` as a line of text (none: equal)."""
    out, gold = _by_topic(read_bag(out_bag)), _by_topic(read_bag(golden_bag))
    diffs: list[str] = []
    for topic in sorted(set(out) | set(gold)):
        a, b = out.get(topic, []), gold.get(topic, [])
        if len(a) != len(b):
            diffs.append(f"{topic}: {len(a)} messages != golden {len(b)}")
        for i, (m, g) in enumerate(zip(a, b)):
            _compare_message(f"{topic}[{i}] (t={g.timestamp * 1e-9:.3f} s)", m, g, tolerances,
                             diffs)
    return diffs


def describe(path: str | os.PathLike) -> str:
    """One line per topic: name, type, count (for messages about a bag)."""
    topics = _by_topic(read_bag(path))
    return "; ".join(f"{t} {ms[0].msgtype} x{len(ms)}" for t, ms in sorted(topics.items())) \
        or f"{Path(path)}: empty"
