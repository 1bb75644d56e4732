"""Chapter 10 decoding (solver_core.telemetry, issue 17) against references from outside it.

The bundled recordings test/data/ch10/*.c10 and their truth bags were made by
test/make_ch10_flights.py with test/telemetry_encoder.py: pychapter10's packet classes and
an ARINC 429 word encoder written from the standard's bit layout, never the decoder run
backwards. The references here are that encoder's inputs (the flight profile's values
before quantisation), words worked out by hand from the standard's layout, the formula
rho = p / (R T), and closed-form sines through the accelerometer filter.
"""
from __future__ import annotations

import io
import math
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "test"))

import make_ch10_flights as flights  # noqa: E402
import telemetry_encoder as enc  # noqa: E402

from solver_core.telemetry import arinc429  # noqa: E402
from solver_core.telemetry.ch10_stream import Ch10Error, iter_packets  # noqa: E402
from solver_core.telemetry.decoder import Ch10Decoder  # noqa: E402
from solver_core.telemetry.telemetry_map import MapError, load_map, parse_map  # noqa: E402

CH10 = REPO / "test" / "data" / "ch10"
ARINC_MAP = REPO / "config" / "telemetry" / "air_data_arinc429.yaml"
MS1553_MAP = REPO / "config" / "telemetry" / "air_data_ms1553.yaml"
MAPS = {"accel_12km": ARINC_MAP, "climb": MS1553_MAP, "leave_table": ARINC_MAP,
        "density_dropout": ARINC_MAP, "damaged": ARINC_MAP}
R_AIR = 8.31432 / 0.0289644


def decode_file(path, map_path, **kwargs):
    """(decoder, steps, accelerometer blocks, values accepted per quantity, damage or None)."""
    decoder = Ch10Decoder(load_map(map_path), **kwargs)
    accepted = {}
    accept = decoder.air.accept

    def recording(quantity, time_ns, value):
        accepted.setdefault(quantity, []).append((time_ns, value))
        return accept(quantity, time_ns, value)

    decoder.air.accept = recording
    steps, blocks, damage = [], [], None
    with open(path, "rb") as stream:
        try:
            for raw in iter_packets(stream, Path(path).name):
                for item in decoder.feed(raw):
                    (steps if hasattr(item, "values") and isinstance(item.values, dict)
                     else blocks).append(item)
        except Ch10Error as exc:
            damage = exc
    return decoder, steps, blocks, accepted, damage


# -- ARINC 429 words worked by hand from the standard's bit layout --------------------------

def test_bnr_mach_word_by_hand():
    """Mach 0.8 on label 205 (16 bits, range 4.096): label 205 = 10 000 101 -> reversed low
    byte 0xA1; count 0.8 / 6.25e-5 = 12800 = 0x3200 at bits 12-27; SSM 11; eight ones, so
    the parity bit is set: 0xE32000A1."""
    word = np.array([0xE32000A1], dtype=np.uint32)
    assert arinc429.label_of(word)[0] == 0o205
    assert arinc429.ssm_of(word)[0] == 0b11 and arinc429.parity_ok(word)[0]
    assert arinc429.bnr_values(word, 16, 4.096)[0] == pytest.approx(0.8, abs=1e-15)
    assert not arinc429.parity_ok(np.array([0x632000A1], dtype=np.uint32))[0]


def test_bnr_negative_temperature_word_by_hand():
    """-56.5 degC on label 213 (11 bits, 0.25 degC): count -226, 12-bit two's complement
    0xF1E at bits 17-28; label 213 = 10 001 011 -> 0xD1; SSM 11; parity set: 0xFE3C00D1
    (the arinc429 package's own encoder writes the same word, and its decoder reads +967.5)."""
    word = np.array([0xFE3C00D1], dtype=np.uint32)
    assert arinc429.label_of(word)[0] == 0o213 and arinc429.parity_ok(word)[0]
    assert arinc429.bnr_values(word, 11, 512.0)[0] == -56.5


def test_bcd_word_by_hand():
    """Five BCD digits 1 2 3 4 5 (the first 3 bits wide) at resolution 0.1: 1234.5; SSM 11
    means minus; a digit above 9 is refused."""
    data = (1 << 26) | (2 << 22) | (3 << 18) | (4 << 14) | (5 << 10)
    words = np.array([data, data | (0b11 << 29), data | (0xA << 10)], dtype=np.uint32)
    values, ok = arinc429.bcd_values(words, 5, 0.1)
    assert values[:2] == pytest.approx([1234.5, -1234.5]) and list(ok) == [True, True, False]


def test_encoder_and_decoder_agree_on_every_bit_pattern_of_a_label():
    """Every 12-bit count of label 213 encoded by the test encoder decodes to count * LSB."""
    lsb = 512.0 / 2 ** 11
    values = np.arange(-2048, 2048) * lsb
    words = np.array([enc.bnr_word("213", v, 11, 512.0) for v in values], dtype=np.uint32)
    assert np.array_equal(arinc429.bnr_values(words, 11, 512.0), values)
    assert arinc429.parity_ok(words).all() and (arinc429.label_of(words) == 0o213).all()
    # the decoder's one-word path equals the array path on every pattern
    assert [arinc429.word_bnr(int(w), 11, 512.0) for w in words] == list(values)
    assert all(arinc429.word_parity_ok(int(w)) and not arinc429.word_parity_ok(int(w) ^ 1 << 31)
               and arinc429.word_label(int(w)) == 0o213 for w in words)


def test_bcd_one_word_path_equals_the_array_path():
    rng = np.random.default_rng(7)
    words = rng.integers(0, 2 ** 32, 5000, dtype=np.uint64).astype(np.uint32)
    for digits in (3, 5):
        values, ok = arinc429.bcd_values(words, digits, 0.01)
        for w, v, good in zip(words.tolist(), values, ok):
            one = arinc429.word_bcd(w, digits, 0.01)
            assert (one is None) == (not good) and (one is None or one == v)


# -- the bundled recordings -------------------------------------------------------------------

def _profile(name):
    from flutter_ros.make_flights import FLIGHTS

    flight = flights.FLIGHTS[name]
    profile = FLIGHTS[flight.profile]
    duration = profile.duration if flight.duration is None else flight.duration
    t = np.arange(int(round(duration * flights.FRAME_HZ)) + 1) / flights.FRAME_HZ
    return t, profile.mach(t), profile.altitude(t)


LSB = {"arinc": {"mach": 4.096 / 2 ** 16, "pressure_altitude": 1.0 * 0.3048,
                 "static_air_temperature": 0.25, "static_pressure": 64.0 / 2 ** 16 * 3386.389},
       "1553": {"mach": 2.0 ** -14, "pressure_altitude": 4 * 0.3048,
                "static_air_temperature": 0.125, "static_pressure": 0.02 * 100.0}}


@pytest.mark.parametrize("name", ["accel_12km", "climb", "leave_table", "density_dropout"])
def test_every_decoded_value_within_one_lsb_of_the_encoded_one(name):
    """Each accepted value (SI) against the air-data computer's value before quantisation
    (the generator's standard day at the profile's altitude), frame by frame."""
    _, steps, _, accepted, damage = decode_file(CH10 / f"{name}.c10", MAPS[name])
    assert damage is None
    t, machs, altitudes = _profile(name)
    lsb = LSB["1553" if name == "climb" else "arinc"]
    frame0 = flights.START_NS + flights.FIRST_FRAME_S * 10 ** 9
    for quantity, samples in accepted.items():
        assert samples, quantity
        for time_ns, value in samples:
            k = int(round((time_ns - frame0) / 1e8 - 0.05))
            truth = flights.air_data(float(altitudes[k]), float(machs[k]))
            expected = {"mach": truth["mach"],
                        "pressure_altitude": truth["pressure_altitude"] * 0.3048,
                        "static_air_temperature": truth["static_air_temperature"] + 273.15,
                        "static_pressure": truth["static_pressure_inhg"] * 3386.389}[quantity]
            assert abs(value - expected) < lsb[quantity], (quantity, k, value, expected)
    assert len(steps) == len(t) and len(accepted["mach"]) == len(t)


@pytest.mark.parametrize("name", ["accel_12km", "climb", "leave_table", "density_dropout"])
def test_density_within_a_tenth_of_a_percent_of_p_over_RT(name):
    """Density of every step against p / (R T) of the standard day at the profile's altitude
    (quantisation of p and T alone separates them)."""
    from solver_core.flutter import standard_atmosphere

    _, steps, _, _, _ = decode_file(CH10 / f"{name}.c10", MAPS[name])
    _, _, altitudes = _profile(name)
    checked = 0
    for k, step in enumerate(steps):
        if "density" in step.values:
            T, p, rho, _ = standard_atmosphere(float(altitudes[k]))
            assert step.values["density"] == pytest.approx(p / (R_AIR * T), rel=1e-3)
            assert step.density_rule == "static pressure"
            checked += 1
    assert checked >= len(steps) - 30


@pytest.mark.parametrize("name", ["accel_12km", "climb", "leave_table", "density_dropout"])
def test_converted_bag_equals_the_truth_bag(name, tmp_path):
    """ch10-to-bag's air-data messages: the truth bag's topics, bag times and values, exactly
    (the truth bag applies the map's step rule to the encoder's own quantised values)."""
    from flutter_ros.bags import decode, read_bag
    from solver_core.cli import main

    out = tmp_path / f"{name}.mcap"
    assert main(["ch10-to-bag", str(CH10 / f"{name}.c10"), "-o", str(out),
                 "--map", str(MAPS[name])]) == 0
    got = [m for m in read_bag(out) if m.topic.startswith("/air_data/")]
    truth = read_bag(CH10 / f"{name}_truth")
    assert [(m.topic, m.timestamp) for m in got] == [(m.topic, m.timestamp) for m in truth]
    for a, b in zip(got, truth):
        assert decode(a).data == pytest.approx(decode(b).data, rel=1e-13, abs=0.0)


def test_density_dropout_leaves_density_out_once_its_temperature_is_stale():
    """No 213 words from 4 s to 7 s: density is absent once the newest temperature is older
    than max_age_s = 0.25 s, Mach and altitude stay."""
    _, steps, _, _, _ = decode_file(CH10 / "density_dropout.c10", ARINC_MAP)
    frame0 = flights.START_NS + 10 ** 9
    missing = [round((s.time_ns - frame0) / 1e9, 1) for s in steps if "density" not in s.values]
    assert missing[0] == 4.2 and missing[-1] == 6.9 and len(missing) == 28
    assert all({"mach", "altitude"} <= set(s.values) for s in steps)


def test_accelerometers_follow_the_recorded_sines_through_the_filter():
    """The four channels, filtered and decimated 2 kHz -> 200 Hz, against the generator's
    noiseless sines at the published stamps: 6.2 and 17.5 Hz lie in the pass band, so the
    difference is the recorded noise (0.05 m/s^2 rms) after the filter and quantisation."""
    _, _, blocks, _, _ = decode_file(CH10 / "accel_12km.c10", ARINC_MAP)
    frame0 = flights.START_NS + 10 ** 9
    f1, f2 = flights.ACCEL_FREQUENCIES_HZ
    names = [a.name for a in load_map(ARINC_MAP).accelerometers]
    for c, name in enumerate(names):
        times = np.concatenate([b.times_ns for b in blocks if b.name == name])
        values = np.concatenate([b.values for b in blocks if b.name == name])
        assert np.all(np.diff(times) == 5_000_000)
        t = (times - frame0) / 1e9
        a1, p1, a2, p2 = flights.ACCEL_SINES[c]
        sines = a1 * np.sin(2 * np.pi * f1 * t + p1) + a2 * np.sin(2 * np.pi * f2 * t + p2)
        error = values - sines
        assert np.sqrt(np.mean(error ** 2)) < 0.03 and np.max(np.abs(error)) < 0.12, name


def test_the_filter_streams_alike_and_stops_what_would_alias():
    """Blocks of any size give the same output as one block; a 180 Hz sine (aliasing to
    20 Hz at 200 Hz) comes out at least 40 dB down, a 6 Hz one within 0.3 %."""
    from solver_core.telemetry.accelerometers import Decimator

    t_ns = np.arange(20000, dtype=np.int64) * 500_000
    x = np.sin(2 * np.pi * 6.0 * t_ns / 1e9) + np.sin(2 * np.pi * 180.0 * t_ns / 1e9)
    whole = Decimator(10).push(t_ns, x)
    d = Decimator(10)
    parts = [d.push(t_ns[i:i + 137], x[i:i + 137]) for i in range(0, len(x), 137)]
    assert np.array_equal(np.concatenate([p[0] for p in parts]), whole[0])
    assert np.allclose(np.concatenate([p[1] for p in parts]), whole[1], rtol=0, atol=1e-12)
    residual = whole[1] - np.sin(2 * np.pi * 6.0 * whole[0] / 1e9)
    assert np.max(np.abs(residual)) < 0.01 + 0.003


def test_damaged_recording_refusals_by_reason_and_the_missing_time_packet():
    """The damaged flight's refused words (failure warning, no computed data, functional
    test, parity) as the generator counted them, none giving a value; the missing time
    packet reported as a gap; the truncated last packet at its byte offset."""
    generated = flights.generate(flights.FLIGHTS["damaged"])
    decoder, steps, _, accepted, damage = decode_file(CH10 / "damaged.c10", ARINC_MAP)
    by_reason = decoder.refused_total()
    expected = {k.replace("_", " "): v for k, v in generated.refused.items()}
    assert dict(by_reason) == expected
    assert sum(len(v) for v in accepted.values()) + sum(by_reason.values()) == \
        4 * (generated.frames - 1)       # the last frame's packet is the truncated one
    assert [e.kind for e in decoder.clock.events] == ["gap"]
    assert "10:00:05.000Z" in decoder.clock.events[0].text
    assert damage is not None and damage.offset == generated.truncated_at
    assert f"byte offset {generated.truncated_at}" in str(damage)


def test_day_format_year_from_the_option_not_from_today():
    """pychapter10 would date a day-format time packet in the current year; the decoder uses
    the year given: day 195 is 14 July in 2026 and 13 July in the leap year 2024."""
    import datetime as dt

    decoder, steps, _, _, _ = decode_file(CH10 / "leave_table.c10", ARINC_MAP, year=2024,
                                          year_source="option --year")
    first = dt.datetime.fromtimestamp(steps[0].time_ns / 1e9, dt.timezone.utc)
    assert (first.year, first.month, first.day, first.hour) == (2024, 7, 13, 10)
    assert "option --year" in decoder.clock.year_text()


def test_day_format_without_any_year_is_an_error_naming_the_packet(tmp_path):
    """No TMATS record and no option: the first time packet cannot be dated."""
    data = (CH10 / "leave_table.c10").read_bytes()
    packets = list(iter_packets(io.BytesIO(data), "x"))
    assert packets[0].data_type == 0x01
    path = tmp_path / "no_tmats.c10"
    path.write_bytes(data[len(packets[0].data):])
    _, steps, _, _, damage = decode_file(path, ARINC_MAP)
    assert damage is not None and "IRIG day format" in str(damage) and "byte offset 0" in str(damage)


# -- bad input: one line, never a traceback ---------------------------------------------------

def _run_cli(args, capsys):
    from solver_core.cli import main

    status = main(args)
    err = capsys.readouterr().err
    return status, err


def _corrupt(tmp_path, name, position, value=None):
    data = bytearray((CH10 / "accel_12km.c10").read_bytes())
    data[position] = value if value is not None else data[position] ^ 0xFF
    path = tmp_path / name
    path.write_bytes(bytes(data))
    return path


def _packets():
    return list(iter_packets(io.BytesIO((CH10 / "accel_12km.c10").read_bytes()), "x"))


def test_not_a_chapter_10_file(tmp_path, capsys):
    path = tmp_path / "flight.c10"
    path.write_text("time,mach\n0,1.6\n" * 10)
    status, err = _run_cli(["ch10-to-bag", str(path), "-o", str(tmp_path / "o.mcap")], capsys)
    assert status == 2 and err.count("\n") == 1 and "not a Chapter 10 file" in err
    assert not (tmp_path / "o.mcap").exists()


@pytest.mark.parametrize("what", ["sync", "header checksum", "data checksum"])
def test_damage_in_the_middle_ends_the_conversion_at_its_offset(tmp_path, capsys, what):
    """A wrong sync pattern, a header checksum or a (16-bit) data checksum that does not
    match, in the 100th packet: everything before it is converted, exit 2, one line naming
    the byte offset."""
    packets = _packets()
    victim = packets[100]
    assert victim.data[14] & 0x3 == 2           # this packet carries a 16-bit data checksum
    position = {"sync": victim.offset, "header checksum": victim.offset + 20,
                "data checksum": victim.offset + 40}[what]
    path = _corrupt(tmp_path, "bad.c10", position)
    out = tmp_path / "o.mcap"
    status, err = _run_cli(["ch10-to-bag", str(path), "-o", str(out)], capsys)
    assert status == 2 and err.count("\n") == 1 and f"byte offset {victim.offset}" in err
    assert {"sync": "sync pattern", "header checksum": "header checksum",
            "data checksum": "data checksum"}[what] in err
    from flutter_ros.bags import read_bag

    stamps = [m.timestamp for m in read_bag(out) if m.topic == "/air_data/mach"]
    assert 0 < len(stamps) < 277


def test_truncated_file_converts_what_came_before(tmp_path, capsys):
    from flutter_ros.bags import decode, read_bag

    generated = flights.generate(flights.FLIGHTS["damaged"])
    out = tmp_path / "o.mcap"
    status, err = _run_cli(["ch10-to-bag", str(CH10 / "damaged.c10"), "-o", str(out)], capsys)
    assert status == 2 and err.count("\n") == 1
    assert f"byte offset {generated.truncated_at}: truncated packet" in err
    got = [(m.topic, m.timestamp, decode(m).data) for m in read_bag(out)]
    want = [(m.topic, m.timestamp, decode(m).data) for m in generated.truth]
    assert [g[:2] for g in got] == [w[:2] for w in want]
    assert np.allclose([g[2] for g in got], [w[2] for w in want], rtol=1e-13, atol=0)


def test_map_label_that_never_comes(tmp_path, capsys):
    text = ARINC_MAP.read_text().replace('label: "217"', 'label: "216"')
    bad = tmp_path / "map.yaml"
    bad.write_text(text)
    status, err = _run_cli(["ch10-to-bag", str(CH10 / "leave_table.c10"), "-o",
                            str(tmp_path / "o.mcap"), "--map", str(bad)], capsys)
    assert status == 2 and err.count("\n") == 1
    assert "never came" in err and "label 216" in err and "static_pressure" in err
    assert not (tmp_path / "o.mcap").exists()


@pytest.mark.parametrize("old, new, says", [
    ("encoding: bnr", "encoding: bnx", "quantities.mach.encoding = 'bnx': must be one of"),
    ('label: "205"', "label: 205", "quantities.mach.label = 205: must be an octal label"),
    ('label: "205"', 'label: "208"', "quantities.mach.label = '208'"),
    ("significant_bits: 16", "significant_bits: 40", "significant_bits = 40"),
    ("format: flutter_ros telemetry map 1", "format: other", "format = 'other'"),
    ("    unit: inHg", "    unit: psi", "quantities.static_pressure.unit = 'psi'"),
    ("publish_rate_hz: 200.0", "publish_rate_hz: 300.0", "publish_rate_hz = 300.0"),
    ("  max_gap_s: 1.5", "  max_gap_s: -1", "time.max_gap_s = -1"),
    ("    sdi: any", "    sdi: 7", "sdi = 7"),
])
def test_bad_map_is_one_line_naming_key_and_value(tmp_path, capsys, old, new, says):
    text = ARINC_MAP.read_text()
    assert old in text
    bad = tmp_path / "map.yaml"
    bad.write_text(text.replace(old, new, 1))
    status, err = _run_cli(["ch10-to-bag", str(CH10 / "leave_table.c10"), "-o",
                            str(tmp_path / "o.mcap"), "--map", str(bad)], capsys)
    assert status == 2 and err.count("\n") == 1 and says in err, err


def test_map_without_a_required_quantity():
    from solver_core.strict_yaml import parse_yaml

    data = parse_yaml(ARINC_MAP.read_text(), "map")
    del data["quantities"]["static_air_temperature"]
    with pytest.raises(MapError, match="quantities.static_air_temperature is missing"):
        parse_map(data, "m.yaml")


def test_the_recording_is_never_overwritten_and_an_existing_bag_is_kept(tmp_path, capsys):
    import shutil

    existing = tmp_path / "o.mcap"
    shutil.copytree(CH10 / "climb_truth", existing)
    before = {p.name: p.read_bytes() for p in existing.iterdir()}
    status, err = _run_cli(["ch10-to-bag", str(CH10 / "leave_table.c10"), "-o", str(existing)],
                           capsys)
    assert status == 2 and "already exists" in err and err.count("\n") == 1
    assert {p.name: p.read_bytes() for p in existing.iterdir()} == before
    status, err = _run_cli(["ch10-to-bag", str(CH10 / "leave_table.c10"), "-o",
                            str(CH10 / "leave_table.c10")], capsys)
    assert status == 2 and err.count("\n") == 1


# -- atmosphere: pressure altitude ------------------------------------------------------------

@pytest.mark.parametrize("h", [0.0, 5000.0, 12400.0, 18000.0, 30000.0])
def test_pressure_altitude_state_is_the_standard_atmosphere_at_geopotential_altitude(h):
    from solver_core.flutter import standard_atmosphere
    from solver_core.flutter.atmosphere import pressure_altitude_state

    H = 6356766.0 * h / (6356766.0 + h)
    T, p = pressure_altitude_state(H)
    assert (T, p) == pytest.approx(standard_atmosphere(h)[:2], rel=1e-12)


def test_density_from_pressure_altitude_when_static_pressure_is_absent(tmp_path):
    """A map without label 217: density from the ICAO pressure at the pressure altitude and
    the measured temperature, rule 'pressure altitude'; on a standard day the same density
    as the standard atmosphere within the words' quantisation."""
    from solver_core.flutter import standard_atmosphere
    from solver_core.strict_yaml import parse_yaml

    data = parse_yaml(ARINC_MAP.read_text(), "map")
    del data["quantities"]["static_pressure"]
    telemetry_map = parse_map(data, "no_217.yaml")
    decoder = Ch10Decoder(telemetry_map)
    steps = []
    with open(CH10 / "leave_table.c10", "rb") as stream:
        for raw in iter_packets(stream, "leave_table.c10"):
            steps += decoder.feed(raw)
    rho = standard_atmosphere(16000.0)[2]
    assert steps and all(s.density_rule == "pressure altitude" for s in steps)
    assert all(math.isclose(s.values["density"], rho, rel_tol=2e-3) for s in steps)
    assert decoder.air.rules["pressure altitude"] == len(steps)


# -- time jumps, and the UDP transfer format --------------------------------------------------

def _recording_with_time(times_s, jump_at=None, jump_s=0.0):
    """TMATS, then per second a time packet (its time off by ``jump_s`` from second
    ``jump_at`` on) and one ARINC frame of the four labels, made with the test encoder."""
    import datetime as dt

    rec = enc.Recorder()
    rec.tmats("G\\106:15;\r\nG\\OD:07-14-2026;\r\n", rtc=100, version=0x0B)
    start = dt.datetime(2026, 7, 14, 10, 0, 0)
    for s in times_s:
        shift = jump_s if jump_at is not None and s >= jump_at else 0.0
        rtc = 10_000 + s * enc.RTC_HZ
        rec.time(start + dt.timedelta(seconds=s + shift), rtc=rtc, date_format=0)
        words = [enc.bnr_word("203", 40000.0, 17, 131072.0), enc.bnr_word("213", -56.5, 11, 512.0),
                 enc.bnr_word("217", 5.0, 16, 64.0), enc.bnr_word("205", 1.6, 16, 4.096)]
        rec.arinc429([(w, 0 if i == 0 else enc.ARINC_LOW_SPEED_GAP) for i, w in enumerate(words)],
                     rtc=rtc + 1000, channel_id=3)
    return rec.data()


def test_a_time_jump_is_reported_and_the_new_time_taken():
    data = _recording_with_time(range(6), jump_at=3, jump_s=2.0)
    decoder = Ch10Decoder(load_map(ARINC_MAP))
    steps = [s for raw in iter_packets(io.BytesIO(data), "j") for s in decoder.feed(raw)]
    events = decoder.clock.events
    assert [e.kind for e in events] == ["jump"] and "+2.000000 s" in events[0].text
    gaps = np.diff([s.time_ns for s in steps]) / 1e9
    assert np.allclose(gaps, [1, 1, 3, 1, 1], atol=1e-9)


def test_a_missing_time_packet_is_a_gap_and_values_are_timed_by_the_counter():
    data = _recording_with_time([0, 1, 4, 5])
    decoder = Ch10Decoder(load_map(ARINC_MAP))
    steps = [s for raw in iter_packets(io.BytesIO(data), "g") for s in decoder.feed(raw)]
    assert [e.kind for e in decoder.clock.events] == ["gap"]
    assert "no time packet for 3.000 s" in decoder.clock.events[0].text
    assert np.allclose(np.diff([s.time_ns for s in steps]) / 1e9, [1, 3, 1], atol=1e-9)


def test_udp_transfer_whole_and_segmented_packets_come_back_byte_for_byte():
    """accel_12km's packets through the test encoder's datagrams (whole packets several to
    a datagram, the analog ones cut into segments) and back."""
    from solver_core.telemetry.udp_transfer import UdpReassembler

    packets = [p.data for p in _packets()]
    datagrams = enc.udp_datagrams(packets, 1000)
    assert any(d[0] >> 4 == 1 for d in datagrams) and any(d[0] >> 4 == 0 for d in datagrams)
    r = UdpReassembler()
    blobs = [b for d in datagrams for b in r.datagram(d)]
    again = [p.data for b in blobs for p in iter_packets(io.BytesIO(b), "udp")]
    assert again == packets and r.lost == 0 and not r.problems


def test_udp_transfer_counts_losses_and_drops_a_broken_segment_chain():
    from solver_core.telemetry.udp_transfer import UdpReassembler, UdpTransferError

    packets = [p.data for p in _packets()]
    analog = next(p for p in packets if p[15] == 0x21)
    datagrams = enc.udp_datagrams([packets[0], analog, packets[0]], 600)
    assert len(datagrams) >= 5
    r = UdpReassembler()
    out = []
    for i, d in enumerate(datagrams):
        if i == 2:                      # a middle segment of the analog packet is lost
            continue
        out += r.datagram(d)
    assert r.lost == 1 and r.problems["segment out of order (packet dropped)"] == 1
    assert out == [packets[0], packets[0]]
    with pytest.raises(UdpTransferError, match="UDP transfer format 2"):
        r.datagram(b"\x02\x00\x00\x00" + packets[0])


@pytest.mark.parametrize("name", ["accel_12km", "damaged"])
def test_one_process_and_two_give_the_same_bag(name, tmp_path, capsys):
    """--jobs 1 (decoded and written in this process) and --jobs 2 (decoded in a second
    process): the same messages in the same order, the same summary and exit status."""
    from flutter_ros.bags import read_bag
    from solver_core.cli import main

    runs = []
    for jobs in (1, 2):
        out = tmp_path / f"j{jobs}.mcap"
        status = main(["ch10-to-bag", str(CH10 / f"{name}.c10"), "-o", str(out), "--jobs",
                       str(jobs)])
        captured = capsys.readouterr()
        runs.append((status, captured.out.replace(out.name, "OUT"), captured.err,
                     read_bag(out)))
    assert runs[0] == runs[1]
    assert runs[0][0] == (2 if name == "damaged" else 0) and len(runs[0][3]) > 280


# -- damage found in review: every one a one-line error or a counted refusal ------------------

def _write(tmp_path, name, packets):
    path = tmp_path / name
    path.write_bytes(b"".join(packets))
    return path


def _fix_header(packet: bytearray) -> bytearray:
    """Header checksum recomputed after editing header fields (the standard: 16-bit sum of
    the first eleven 16-bit words)."""
    words = np.frombuffer(bytes(packet[:22]), dtype="<u2")
    packet[22:24] = (int(words.sum()) & 0xFFFF).to_bytes(2, "little")
    return packet


def test_a_packet_with_a_secondary_header_is_read(tmp_path):
    """A 12-byte secondary header (time, reserved, its checksum) inserted into every ARINC
    packet of leave_table, the flag set and the lengths and checksums redone by hand: the
    same bag as without it (pychapter10 1.1.19 alone cannot read such a packet)."""
    out = []
    for p in _packets_of("leave_table"):
        raw = bytearray(p.data)
        if p.data_type == 0x38:
            secondary = bytearray(8) + bytearray(2)
            secondary += (int(np.frombuffer(bytes(secondary), "<u2").sum()) & 0xFFFF
                          ).to_bytes(2, "little")
            raw = raw[:24] + secondary + raw[24:]
            raw[14] |= 0x80
            raw[4:8] = (len(raw)).to_bytes(4, "little")
            _fix_header(raw)
        out.append(bytes(raw))
    decoder, steps, _, _, damage = decode_file(_write(tmp_path, "s.c10", out), ARINC_MAP)
    plain = decode_file(CH10 / "leave_table.c10", ARINC_MAP)[1]
    assert damage is None and [(s.time_ns, s.values) for s in steps] == \
        [(s.time_ns, s.values) for s in plain]
    bad = bytearray(out[3])
    assert bad[15] == 0x38
    bad[24] ^= 1                                   # the secondary header's time, not its sum
    _, _, _, _, damage = decode_file(_write(tmp_path, "b.c10", out[:3] + [bytes(bad)]), ARINC_MAP)
    assert damage is not None and "secondary header checksum" in str(damage)


def _packets_of(name):
    return list(iter_packets(io.BytesIO((CH10 / f"{name}.c10").read_bytes()), name))


def test_a_body_too_short_for_its_type_is_a_one_line_error(tmp_path, capsys):
    """A time packet whose data length leaves 2 bytes of body (cbitstruct would raise
    TypeError inside pychapter10): one line naming the offset, what came before kept."""
    packets = _packets_of("leave_table")
    k = next(i for i, p in enumerate(packets) if p.data_type == 0x11 and i > 20)
    raw = bytearray(packets[k].data)
    raw[8:12] = (6).to_bytes(4, "little")
    _fix_header(raw)
    path = _write(tmp_path, "short.c10", [p.data for p in packets[:k]] + [bytes(raw)]
                  + [p.data for p in packets[k + 1:]])
    for jobs in ("1", "2"):
        out = tmp_path / f"o{jobs}.mcap"
        status, err = _run_cli(["ch10-to-bag", str(path), "-o", str(out), "--jobs", jobs], capsys)
        assert status == 2 and err.count("\n") == 1 and "Traceback" not in err, err
        assert f"byte offset {packets[k].offset}" in err and out.exists()


def test_time_packet_digits_above_nine_are_refused():
    import types

    from solver_core.telemetry.clock import time_packet_datetime

    fields = dict(Hmn=0, Tmn=0, Sn=0, TSn=0, Mn=0, TMn=0, Hn=0, THn=1, Dn=5, TDn=9, HDn=1,
                  date_format=0)
    assert time_packet_datetime(types.SimpleNamespace(**fields), 2026)[0].isoformat() == \
        "2026-07-14T10:00:00"
    for name, value in (("Mn", 10), ("TMn", 6), ("THn", 3), ("HDn", 4)):
        with pytest.raises(ValueError, match=f"digit {name} = {value}"):
            time_packet_datetime(types.SimpleNamespace(**{**fields, name: value}), 2026)


def test_a_1553_message_without_its_data_is_refused_and_counted(tmp_path):
    """An RT that did not answer (only the command word recorded): each quantity refused as
    '1553 word missing', none 'never came'."""
    rec = enc.Recorder()
    rec.tmats("G\\106:17;\r\n", rtc=0, version=0x0C)
    import datetime as dt

    start = dt.datetime(2026, 7, 14, 10, 0, 0)
    for s in range(3):
        rtc = 10_000 + s * enc.RTC_HZ
        rec.time(start + dt.timedelta(seconds=s), rtc=rtc, date_format=1)
        rec.ms1553([(rtc + 10, [enc.command_word(5, 2, 4, True)])], rtc=rtc + 10, channel_id=5)
    decoder, steps, _, _, damage = decode_file(_write(tmp_path, "t.c10", [rec.data()]),
                                               MS1553_MAP)
    assert damage is None and not steps and decoder.missing() == []
    assert decoder.refused["mach"]["1553 word missing"] == 3


def test_udp_late_and_duplicate_datagrams_are_dropped_and_counted():
    from solver_core.telemetry.udp_transfer import UdpReassembler

    packets = [p.data for p in _packets_of("leave_table")[1:7]]   # past the large TMATS
    datagrams = enc.udp_datagrams(packets, 70)       # one packet a datagram
    assert len(datagrams) == 6
    r = UdpReassembler()
    order = [0, 2, 1, 3, 3, 4, 5]
    got = [b for i in order for b in r.datagram(datagrams[i])]
    assert r.lost == 1 and r.late == 2
    assert got == [packets[i] for i in (0, 2, 3, 4, 5)]


def test_arinc_format_error_flag_and_a_word_count_that_disagrees(tmp_path):
    from chapter10.arinc429 import ARINC429F0

    packets = _packets_of("leave_table")
    k = next(i for i, p in enumerate(packets) if p.data_type == 0x38 and i > 10)
    words = [enc.bnr_word("203", 40000.0, 17, 131072.0), enc.bnr_word("213", -56.5, 11, 512.0),
             enc.bnr_word("217", 5.0, 16, 64.0), enc.bnr_word("205", 1.6, 16, 4.096)]

    def packet(count, format_error):
        p = ARINC429F0(channel_id=3, data_type=0x38, rtc=packets[k].rtc,
                       header_version=7, sequence_number=200)
        for i, w in enumerate(words):
            p.append(ARINC429F0.Message(data=int(w).to_bytes(4, "little"),
                                        gap_time=0 if i == 0 else 28800, bus=0,
                                        format_error=int(format_error and i == 3)))
        p.count = count
        return bytes(p)

    before = [p.data for p in packets[:k]]
    decoder, _, _, _, damage = decode_file(_write(tmp_path, "f.c10", before + [packet(4, True)]),
                                           ARINC_MAP)
    assert damage is None and decoder.refused["mach"]["format error"] == 1
    _, _, _, _, damage = decode_file(_write(tmp_path, "c.c10", before + [packet(2, False)]),
                                     ARINC_MAP)
    assert damage is not None and "word count 2 does not fill its data length 36" in str(damage)


@pytest.mark.parametrize("args, says", [
    (["--year", "2100"], "--year = 2100: must be in [1970, 2037]"),
    (["--year", "1969"], "--year = 1969"),
])
def test_years_a_bag_cannot_hold_are_refused(tmp_path, capsys, args, says):
    status, err = _run_cli(["ch10-to-bag", str(CH10 / "leave_table.c10"), "-o",
                            str(tmp_path / "o.mcap"), *args], capsys)
    assert status == 2 and err.count("\n") == 1 and says in err


def test_a_tmats_year_a_bag_cannot_hold_is_a_one_line_error(tmp_path, capsys):
    packets = _packets_of("leave_table")
    data = bytearray(packets[0].data)
    at = data.find(b"07-14-2026")
    data[at:at + 10] = b"07-14-9999"
    # the setup record has no data checksum; only the text changed
    path = _write(tmp_path, "y.c10", [bytes(data)] + [p.data for p in packets[1:]])
    status, err = _run_cli(["ch10-to-bag", str(path), "-o", str(tmp_path / "o.mcap")], capsys)
    assert status == 2 and err.count("\n") == 1 and "year = 9999 (TMATS G\\OD)" in err


def test_a_lost_analog_packet_restarts_the_filter_and_is_reported(tmp_path):
    packets = _packets_of("accel_12km")
    k = [i for i, p in enumerate(packets) if p.data_type == 0x21][100]
    path = _write(tmp_path, "a.c10", [p.data for i, p in enumerate(packets) if i != k])
    decoder, _, blocks, _, damage = decode_file(path, ARINC_MAP)
    assert damage is None and decoder.analog_breaks == 1
    assert any("not following on" in line for line in decoder.summary_lines())
    times = np.concatenate([b.times_ns for b in blocks if b.name == "tip_front"])
    # 100 ms lost and the filter's 40 ms start-up again: no output across the break
    assert np.max(np.diff(times)) == 100_000_000 + 80 * 500_000 + 5_000_000


def test_a_decimation_beyond_the_bound_is_refused():
    from solver_core.strict_yaml import parse_yaml

    data = parse_yaml(ARINC_MAP.read_text(), "map")
    data["accelerometers"][0]["publish_rate_hz"] = 1e-9
    with pytest.raises(MapError, match="publish_rate_hz = 1e-09: must be a finite number in"):
        parse_map(data, "m.yaml")


@pytest.mark.parametrize("name", ["accel_12km", "climb"])
def test_random_damage_is_a_ch10_error_or_nothing_never_another_exception(name):
    """200 copies of a bundled recording, each with a few random bytes changed in one packet
    (header fields, bodies, checksums, time digits), its header checksum redone half of the
    time so that the damage gets past the header check to pychapter10 and the decoder:
    reading and decoding raises Ch10Error or nothing, never another exception."""
    rng = np.random.default_rng(17)
    original = (CH10 / f"{name}.c10").read_bytes()
    offsets = [p.offset for p in iter_packets(io.BytesIO(original), name)]
    telemetry_map = load_map(MAPS[name])
    outcomes = {"clean": 0, "Ch10Error": 0}
    for case in range(200):
        data = bytearray(original)
        start = offsets[int(rng.integers(1, len(offsets)))]
        for _ in range(int(rng.integers(1, 4))):
            position = start + int(rng.integers(0, 64))
            if position < len(data):
                data[position] = int(rng.integers(0, 256))
        if case % 2 and data[start:start + 2] == b"\x25\xeb":
            head = bytearray(data[start:start + 24])
            _fix_header(head)
            data[start:start + 24] = head
        decoder = Ch10Decoder(telemetry_map)
        try:
            for raw in iter_packets(io.BytesIO(bytes(data)), name):
                decoder.feed(raw)
            outcomes["clean"] += 1
        except Ch10Error:
            outcomes["Ch10Error"] += 1
    assert sum(outcomes.values()) == 200 and outcomes["Ch10Error"] > 20
