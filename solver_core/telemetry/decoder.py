"""The streaming Chapter 10 decoder: checked packets in, air-data steps and accelerometer
samples out, with every refusal counted by reason (the summary of ``ch10-to-bag`` and the
bridge node's diagnostics).

Packets come from :mod:`solver_core.telemetry.ch10_stream` (a file, or UDP datagrams put
back together by :mod:`solver_core.telemetry.udp_transfer`); pychapter10 parses each one.
A word gives **no value** — it is counted under its reason instead — when its parity is
wrong (the word's own parity or the packet's parity-error flag), its SSM says failure
warning, no computed data or functional test, a BCD digit is not 0-9, a 1553 message is
flagged in error or too short, or the value lies outside the map's ``valid`` range.
"""
from __future__ import annotations

from collections import Counter, defaultdict
from dataclasses import dataclass

import numpy as np

from solver_core.telemetry import arinc429, ms1553
from solver_core.telemetry.accelerometers import Decimator, analog_counts
from solver_core.telemetry.air_data import AirDataAssembler
from solver_core.telemetry.ch10_stream import PACKET_TYPES, Ch10Error, RawPacket, parse_packet
from solver_core.telemetry.clock import Ch10Clock, tmats_year
from solver_core.telemetry.telemetry_map import ArincSource, Ms1553Source, TelemetryMap

__all__ = ["Ch10Decoder", "AccelBlock", "REASONS"]

#: Refusal reasons, in the order the summary lists them.
REASONS = ("parity", "format error", "failure warning", "no computed data", "functional test",
           "bad BCD digit", "1553 message error", "1553 word missing",
           "1553 time stamp not in counter format", "out of range")
_MASK48 = (1 << 48) - 1


@dataclass(frozen=True)
class AccelBlock:
    """Published samples of one accelerometer: times (ns, int64) and acceleration (m/s²)."""

    name: str
    times_ns: np.ndarray
    values: np.ndarray


@dataclass
class _AccelGroup:
    accelerometers: list
    columns: np.ndarray
    scales: np.ndarray
    offsets: np.ndarray
    step_ns: float
    decimator: Decimator
    next_ns: int | None = None


class Ch10Decoder:
    """Decode packets with a :class:`TelemetryMap`; ``year`` (with ``year_source``, e.g.
    "option --year") overrides the TMATS record's year for day-format time packets."""

    def __init__(self, telemetry_map: TelemetryMap, *, year: int | None = None,
                 year_source: str = "option", where: str = "Chapter 10 data"):
        self.map, self.where = telemetry_map, where
        self.clock = Ch10Clock(telemetry_map.max_gap_s, telemetry_map.jump_tolerance_s)
        self._year_given = year is not None
        if year is not None:
            self.clock.set_year(year, year_source)       # ValueError outside clock.YEARS
        self.air = AirDataAssembler(telemetry_map)
        self.packets: Counter = Counter()
        self.untimed_packets = 0
        self.values: Counter = Counter()
        self.refused: dict[str, Counter] = defaultdict(Counter)
        self.words_seen: Counter = Counter()        # per quantity, valid or not
        self.other_words = 0
        self.words = 0                               # ARINC 429 and 1553 words read
        self.empty_1553 = 0                          # 1553 messages without a command word
        self.analog_breaks = 0                       # analog packets not following on
        self.other_channels: Counter = Counter()
        self.analog_problems: Counter = Counter()
        self.steps = 0
        self.first_ns: int | None = None
        self.latest_packet_ns: int | None = None
        self.last_ns: int | None = None
        self.bytes = 0
        self._arinc_labels: dict[int, dict[int, list]] = defaultdict(lambda: defaultdict(list))
        self._ms1553: dict[int, list] = defaultdict(list)
        for q in telemetry_map.quantities.values():
            if isinstance(q.source, ArincSource):
                self._arinc_labels[q.source.channel_id][q.source.label].append(q)
            else:
                self._ms1553[q.source.channel_id].append(q)
        # the step quantity last among those of one 1553 message (they share its time)
        for items in self._ms1553.values():
            items.sort(key=lambda q: q.name == telemetry_map.step_quantity)
        self.accel_samples: Counter = Counter()
        self.accel_published: Counter = Counter()
        # accelerometers of one channel, rate and decimation are filtered as one 2-D stream
        self._accel_groups: dict[int, list[_AccelGroup]] = defaultdict(list)
        keyed = defaultdict(list)
        for a in telemetry_map.accelerometers:
            keyed[(a.channel_id, a.sample_rate_hz, a.decimation)].append(a)
        for (channel, rate, factor), accels in keyed.items():
            self._accel_groups[channel].append(_AccelGroup(
                accels, np.array([a.subchannel - 1 for a in accels]),
                np.array([a.scale for a in accels]), np.array([a.offset for a in accels]),
                1e9 / rate, Decimator(factor)))

    # -- packets ---------------------------------------------------------------------------
    def feed(self, raw: RawPacket) -> list:
        """Decode one checked packet; the air-data steps and accelerometer blocks it gives, in
        time order per kind. Raises :class:`Ch10Error` for a packet pychapter10 cannot read
        or a time packet that cannot be dated."""
        self.bytes += len(raw.data)
        kind = PACKET_TYPES.get(raw.data_type)
        self.packets[kind or f"type 0x{raw.data_type:02X}"] += 1
        if kind is None:
            return []
        if raw.data_type == 0x01:
            return self._tmats(raw)
        if raw.data_type == 0x11:
            if raw.channel_id == self.map.time_channel:
                self._time(raw)
            else:
                self.other_channels[raw.channel_id] += 1
            return []
        handlers = {0x38: (self._arinc_labels, self._arinc429),
                    0x19: (self._ms1553, self._1553), 0x21: (self._accel_groups, self._analog)}
        table, handler = handlers[raw.data_type]
        if raw.channel_id not in table:
            self.other_channels[raw.channel_id] += 1
            return []
        packet_ns = self.clock.time_ns(raw.rtc)
        if packet_ns is None:
            self.untimed_packets += 1
            return []
        self.clock.check_silence(packet_ns, raw.offset)
        self.latest_packet_ns = packet_ns
        packet = parse_packet(raw, self.where)
        try:
            return handler(raw, packet, packet_ns)
        except Ch10Error:
            raise
        except Exception as exc:    # anything a damaged body makes pychapter10 or numpy raise
            raise Ch10Error(f"{self.where}: byte offset {raw.offset}: packet type "
                            f"0x{raw.data_type:02X} on channel {raw.channel_id} cannot be "
                            f"decoded: {type(exc).__name__}: {exc}", raw.offset) from None

    def _tmats(self, raw: RawPacket) -> list:
        if not self._year_given:
            packet = parse_packet(raw, self.where)
            year = tmats_year(packet.data)
            if year is not None:
                try:
                    self.clock.set_year(year, "TMATS G\\OD")
                except ValueError as exc:
                    raise Ch10Error(f"{self.where}: byte offset {raw.offset}: TMATS: {exc}",
                                    raw.offset) from None
        return []

    def _time(self, raw: RawPacket) -> None:
        packet = parse_packet(raw, self.where)
        try:
            self.clock.on_time_packet(packet, raw.offset)
        except Exception as exc:    # ValueError of a date that is none, OverflowError...
            raise Ch10Error(f"{self.where}: byte offset {raw.offset}: time packet: {exc}",
                            raw.offset) from None

    def _seen(self, time_ns: int) -> None:
        if self.first_ns is None or time_ns < self.first_ns:
            self.first_ns = time_ns
        if self.last_ns is None or time_ns > self.last_ns:
            self.last_ns = time_ns

    def _offer(self, q, time_ns: int, value: float, out: list) -> None:
        """A decoded value (map unit): range check, then into the step assembler."""
        lo, hi = q.valid
        if not lo <= value <= hi:
            self.refused[q.name]["out of range"] += 1
            return
        self.values[q.name] += 1
        step = self.air.accept(q.name, time_ns, self.air.to_si(q.name, value))
        if step is not None:
            self.steps += 1
            self._seen(time_ns)
            out.append(step)

    def _arinc429(self, raw, packet, packet_ns: int) -> list:
        # pychapter10 reads as many words as the channel-specific word says: that count must
        # fill the data length (4-byte CSDW, 8 bytes a word) or words would vanish or be read
        # from filler
        if packet.data_length != 4 + 8 * packet.count:
            raise Ch10Error(f"{self.where}: byte offset {raw.offset}: ARINC 429 packet: word "
                            f"count {packet.count} does not fill its data length "
                            f"{packet.data_length} (4 + 8 per word)", raw.offset)
        messages = list(packet)
        self.words += len(messages)
        out: list = []
        by_label = self._arinc_labels[raw.channel_id]
        ticks = 0
        for m in messages:
            ticks += m.gap_time
            word = int.from_bytes(m.data[:4], "little")
            quantities = by_label.get(arinc429.word_label(word))
            matched = False
            for q in quantities or ():
                src = q.source
                if (src.bus is not None and m.bus != src.bus) or \
                        (src.sdi is not None and (word >> 8) & 0x3 != src.sdi):
                    continue
                matched = True
                self.words_seen[q.name] += 1
                if m.parity_error or not arinc429.word_parity_ok(word):
                    self.refused[q.name]["parity"] += 1
                    continue
                if m.format_error:
                    self.refused[q.name]["format error"] += 1
                    continue
                ssm = (word >> 29) & 0x3
                if src.encoding == "bnr":
                    reason = arinc429.SSM_REASONS_BNR.get(ssm)
                    value = None if reason else arinc429.word_bnr(word, src.significant_bits,
                                                                  src.range_)
                else:
                    reason = arinc429.SSM_REASONS_BCD.get(ssm)
                    value = None if reason else arinc429.word_bcd(word, src.digits,
                                                                  src.resolution)
                    if value is None and not reason:
                        reason = "bad BCD digit"
                if reason:
                    self.refused[q.name][reason] += 1
                    continue
                self._offer(q, packet_ns + ticks * 100, value, out)
            if not matched:
                self.other_words += 1
        return out

    def _1553(self, raw, packet, packet_ns: int) -> list:
        messages = list(packet)
        body = 4 + sum(ms1553.IPH_BYTES + m.length + m.length % 2 for m in messages)
        if len(messages) != packet.count or body != packet.data_length:
            raise Ch10Error(f"{self.where}: byte offset {raw.offset}: 1553 packet: "
                            f"{len(messages)} messages of {body - 4} bytes where the packet "
                            f"says {packet.count} in {packet.data_length - 4}", raw.offset)
        out: list = []
        wanted = self._ms1553[raw.channel_id]
        for m in messages:
            found = ms1553.data_words(m)
            self.words += len(m.data) // 2
            if found is None:
                self.empty_1553 += 1
                continue
            command, data = found
            error = ms1553.message_error(m)
            for q in wanted:
                src: Ms1553Source = q.source
                if (command.rt, command.subaddress, command.transmit) != \
                        (src.rt, src.subaddress, src.transmit):
                    continue
                self.words_seen[q.name] += 1
                if error:
                    self.refused[q.name]["1553 message error"] += 1
                    continue
                if src.word > len(data):
                    self.refused[q.name]["1553 word missing"] += 1
                    continue
                if packet.ipts_source:
                    # the time stamp is in the secondary header's format, which is not read
                    self.refused[q.name]["1553 time stamp not in counter format"] += 1
                    continue
                count = int(data[src.word - 1])
                if src.encoding == "twos_complement" and count >= 0x8000:
                    count -= 0x10000
                self._offer(q, self.clock.time_ns(int(m.ipts) & _MASK48), count * src.lsb, out)
        return out

    def _analog(self, raw, packet, packet_ns: int) -> list:
        try:
            counts = analog_counts(packet)
        except ValueError as exc:
            self.analog_problems[f"channel {raw.channel_id}: {exc}"] += 1
            return []
        out: list = []
        n = counts.shape[0]
        for group in self._accel_groups[raw.channel_id]:
            accels = [a for a in group.accelerometers if a.subchannel <= counts.shape[1]]
            for a in group.accelerometers:
                if a.subchannel > counts.shape[1]:
                    self.analog_problems[f"{a.name}: channel {a.channel_id} has no "
                                         f"subchannel {a.subchannel}"] += 1
            if len(accels) < len(group.accelerometers):
                continue        # a group is filtered together: all its columns or none
            if packet.data_overflow_error or (
                    group.next_ns is not None and abs(packet_ns - group.next_ns) > group.step_ns / 2):
                # samples lost (or the recorder says it overflowed): filtering across the
                # break would mix both sides, so the filter starts again
                self.analog_breaks += 1
                group.decimator = Decimator(group.decimator.factor)
            group.next_ns = packet_ns + int(round(n * group.step_ns))
            times = packet_ns + np.rint(np.arange(n) * group.step_ns).astype(np.int64)
            values = counts[:, group.columns] * group.scales + group.offsets
            t_out, v_out = group.decimator.push(times, values)
            for j, a in enumerate(accels):
                self.accel_samples[a.name] += n
                if len(t_out):
                    self.accel_published[a.name] += len(t_out)
                    out.append(AccelBlock(a.name, t_out, v_out[:, j]))
            if len(t_out):
                self._seen(int(t_out[0]))
                self._seen(int(t_out[-1]))
        return out

    # -- the end ---------------------------------------------------------------------------
    def missing(self) -> list[str]:
        """Air-data quantities the map names that never came (a word with the label, valid
        or not): the map does not fit the data."""
        out = []
        for q in self.map.quantities.values():
            if not self.words_seen[q.name]:
                src = q.source
                where = (f"ARINC 429 label {src.label_octal} on channel {src.channel_id}"
                         if isinstance(src, ArincSource) else
                         f"1553 RT {src.rt} subaddress {src.subaddress} on channel "
                         f"{src.channel_id}")
                out.append(f"{q.name} ({where})")
        return out

    def missing_accelerometers(self) -> list[str]:
        """Accelerometers the map names that never came (a recording may carry none)."""
        out = []
        for a in self.map.accelerometers:
            if not self.accel_samples[a.name]:
                out.append(f"accelerometer {a.name} (analog channel {a.channel_id} subchannel "
                           f"{a.subchannel})")
        return out

    def refused_total(self) -> Counter:
        total: Counter = Counter()
        for c in self.refused.values():
            total.update(c)
        return total

    def summary_lines(self) -> list[str]:
        """The conversion's summary: packets, time span and time source, values and refused
        words per quantity by reason, density rules, accelerometer samples."""
        from solver_core.telemetry.clock import _iso

        lines = []
        kinds = ", ".join(f"{k} {n}" for k, n in sorted(self.packets.items()))
        lines.append(f"packets: {sum(self.packets.values())} ({kinds}); {self.bytes} bytes")
        if self.untimed_packets:
            lines.append(f"packets before the first time packet (no time, not used): "
                         f"{self.untimed_packets}")
        if self.other_channels:
            lines.append("channels not in the map (skipped): " + ", ".join(
                f"{c} ({n} packets)" for c, n in sorted(self.other_channels.items())))
        if self.first_ns is not None:
            span = (self.last_ns - self.first_ns) / 1e9
            lines.append(f"time: {_iso(self.first_ns)} to {_iso(self.last_ns)} ({span:.3f} s); "
                         f"{self.clock.time_packets} time packets; {self.clock.year_text()}")
        else:
            lines.append(f"time: no value was timed; {self.clock.time_packets} time packets")
        if self.clock.invalid_time_packets:
            lines.append(f"time packets marked invalid (not used): "
                         f"{self.clock.invalid_time_packets}")
        events = self.clock.events
        lines.append("time gaps and jumps: " + ("none" if not events else f"{len(events)}"))
        lines.extend(f"  {e.kind}: {e.text}" for e in events)
        for q in self.map.quantities.values():
            refused = self.refused[q.name]
            why = ", ".join(f"{r} {refused[r]}" for r in REASONS if refused[r])
            lines.append(f"{q.name}: {self.values[q.name]} values; refused "
                         f"{sum(refused.values())}" + (f" ({why})" if why else ""))
        if self.other_words:
            lines.append(f"ARINC 429 words of other labels, buses or SDIs: {self.other_words}")
        rules = self.air.rules
        lines.append(f"steps: {self.steps}; density from static pressure "
                     f"{rules['static pressure']}, from pressure altitude "
                     f"{rules['pressure altitude']}, none {rules['none']}")
        for a in self.map.accelerometers:
            lines.append(f"accelerometer {a.name}: {self.accel_samples[a.name]} samples at "
                         f"{a.sample_rate_hz:g} Hz -> {self.accel_published[a.name]} published "
                         f"at {a.publish_rate_hz:g} Hz")
        if self.analog_breaks:
            lines.append(f"analog packets not following on from the previous one (lost samples "
                         f"or overflow; the filter restarted): {self.analog_breaks}")
        if self.empty_1553:
            lines.append(f"1553 messages without a command word: {self.empty_1553}")
        for text, n in sorted(self.analog_problems.items()):
            lines.append(f"analog packets not used: {text} ({n})")
        return lines
