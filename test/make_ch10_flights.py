"""The bundled Chapter 10 recordings of test/data/ch10/ and their truth bags — generated
deliberately by hand, never by the tests (they only check that this gives the same bytes).

    python test/make_ch10_flights.py            # every flight
    python test/make_ch10_flights.py climb ...  # some

Every flight is the air-data computer of a flight of :data:`flutter_ros.make_flights.FLIGHTS`
on a standard day, recorded as IRIG 106 Chapter 10 with :mod:`telemetry_encoder` (written
from the standards, independent of the decoder in ``solver_core.telemetry``): a TMATS setup
record, a time packet each whole second, and one air-data frame each 100 ms from 1 s after
the start (2026-07-14 10:00:00 UTC). A frame is four ARINC 429 words (ARINC 706 labels 203,
213, 217, 205, one packet per frame) or one MIL-STD-1553 message (RT 5, transmit,
subaddress 2, four data words); accel_12km adds four accelerometers at 2 kHz. The truth bag
of an undamaged flight holds what a decoder following the telemetry map must publish:
one step per Mach word at that word's time. test/data/ch10/README.md lists the content.
"""
from __future__ import annotations

import argparse
import calendar
import sys
from dataclasses import dataclass, field
from datetime import datetime, timedelta
from pathlib import Path

import numpy as np

# beside this file: on sys.path when run as a script and under pytest (rootdir conftest)
import telemetry_encoder as enc

__all__ = ["FLIGHTS", "Ch10Flight", "Generated", "OUT_DIR", "START", "START_NS", "RTC0",
           "ARINC_LABELS", "MS1553_WORDS", "DAMAGE", "MISSING_TIME_S", "accelerometer_counts",
           "generate", "write", "main"]

REPO = Path(__file__).resolve().parent.parent
OUT_DIR = REPO / "test" / "data" / "ch10"

#: The recordings' start (UTC; the time packets carry it naive).
START = datetime(2026, 7, 14, 10, 0, 0)
#: START as bag time: ns since the Unix epoch.
START_NS = calendar.timegm(START.timetuple()) * 1_000_000_000
#: The relative time counter at START: arbitrary and far from 0, so a decoder cannot take
#: the counter for time since the start; far from the 48-bit wrap (2**48 counts = 326 days).
RTC0 = 0x0012_3456_7890
FIRST_FRAME_S = 1
FRAME_HZ = 10
FRAME_RTC = enc.RTC_HZ // FRAME_HZ
NS_PER_RTC = 100
#: The map's max_age_s, ns.
MAX_AGE_NS = 250_000_000

EARTH_RADIUS = 6356766.0          # m, the 1976 standard atmosphere's r0
FT = 0.3048                       # m
INHG = 3386.389                   # Pa
R_AIR = 8.31432 / 0.0289644       # J/(kg K), the 1976 standard's R*/M

#: ARINC 706 labels: quantity -> (octal label, significant bits, range), in the order a
#: frame sends them (the Mach word last: a step is complete when it arrives).
ARINC_LABELS = {
    "pressure_altitude": ("203", 17, 131072.0),     # ft
    "static_air_temperature": ("213", 11, 512.0),   # degC
    "static_pressure": ("217", 16, 64.0),           # inHg
    "mach": ("205", 16, 4.096),                     # 1
}
ARINC_CHANNEL = 3
#: The 1553 message: quantity -> (1-based data word, signed, lsb in the unit of
#: config/telemetry/air_data_ms1553.yaml: 1, ft, degC, hPa).
MS1553_WORDS = {
    "mach": (1, False, 2.0 ** -14),
    "pressure_altitude": (2, True, 4.0),
    "static_air_temperature": (3, True, 0.125),
    "static_pressure": (4, False, 0.02),
}
MS1553_CHANNEL, MS1553_RT, MS1553_SUBADDRESS = 5, 5, 2
#: GAP1 of the 1553 block (0.1 us): the terminal's response time, 4 us.
MS1553_GAP1 = 40
ANALOG_CHANNEL = 16
ACCEL_RATE_HZ = 2000
ACCEL_SCALE = 0.01                # m/s^2 per count, as in the map
#: Per accelerometer (tip_front, tip_rear, mid_front, mid_rear): amplitudes (m/s^2) and
#: phases (rad) of a 6.2 Hz and a 17.5 Hz sine; noise is N(0, ACCEL_NOISE) from ACCEL_SEED.
ACCEL_SINES = ((3.0, 0.0, 1.2, 0.5), (2.5, 0.9, 1.8, 2.1), (1.5, 0.3, 0.6, 1.0),
               (1.2, 1.7, 0.9, 2.8))
ACCEL_FREQUENCIES_HZ = (6.2, 17.5)
ACCEL_NOISE = 0.05
ACCEL_SEED = 20260714

#: The damaged flight's refused words: reason -> (quantity, frames), disjoint frames and
#: none in the last (truncated) frame.
DAMAGE = {
    "failure_warning": ("mach", tuple(range(20, 23))),
    "no_computed_data": ("pressure_altitude", tuple(range(30, 35))),
    "functional_test": ("static_pressure", (70, 71)),
    "parity": ("static_air_temperature", tuple(range(80, 84))),
}
_DAMAGE_SSM = {"failure_warning": enc.SSM_FAILURE_WARNING,
               "no_computed_data": enc.SSM_NO_COMPUTED_DATA,
               "functional_test": enc.SSM_FUNCTIONAL_TEST}
#: The whole second (s after START) whose time packet the damaged flight lacks.
MISSING_TIME_S = 6


@dataclass(frozen=True)
class Ch10Flight:
    """A recording: a profile of :data:`flutter_ros.make_flights.FLIGHTS`, its source
    (``arinc429`` or ``ms1553``), the time packets' date format (0 IRIG day, 1 month and
    year), the data type version, the data checksum of the data packets (0 none, 2 16-bit),
    ``duration`` (s) when shorter than the profile's."""

    name: str
    profile: str
    source: str
    date_format: int
    header_version: int = 0x07
    checksum: int = 0
    accelerometers: bool = False
    duration: float | None = None
    damaged: bool = False


FLIGHTS = {f.name: f for f in (
    Ch10Flight("accel_12km", "accel_12km", "arinc429", 0, checksum=2, accelerometers=True),
    Ch10Flight("climb", "climb", "ms1553", 1, header_version=0x08),
    Ch10Flight("leave_table", "leave_table", "arinc429", 0),
    Ch10Flight("density_dropout", "density_dropout", "arinc429", 0),
    Ch10Flight("damaged", "accel_12km", "arinc429", 0, checksum=2, duration=10.0, damaged=True),
)}


@dataclass
class Generated:
    """A generated recording: its bytes, truth messages (for the damaged flight: of the
    packets that are whole in the file; not bundled as a bag) and what README.md reports
    (packets per (channel, data type) as written, refused words per reason, the truncated
    packet's byte offset, length and bytes kept)."""

    data: bytes
    truth: list
    packets: dict = field(default_factory=dict)
    refused: dict = field(default_factory=dict)
    truncated_at: int | None = None
    truncated_length: int | None = None
    truncated_keep: int | None = None
    frames: int = 0


def accelerometer_counts(n_samples: int) -> np.ndarray:
    """The accelerometers' recorded counts (n_samples, 4) int16 at 2 kHz from the first
    frame: sample n at n / 2000 s; acceleration = 0.01 m/s^2 * count."""
    t = np.arange(n_samples) / ACCEL_RATE_HZ
    noise = np.random.default_rng(ACCEL_SEED).normal(0.0, ACCEL_NOISE, size=(n_samples, 4))
    f1, f2 = ACCEL_FREQUENCIES_HZ
    out = np.empty((n_samples, 4), dtype=np.int16)
    for c, (a1, p1, a2, p2) in enumerate(ACCEL_SINES):
        x = a1 * np.sin(2 * np.pi * f1 * t + p1) + a2 * np.sin(2 * np.pi * f2 * t + p2) + noise[:, c]
        out[:, c] = np.rint(x / ACCEL_SCALE).astype(np.int16)
    return out


def air_data(h: float, mach: float) -> dict[str, float]:
    """The standard-day air-data computer at geometric altitude ``h`` (m): Mach, pressure
    altitude (ft, = geopotential altitude), static air temperature (degC), static pressure
    (inHg and hPa)."""
    from solver_core.flutter import standard_atmosphere

    T, p, _, _ = standard_atmosphere(h)
    H = EARTH_RADIUS * h / (EARTH_RADIUS + h)
    return {"mach": float(mach), "pressure_altitude": H / FT,
            "static_air_temperature": T - 273.15, "static_pressure_inhg": p / INHG,
            "static_pressure_hpa": p / 100.0}


def tmats_text(flight: Ch10Flight) -> str:
    """A small TMATS (G and R groups) naming the flight's channels. G\\OD gives the year
    that IRIG day format time packets lack."""
    release = {0x07: "15", 0x08: "17"}[flight.header_version]
    channels = [(1, "TIME", "TIMEIN")]
    if flight.source == "arinc429":
        channels.append((ARINC_CHANNEL, "ADC429", "429IN"))
    else:
        channels.append((MS1553_CHANNEL, "ADC1553", "1553IN"))
    if flight.accelerometers:
        channels.append((ANALOG_CHANNEL, "ACCEL", "ANAIN"))
    lines = [f"G\\PN:flutter_ros {flight.name}", f"G\\106:{release}",
             f"G\\OD:{START:%m-%d-%Y}", "G\\DSI\\N:1", "G\\DSI-1:REC", "G\\DST-1:STO",
             "G\\COM:synthetic air data, test/make_ch10_flights.py", "R-1\\ID:REC",
             f"R-1\\N:{len(channels)}"]
    for i, (ch, dsi, cdt) in enumerate(channels, 1):
        lines += [f"R-1\\TK1-{i}:{ch}", f"R-1\\DSI-{i}:{dsi}", f"R-1\\CHE-{i}:T",
                  f"R-1\\CDT-{i}:{cdt}"]
        if cdt == "ANAIN":
            lines.append(f"R-1\\ACH\\N-{i}:4")
    return "".join(line + ";\r\n" for line in lines)


class _Truth:
    """The map's step rule: newest valid value and its time (ns) per quantity; one step
    per valid Mach word."""

    def __init__(self):
        self.newest: dict[str, tuple[int, float]] = {}
        self.steps: list[tuple[int, dict[str, float]]] = []

    def fresh(self, name: str, ns: int) -> float | None:
        if name not in self.newest or ns - self.newest[name][0] > MAX_AGE_NS:
            return None
        return self.newest[name][1]

    def word(self, name: str, ns: int, value: float, *, pressure_pa: float | None = None):
        """A valid word: ``value`` quantised in its unit; static pressure as Pa."""
        self.newest[name] = (ns, pressure_pa if name == "static_pressure" else value)
        if name != "mach":
            return
        step = {}
        T, p = self.fresh("static_air_temperature", ns), self.fresh("static_pressure", ns)
        if T is not None and p is not None:
            step["density"] = p / (R_AIR * (T + 273.15))
        alt = self.fresh("pressure_altitude", ns)
        if alt is not None:
            step["altitude"] = alt * FT
        step["mach"] = value
        self.steps.append((ns, step))

    def messages(self):
        from flutter_ros.bags import FLOAT64, BagMessage, encode, typestore
        from flutter_ros.replay import INPUT_TOPICS

        Float64 = typestore().types[FLOAT64]
        out = []
        for ns, step in self.steps:
            for name in ("density", "altitude", "mach"):
                if name in step:
                    out.append(BagMessage(INPUT_TOPICS[name], FLOAT64, ns,
                                          encode(Float64(data=step[name]), FLOAT64)))
        return out


def _frame_words_arinc(values, k, flight, truth, ns0, refused):
    """(word, gap) of frame ``k`` and the truth's words; ``ns0`` the frame's start (ns)."""
    from flutter_ros.make_flights import FLIGHTS as PROFILES

    gap = PROFILES[flight.profile].density_gap
    t = k / FRAME_HZ
    words = []
    for name, (label, bits, range_) in ARINC_LABELS.items():
        if name == "static_air_temperature" and gap and gap[0] <= t < gap[1]:
            continue                              # the sensor is silent: no word at all
        value = values["static_pressure_inhg" if name == "static_pressure" else name]
        ssm, parity_ok = enc.SSM_NORMAL, True
        if flight.damaged:
            for reason, (quantity, frames) in DAMAGE.items():
                if quantity == name and k in frames:
                    refused[reason] = refused.get(reason, 0) + 1
                    if reason == "parity":
                        parity_ok = False
                    else:
                        ssm = _DAMAGE_SSM[reason]
        words.append((enc.bnr_word(label, value, bits, range_, ssm=ssm, parity_ok=parity_ok),
                      0 if not words else enc.ARINC_LOW_SPEED_GAP))
        ns = ns0 + (len(words) - 1) * enc.ARINC_LOW_SPEED_GAP * NS_PER_RTC
        if ssm == enc.SSM_NORMAL and parity_ok:
            q = enc.bnr_count(value, bits, range_) * enc.bnr_lsb(bits, range_)
            truth.word(name, ns, q, pressure_pa=q * INHG)
    return words


def _frame_words_1553(values, truth, ns):
    """The bus words of a frame's message (command, status, data) and the truth's words;
    ``ns`` the message's time."""
    data, quantised = [], {}
    for name, (index, signed, lsb) in sorted(MS1553_WORDS.items(), key=lambda kv: kv[1][0]):
        value = values["static_pressure_hpa" if name == "static_pressure" else name]
        data.append(enc.data_word(value, lsb, signed=signed))
        quantised[name] = enc.data_word_count(value, lsb, signed=signed) * lsb
    # the whole message has one time: the Mach that makes the step comes last
    for name in sorted(quantised, key=lambda name: name == "mach"):
        truth.word(name, ns, quantised[name], pressure_pa=quantised[name] * 100.0)
    return [enc.command_word(MS1553_RT, MS1553_SUBADDRESS, len(data), transmit=True),
            enc.status_word(MS1553_RT)] + data


def generate(flight: Ch10Flight) -> Generated:
    """The flight's recording (bytes) and truth, deterministically."""
    from flutter_ros.make_flights import FLIGHTS as PROFILES

    profile = PROFILES[flight.profile]
    duration = profile.duration if flight.duration is None else flight.duration
    steps = np.arange(int(round(duration * FRAME_HZ)) + 1)
    t = steps / FRAME_HZ
    machs, altitudes = profile.mach(t), profile.altitude(t)
    n = len(steps)

    rec = enc.Recorder(flight.header_version)
    rec.tmats(tmats_text(flight), rtc=RTC0, version={0x07: 0x0B, 0x08: 0x0C}[flight.header_version])
    truth = _Truth()
    refused: dict[str, int] = {}
    accel = accelerometer_counts(n * ACCEL_RATE_HZ // FRAME_HZ) if flight.accelerometers else None
    per_frame = ACCEL_RATE_HZ // FRAME_HZ
    next_second = 0
    for k in range(n):
        offset = FIRST_FRAME_S * enc.RTC_HZ + k * FRAME_RTC       # counts since START
        while next_second * enc.RTC_HZ <= offset:
            if not (flight.damaged and next_second == MISSING_TIME_S):
                rec.time(START + timedelta(seconds=next_second),
                         rtc=RTC0 + next_second * enc.RTC_HZ, date_format=flight.date_format)
            next_second += 1
        rtc, ns = RTC0 + offset, START_NS + offset * NS_PER_RTC
        values = air_data(float(altitudes[k]), float(machs[k]))
        if flight.source == "arinc429":
            words = _frame_words_arinc(values, k, flight, truth, ns, refused)
            rec.arinc429(words, rtc=rtc, channel_id=ARINC_CHANNEL, checksum=flight.checksum)
        else:
            words = _frame_words_1553(values, truth, ns)
            rec.ms1553([(rtc, words)], rtc=rtc, channel_id=MS1553_CHANNEL,
                       gap_time=MS1553_GAP1, checksum=flight.checksum)
        if accel is not None:
            rec.analog(accel[k * per_frame:(k + 1) * per_frame], rtc=rtc,
                       channel_id=ANALOG_CHANNEL, checksum=flight.checksum)

    packets: dict[tuple[int, int], int] = {}
    for raw in rec.packets:
        key = (int.from_bytes(raw[2:4], "little"), raw[15])
        packets[key] = packets.get(key, 0) + 1
    data = rec.data()
    messages = truth.messages()
    out = Generated(data, messages, packets, refused, frames=n)
    if flight.damaged:
        last_frame_ns = START_NS + (FIRST_FRAME_S * enc.RTC_HZ + (n - 1) * FRAME_RTC) * NS_PER_RTC
        out.truth = [m for m in messages if m.timestamp < last_frame_ns]
        # the recorder stopped while writing its last packet: half of it reached the file
        last = rec.packets[-1]
        out.truncated_at = len(data) - len(last)
        out.truncated_length = len(last)
        out.truncated_keep = len(last) // 2
        out.data = data[:out.truncated_at + out.truncated_keep]
    return out


def write(flight: Ch10Flight, directory: Path = OUT_DIR) -> Generated:
    """Write ``<name>.c10`` and (undamaged) the truth bag ``<name>_truth`` (mcap)."""
    from flutter_ros.bags import write_bag

    g = generate(flight)
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    (directory / f"{flight.name}.c10").write_bytes(g.data)
    if not flight.damaged:
        write_bag(directory / f"{flight.name}_truth", g.truth, storage="mcap", overwrite=True)
    return g


def summary(flight: Ch10Flight, g: Generated) -> str:
    """What README.md reports of the flight."""
    names = {enc.TYPE_TMATS: "TMATS", enc.TYPE_TIME: "time", enc.TYPE_ARINC429: "ARINC 429",
             enc.TYPE_MS1553: "1553", enc.TYPE_ANALOG: "analog"}
    parts = [f"{flight.name}: {len(g.data)} bytes, {g.frames} frames"]
    parts += [f"  channel {ch:2} {names[t]} (0x{t:02x}): {c} packet{'s' * (c != 1)}"
              for (ch, t), c in sorted(g.packets.items())]
    from flutter_ros.bags import air_data_steps
    from flutter_ros.replay import INPUT_TOPICS

    steps = air_data_steps(g.truth, INPUT_TOPICS)
    lacking = {name: sum(name not in s.values for s in steps) for name in ("altitude", "density")}
    parts.append(f"  truth{' (not bundled)' * flight.damaged}: {len(g.truth)} messages, "
                 f"{len(steps)} steps, " + ", ".join(f"{c} without {q}" for q, c in lacking.items()))
    if g.refused:
        parts.append("  refused words: " + ", ".join(f"{r} {c}" for r, c in g.refused.items()))
    if g.truncated_at is not None:
        parts.append(f"  last packet ({g.truncated_length} bytes) at byte {g.truncated_at}: "
                     f"{g.truncated_keep} bytes of it in the file")
    return "\n".join(parts)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python test/make_ch10_flights.py",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("names", nargs="*", help=f"flights (default all: {', '.join(FLIGHTS)})")
    args = parser.parse_args(argv)
    for name in args.names:
        if name not in FLIGHTS:
            print(f"make_ch10_flights: unknown flight {name!r}; known: {', '.join(FLIGHTS)}",
                  file=sys.stderr)
            return 2
    for name in args.names or FLIGHTS:
        print(summary(FLIGHTS[name], write(FLIGHTS[name])))
    return 0


if __name__ == "__main__":
    sys.exit(main())
