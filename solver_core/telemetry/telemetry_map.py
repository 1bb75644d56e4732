"""The telemetry map: which Chapter 10 channel, bus word and encoding carries which quantity.

What goes where is data, not code: a YAML file (``config/telemetry/*.yaml``; every key in
docs/TELEMETRY.md) read strictly (:mod:`solver_core.strict_yaml`) into a
:class:`TelemetryMap`. Every refusal names the file, the key and the value.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Any, Mapping

from solver_core.errors import InputError
from solver_core.telemetry.units import QUANTITY_UNITS

__all__ = ["TelemetryMap", "ArincSource", "Ms1553Source", "QuantityMap", "AccelerometerMap",
           "MapError", "load_map", "parse_map", "FORMAT", "MAX_MAP_BYTES", "QUANTITIES"]

FORMAT = "flutter_ros telemetry map 1"
MAX_MAP_BYTES = 256 * 1024
#: The air-data quantities a map can carry; the first three are required.
#: The largest decimation of an accelerometer (the filter has 8 x decimation + 1 taps).
MAX_DECIMATION = 1000
QUANTITIES = ("mach", "pressure_altitude", "static_air_temperature", "static_pressure")
_REQUIRED = QUANTITIES[:3]


class MapError(InputError):
    """A telemetry map that cannot be used; the message names the file, key and value."""


@dataclass(frozen=True)
class ArincSource:
    """An ARINC 429 label on a bus of an ARINC 429 channel (packet type 0x38).

    ``label`` is the label's value (written in octal in the map); ``sdi`` None accepts any
    SDI. BNR: ``significant_bits`` below the sign bit, LSB = ``range_`` / 2**bits. BCD:
    ``digits`` (1-5, the most significant one 3 bits wide) and ``resolution`` (the value of
    one count of the least significant digit)."""

    channel_id: int
    bus: int | None
    label: int
    sdi: int | None
    encoding: str
    significant_bits: int = 0
    range_: float = 0.0
    digits: int = 0
    resolution: float = 0.0

    @property
    def label_octal(self) -> str:
        return format(self.label, "o")

    @property
    def lsb(self) -> float:
        """Value of one count (map unit)."""
        return self.range_ / 2 ** self.significant_bits if self.encoding == "bnr" else self.resolution


@dataclass(frozen=True)
class Ms1553Source:
    """A data word of a MIL-STD-1553 message (packet type 0x19): RT address, subaddress,
    direction, 1-based data word index, encoding and the value of one count (map unit)."""

    channel_id: int
    rt: int
    subaddress: int
    transmit: bool
    word: int
    encoding: str
    lsb: float


@dataclass(frozen=True)
class QuantityMap:
    """One air-data quantity: its source, unit and the range of values accepted (map unit)."""

    name: str
    source: ArincSource | Ms1553Source
    unit: str
    valid: tuple[float, float]


@dataclass(frozen=True)
class AccelerometerMap:
    """An analog subchannel (packet type 0x21) carrying one accelerometer: acceleration
    (m/s²) = ``scale`` × count + ``offset``; recorded at ``sample_rate_hz``, published at
    ``publish_rate_hz`` (an integer divisor of it)."""

    name: str
    channel_id: int
    subchannel: int
    sample_rate_hz: float
    publish_rate_hz: float
    scale: float
    offset: float

    @property
    def decimation(self) -> int:
        return int(round(self.sample_rate_hz / self.publish_rate_hz))


@dataclass(frozen=True)
class TelemetryMap:
    """A whole map (see the module docstring); ``name`` is the file's name, for messages."""

    name: str
    time_channel: int
    max_gap_s: float
    jump_tolerance_s: float
    step_quantity: str
    max_age_s: float
    quantities: Mapping[str, QuantityMap]
    accelerometers: tuple[AccelerometerMap, ...]

    def channels(self) -> set[int]:
        """Every channel ID the map reads (time channel included)."""
        out = {self.time_channel}
        out.update(q.source.channel_id for q in self.quantities.values())
        out.update(a.channel_id for a in self.accelerometers)
        return out


class _Reader:
    """Typed access to one mapping of the file, naming the key path in every refusal."""

    def __init__(self, source: str, data: Any, where: str):
        self.source, self.where = source, where
        if not isinstance(data, dict):
            raise MapError(f"{source}: {where or 'the file'} = {data!r}: must be a mapping")
        self.data = data
        self.used: set[str] = set()

    def _key(self, key: str) -> str:
        return f"{self.where}.{key}" if self.where else key

    def fail(self, key: str, value: Any, why: str) -> MapError:
        return MapError(f"{self.source}: {self._key(key)} = {value!r}: {why}")

    def get(self, key: str, default: Any = ...) -> Any:
        self.used.add(key)
        if key not in self.data or self.data[key] is None:
            if default is ...:
                raise MapError(f"{self.source}: {self._key(key)} is missing")
            return default
        return self.data[key]

    def integer(self, key: str, lo: int, hi: int, default: Any = ...) -> int:
        value = self.get(key, default)
        if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
            raise self.fail(key, value, f"must be an integer in [{lo}, {hi}]")
        return int(value)

    def real(self, key: str, lo: float, hi: float, default: Any = ..., *,
             open_low: bool = False) -> float:
        value = self.get(key, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(key, value, "must be a number")
        v = float(value)
        if not math.isfinite(v) or not (lo < v if open_low else lo <= v) or not v <= hi:
            bracket = "(" if open_low else "["
            raise self.fail(key, value, f"must be a finite number in {bracket}{lo:g}, {hi:g}]")
        return v

    def choice(self, key: str, choices: tuple[str, ...], default: Any = ...) -> str:
        value = self.get(key, default)
        if value not in choices:
            raise self.fail(key, value, f"must be one of {', '.join(choices)}")
        return str(value)

    def boolean(self, key: str, default: Any = ...) -> bool:
        value = self.get(key, default)
        if not isinstance(value, bool):
            raise self.fail(key, value, "must be true or false")
        return value

    def sub(self, key: str, default: Any = ...) -> "_Reader":
        return _Reader(self.source, self.get(key, default), self._key(key))

    def finish(self) -> None:
        extra = sorted(set(self.data) - self.used, key=str)
        if extra:
            raise MapError(f"{self.source}: {self._key(str(extra[0]))}: unknown key (known: "
                           f"{', '.join(sorted(self.used))})")


def _arinc(r: _Reader) -> ArincSource:
    label_text = r.get("label")
    if not isinstance(label_text, str) or not label_text or len(label_text) > 3 \
            or any(c not in "01234567" for c in label_text) or int(label_text, 8) > 0o377:
        raise r.fail("label", label_text, "must be an octal label as a quoted string, "
                     "\"000\" to \"377\" (e.g. \"205\")")
    sdi = r.get("sdi", "any")
    if sdi != "any" and (isinstance(sdi, bool) or sdi not in (0, 1, 2, 3)):
        raise r.fail("sdi", sdi, "must be 0, 1, 2, 3 or any")
    encoding = r.choice("encoding", ("bnr", "bcd"))
    common = dict(channel_id=r.integer("channel_id", 1, 0xFFFF),
                  bus=None if r.get("bus", "any") == "any" else r.integer("bus", 0, 255),
                  label=int(label_text, 8), sdi=None if sdi == "any" else int(sdi),
                  encoding=encoding)
    if encoding == "bnr":
        return ArincSource(**common, significant_bits=r.integer("significant_bits", 1, 18),
                           range_=r.real("range", 0.0, 1e12, open_low=True))
    return ArincSource(**common, digits=r.integer("digits", 1, 5),
                       resolution=r.real("resolution", 0.0, 1e12, open_low=True))


def _ms1553(r: _Reader) -> Ms1553Source:
    return Ms1553Source(channel_id=r.integer("channel_id", 1, 0xFFFF),
                        rt=r.integer("rt", 0, 31), subaddress=r.integer("subaddress", 1, 30),
                        transmit=r.boolean("transmit"), word=r.integer("word", 1, 32),
                        encoding=r.choice("encoding", ("unsigned", "twos_complement")),
                        lsb=r.real("lsb", 0.0, 1e12, open_low=True))


def _quantity(root: _Reader, name: str) -> QuantityMap:
    r = root.sub(name)
    source = r.choice("source", ("arinc429", "ms1553"))
    src = _arinc(r) if source == "arinc429" else _ms1553(r)
    unit = r.choice("unit", tuple(QUANTITY_UNITS[name]))
    valid = r.get("valid")
    if (not isinstance(valid, list) or len(valid) != 2
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                       and math.isfinite(float(v)) for v in valid)
            or not float(valid[0]) < float(valid[1])):
        raise r.fail("valid", valid, "must be [low, high], two finite numbers, low < high")
    r.finish()
    return QuantityMap(name, src, unit, (float(valid[0]), float(valid[1])))


def _accelerometer(source: str, item: Any, index: int) -> AccelerometerMap:
    r = _Reader(source, item, f"accelerometers[{index}]")
    name = r.get("name")
    if not isinstance(name, str) or not name.isidentifier():
        raise r.fail("name", name, "must be a name of letters, digits and underscores")
    rate = r.real("sample_rate_hz", 0.0, 1e6, open_low=True)
    publish = r.real("publish_rate_hz", rate / MAX_DECIMATION, rate)
    factor = rate / publish
    if abs(factor - round(factor)) > 1e-9 * factor:
        raise r.fail("publish_rate_hz", publish, f"must divide sample_rate_hz = {rate:g} "
                     "by an integer")
    out = AccelerometerMap(name=name, channel_id=r.integer("channel_id", 1, 0xFFFF),
                           subchannel=r.integer("subchannel", 1, 256), sample_rate_hz=rate,
                           publish_rate_hz=publish, scale=r.real("scale", -1e9, 1e9),
                           offset=r.real("offset", -1e9, 1e9, 0.0))
    if out.scale == 0.0:
        raise r.fail("scale", 0.0, "must not be zero")
    r.finish()
    return out


def parse_map(data: Any, source: str) -> TelemetryMap:
    """A :class:`TelemetryMap` from the parsed YAML ``data``; ``source`` names the file."""
    root = _Reader(source, data, "")
    fmt = root.get("format")
    if fmt != FORMAT:
        raise root.fail("format", fmt, f"must be {FORMAT!r}")
    time = root.sub("time")
    time_channel = time.integer("channel_id", 1, 0xFFFF)
    max_gap = time.real("max_gap_s", 0.0, 3600.0, 1.5, open_low=True)
    jump = time.real("jump_tolerance_s", 0.0, 60.0, 0.001, open_low=True)
    time.finish()
    q = root.sub("quantities")
    quantities = {}
    for name in QUANTITIES:
        if name in q.data or name in _REQUIRED:
            quantities[name] = _quantity(q, name)
    q.finish()
    step = root.choice("step_quantity", tuple(quantities), "mach")
    max_age = root.real("max_age_s", 0.0, 60.0, 0.25, open_low=True)
    items = root.get("accelerometers", [])
    if not isinstance(items, list):
        raise root.fail("accelerometers", items, "must be a list")
    accels = tuple(_accelerometer(source, item, i) for i, item in enumerate(items))
    names = [a.name for a in accels]
    for a in accels:
        if names.count(a.name) > 1:
            raise MapError(f"{source}: accelerometers: name {a.name!r} is given twice")
    slots = [(a.channel_id, a.subchannel) for a in accels]
    for a in accels:
        if slots.count((a.channel_id, a.subchannel)) > 1:
            raise MapError(f"{source}: accelerometers: channel {a.channel_id} subchannel "
                           f"{a.subchannel} is given twice")
    root.finish()
    air = {qm.source.channel_id for qm in quantities.values()}
    for a in accels:
        if a.channel_id in air or a.channel_id == time_channel:
            raise MapError(f"{source}: accelerometers: {a.name}: channel_id = {a.channel_id} "
                           "is also an air-data or time channel")
    if time_channel in air:
        raise MapError(f"{source}: time.channel_id = {time_channel} is also an air-data channel")
    return TelemetryMap(name=os.path.basename(source), time_channel=time_channel,
                        max_gap_s=max_gap, jump_tolerance_s=jump, step_quantity=step,
                        max_age_s=max_age, quantities=quantities, accelerometers=accels)


def load_map(path: str | os.PathLike) -> TelemetryMap:
    """Read and check the map file ``path`` (see :func:`parse_map`)."""
    from solver_core.strict_yaml import load_yaml_file

    data = load_yaml_file(path, max_bytes=MAX_MAP_BYTES, what="telemetry map")
    return parse_map(data, os.fspath(path))
