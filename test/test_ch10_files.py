"""The test encoder (test/telemetry_encoder.py) against words and packets worked by hand
from the standards' bit layouts, and the bundled recordings of test/data/ch10/: c10-tools
reads them, the generator makes them again byte for byte, and their README and the
telemetry maps say what is in them."""
from __future__ import annotations

import csv
import re
import struct
import subprocess
import sys
from datetime import datetime
from pathlib import Path

import numpy as np
import pytest
import yaml

import make_ch10_flights as gen
import telemetry_encoder as enc

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "test" / "data" / "ch10"
TYPE_NAMES = {enc.TYPE_TMATS: "Computer Generated", enc.TYPE_TIME: "Time",
              enc.TYPE_ARINC429: "ARINC 429", enc.TYPE_MS1553: "Mil-STD-1553",
              enc.TYPE_ANALOG: "Analog"}


def popcount(x: int) -> int:
    return bin(x).count("1")


# ---------------------------------------------------------------- ARINC 429 words

def test_labels_are_sent_most_significant_bit_first():
    # octal 205 = 10 000 101 -> reversed 10100001; 203 = 10 000 011 -> 11000001
    assert enc.label_bits("205") == 0b1010_0001
    assert enc.label_bits("203") == 0b1100_0001
    assert enc.label_bits("213") == 0b1101_0001      # 10 001 011
    assert enc.label_bits("217") == 0b1111_0001      # 10 001 111
    assert enc.label_bits(0o205) == enc.label_bits("205")
    with pytest.raises(ValueError):
        enc.label_bits("400")


def test_bnr_mach_0_8_word():
    # Mach 0.8, 16 significant bits of range 4.096: LSB 6.25e-5, count 12800 = 0x3200.
    # Sign (ARINC 29) in bit 28, the 16 bits in bits 27..12: 0x3200 << 12 = 0x0320_0000.
    # SSM normal 11 in bits 29-30: 0x6000_0000. Label 205 -> 0xA1. Ones: 0x6 2 + 0x32 3 +
    # 0xA1 3 = 8, even -> parity bit 31 set.
    assert enc.bnr_word("205", 0.8, 16, 4.096) == 0xE320_00A1


def test_bnr_negative_static_air_temperature_word():
    # -56.5 degC, 11 bits of range 512: LSB 0.25, count -226; 12-bit two's complement
    # 4096 - 226 = 0xF1E, shifted to bits 28..17: 0x1E3C_0000 (sign bit 28 set, bits 16..10
    # zero). SSM 11, label 213 -> 0xD1: 0x7E3C_00D1 has 14 ones -> parity set.
    word = enc.bnr_word("213", -56.5, 11, 512.0)
    assert word == 0xFE3C_00D1
    assert word & (1 << 28)
    assert word & 0x0001_FC00 == 0                       # the bits below the 11 are zero


def test_bnr_pressure_altitude_and_static_pressure_words():
    # 40 604 ft, 17 bits of 131072: count 40604 = 0x9E9C << 11 = 0x04F4_E000; label 203 0xC1
    assert enc.bnr_word("203", 40604.0, 17, 131072.0) & 0x7FFF_FFFF == 0x64F4_E0C1
    # 5.5 inHg, 16 bits of 64: LSB 2**-10, count 5632 = 0x1600 << 12 = 0x0160_0000; 217 0xF1
    assert enc.bnr_word("217", 5.5, 16, 64.0) & 0x7FFF_FFFF == 0x6160_00F1


def test_bnr_fields_and_range():
    word = enc.bnr_word("205", 1.0, 16, 4.096, ssm=enc.SSM_NO_COMPUTED_DATA, sdi=2)
    assert (word >> 29) & 3 == 0b01 and (word >> 8) & 3 == 2
    lsb = enc.bnr_lsb(16, 4.096)
    assert enc.bnr_count(4.096 - lsb, 16, 4.096) == 2 ** 16 - 1
    assert enc.bnr_count(-4.096, 16, 4.096) == -(2 ** 16)
    assert (enc.bnr_word("205", -4.096, 16, 4.096) >> 12) & 0x1FFFF == 0x10000   # sign only
    for bad in (4.096, -4.1):
        with pytest.raises(ValueError):
            enc.bnr_word("205", bad, 16, 4.096)


def test_parity_is_odd_over_all_32_bits_and_can_be_wrong():
    for value in (0.0, 0.8, 1.6, 3.9):
        good = enc.bnr_word("205", value, 16, 4.096)
        bad = enc.bnr_word("205", value, 16, 4.096, parity_ok=False)
        assert popcount(good) % 2 == 1 and popcount(bad) % 2 == 0
        assert good ^ bad == 1 << 31
    assert enc.with_parity(0) == 1 << 31                 # no ones: the parity bit makes one
    assert enc.with_parity(1) == 1


def test_bcd_word():
    # 1234.5 at 0.1: digits 1 2 3 4 5 -> 0x12345 in ARINC 11-29 (bits 10-28): 0x048D_1400;
    # label 206 = 10 000 110 -> 0x61; SSM 00 (plus); 10 ones -> parity set.
    assert enc.bcd_word("206", 1234.5, 0.1) == 0x848D_1461
    minus = enc.bcd_word("206", -1234.5, 0.1)
    assert (minus >> 29) & 3 == enc.SSM_BCD_MINUS and (minus >> 10) & 0x7FFFF == 0x12345
    top = enc.bcd_word("206", 79999, 1.0)
    assert (top >> 26) & 0b111 == 7 and (top >> 10) & 0xFFFF == 0x9999
    with pytest.raises(ValueError):
        enc.bcd_word("206", 80000, 1.0)


# ---------------------------------------------------------------- MIL-STD-1553 words

def test_1553_words():
    # RT 5 (00101) T 1 SA 2 (00010) WC 4 (00100): 00101 1 00010 00100 = 0x2C44
    assert enc.command_word(5, 2, 4, transmit=True) == 0x2C44
    assert enc.command_word(5, 2, 4, transmit=False) == 0x2844
    assert enc.command_word(31, 31, 32, transmit=True) & 0x1F == 0      # 32 words -> 0
    assert enc.status_word(5) == 0x2800
    assert enc.data_word(0.8, 2 ** -14, signed=False) == 13107          # 13107.2 -> 13107
    assert enc.data_word(-56.5, 0.125, signed=True) == 0xFE3C           # -452
    assert enc.data_word(40604.0, 4.0, signed=True) == 10151
    for value, signed in ((-1.0, False), (65536.0, False), (32768.0, True)):
        with pytest.raises(ValueError):
            enc.data_word(value, 1.0, signed=signed)


# ---------------------------------------------------------------- Chapter 10 packets

def header(raw: bytes) -> dict:
    """The packet header fields at their byte offsets (IRIG 106 Chapter 10 10.6.1.1)."""
    sync, channel, plen, dlen, version, seq, flags, dtype = struct.unpack_from("<HHIIBBBB", raw)
    rtc = int.from_bytes(raw[16:22], "little")
    checksum, = struct.unpack_from("<H", raw, 22)
    return dict(sync=sync, channel=channel, packet_length=plen, data_length=dlen,
                version=version, sequence=seq, flags=flags, type=dtype, rtc=rtc,
                header_checksum=checksum, header_sum=sum(struct.unpack_from("<11H", raw)) & 0xFFFF)


def test_arinc429_packet_layout():
    rec = enc.Recorder(0x07)
    word = enc.bnr_word("205", 0.8, 16, 4.096)
    rec.arinc429([(word, 0), (word, enc.ARINC_LOW_SPEED_GAP)], rtc=0x1234_5678_9ABC,
                 channel_id=3, checksum=2)
    rec.arinc429([(word, 0)], rtc=0x1234_5678_9ABC + 1_000_000, channel_id=3)
    raw = rec.packets[0]
    h = header(raw)
    assert h["sync"] == 0xEB25 and h["channel"] == 3 and h["type"] == 0x38
    assert h["version"] == 0x07 and h["sequence"] == 0 and h["flags"] == 0b10   # 16-bit sum
    assert h["rtc"] == 0x1234_5678_9ABC and h["header_checksum"] == h["header_sum"]
    assert h["data_length"] == 4 + 2 * 8 and h["packet_length"] == len(raw)
    assert len(raw) % 4 == 0
    body = raw[24:24 + h["data_length"]]
    assert struct.unpack_from("<HH", body) == (2, 0)                            # count
    # intra-packet header: gap bits 19-0, BS 21, PE 22, FE 23, bus 31-24
    assert struct.unpack_from("<II", body, 4) == (0, word)
    assert struct.unpack_from("<II", body, 12) == (28800, word)
    padded = raw[24:-2]
    assert struct.unpack_from("<H", raw, len(raw) - 2)[0] == \
        sum(struct.unpack(f"<{len(padded) // 2}H", padded)) & 0xFFFF
    assert header(rec.packets[1])["sequence"] == 1 and header(rec.packets[1])["flags"] == 0


def test_time_packet_layout():
    rec = enc.Recorder(0x07)
    rec.time(datetime(2026, 7, 14, 10, 0, 5), rtc=123, date_format=0)
    rec.time(datetime(2026, 7, 14, 10, 0, 6), rtc=456, date_format=1)
    day, month = rec.packets
    assert header(day)["type"] == 0x11 and header(day)["channel"] == 1
    assert header(day)["rtc"] == 123 and header(month)["sequence"] == 1
    # CSDW: time source (bits 3-0) 1 external, format (7-4) 0 IRIG-B, date (9) 0, leap (8) 0
    assert struct.unpack_from("<I", day, 24)[0] == 0x0000_0001
    assert struct.unpack_from("<I", month, 24)[0] == 0x0000_0201
    # BCD: 10 ms / 100 ms, seconds, minutes, hours, then day of year 195 = 1 9 5 ...
    assert day[28:34] == bytes([0x00, 0x05, 0x00, 0x10, 0x95, 0x01])
    # ... or day 14, month 07, year 2026
    assert month[28:36] == bytes([0x00, 0x06, 0x00, 0x10, 0x14, 0x07, 0x26, 0x20])


def test_1553_packet_layout():
    rec = enc.Recorder(0x08)
    words = [0x2C44, 0x2800, 1, 2, 3, 4]
    rec.ms1553([(0x0000_00AB_CDEF_0123, words)], rtc=0xAB_CDEF_0123, channel_id=5, gap_time=40)
    raw = rec.packets[0]
    h = header(raw)
    assert h["type"] == 0x19 and h["version"] == 0x08 and h["data_length"] == 4 + 14 + 12
    body = raw[24:]
    assert struct.unpack_from("<I", body)[0] == 1                               # count, TTB 0
    ipts, block_status, gap, length = struct.unpack_from("<QHHH", body, 4)
    assert (ipts, block_status, gap, length) == (0xAB_CDEF_0123, 0, 40, 12)
    assert list(struct.unpack_from("<6H", body, 18)) == words


def test_analog_packet_layout():
    rec = enc.Recorder(0x07)
    counts = np.array([[1, -1, 300, -300], [2, -2, 32767, -32768]])
    rec.analog(counts, rtc=7, channel_id=16)
    raw = rec.packets[0]
    h = header(raw)
    assert h["type"] == 0x21 and h["data_length"] == 4 + 16
    # CSDW: mode 1-0 = 0 packed, length 7-2 = 16, subchannel 15-8 = 1, count 23-16 = 4,
    # factor 27-24 = 0, same 28 = 1
    assert struct.unpack_from("<I", raw, 24)[0] == (16 << 2) | (1 << 8) | (4 << 16) | (1 << 28)
    assert list(struct.unpack_from("<8h", raw, 28)) == counts.ravel().tolist()


def test_tmats_packet_layout():
    rec = enc.Recorder(0x07)
    rec.tmats("G\\106:15;\r\n", rtc=0, version=0x0B)
    raw = rec.packets[0]
    assert header(raw)["type"] == 0x01 and header(raw)["channel"] == 0
    assert struct.unpack_from("<I", raw, 24)[0] == 0x0B                        # ASCII
    assert raw[28:28 + 11] == b"G\\106:15;\r\n"


def test_udp_transfer_format_1():
    rec = enc.Recorder(0x07)
    for i in range(3):
        rec.arinc429([(i, 0)], rtc=i, channel_id=3)                             # 36 bytes each
    rec.analog(np.zeros((200, 4), dtype=int), rtc=9, channel_id=16)             # 1632 bytes
    rec.arinc429([(7, 0)], rtc=10, channel_id=3)
    packets = rec.packets
    grams = enc.udp_datagrams(packets, 100, first_sequence=0xFFFFFE)
    heads = [struct.unpack_from("<I", g)[0] for g in grams]
    assert all(h & 0xF == 1 for h in heads)
    assert [h >> 8 for h in heads[:3]] == [0xFFFFFE, 0xFFFFFF, 0]               # 24-bit wrap
    # two whole packets fit in 100 bytes (4 + 72), the third starts the next datagram, which
    # the big packet does not join: it is segmented
    assert heads[0] >> 4 & 0xF == 0 and grams[0][4:] == packets[0] + packets[1]
    assert grams[1][4:] == packets[2]
    segments = [g for g, h in zip(grams, heads) if h >> 4 & 0xF == 1]
    assert len(segments) == -(-len(packets[3]) // 88)
    rebuilt = b""
    for g in segments:
        channel, channel_seq, reserved, offset = struct.unpack_from("<HBBI", g, 4)
        assert (channel, channel_seq, reserved, offset) == (16, 0, 0, len(rebuilt))
        assert len(g) <= 100
        rebuilt += g[12:]
    assert rebuilt == packets[3]
    assert heads[-1] >> 4 & 0xF == 0 and grams[-1][4:] == packets[4]
    assert enc.udp_datagrams(packets, 10_000)[0][4:] == b"".join(packets)


# ---------------------------------------------------------------- the bundled recordings

@pytest.fixture(scope="module")
def generated():
    return {name: gen.generate(flight) for name, flight in gen.FLIGHTS.items()}


def c10_command(*args):
    exe = Path(sys.executable).parent / "c10"
    if not exe.exists():
        pytest.fail(f"c10-tools' c10 not found beside {sys.executable} (install c10-tools)")
    # stdin not the terminal: `c10 inspect` then writes CSV
    out = subprocess.run([str(exe), *args], capture_output=True, text=True, timeout=300,
                         stdin=subprocess.DEVNULL, cwd=REPO)
    assert out.returncode == 0, out.stdout + out.stderr
    return out.stdout


def files():
    return [DATA / f"{name}.c10" for name in gen.FLIGHTS]


def expected_packets(g) -> dict:
    """Whole packets per (channel, data type) in the file (the truncated one is not)."""
    packets = dict(g.packets)
    if g.truncated_at is not None:
        # the damaged flight's last packet is an ARINC 429 one
        packets[(gen.ARINC_CHANNEL, enc.TYPE_ARINC429)] -= 1
    return packets


@pytest.fixture(scope="module")
def stat_output():
    text = c10_command("stat", *[str(f.relative_to(REPO)) for f in files()])
    tables, rows = {}, []
    for line in text.splitlines():
        m = re.match(r"\|\s*Channel\s+(\d+)\s*\|\s*0x([0-9a-f]{2}) - (.+?) \(format (\d+)\)\s*\|"
                     r"\s*([\d,]+)\s*\|", line)
        if m:
            rows.append((int(m[1]), int(m[2], 16), m[3], int(m[5].replace(",", ""))))
        m = re.match(r"Summary for (.+):$", line)
        if m:
            tables[Path(m[1]).stem], rows = rows, []
    return tables


@pytest.fixture(scope="module")
def inspect_output():
    text = c10_command("inspect", *[str(f) for f in files()])
    reader = csv.reader(text.splitlines())
    assert next(reader) == ["Channel", "Type", "Sequence", "Size", "Time", "Valid", "Offset"]
    out, current = [], None
    for row in reader:
        if row[-1] == "0":          # every file starts at offset 0 with its TMATS packet
            current = []
            out.append(current)
        current.append(row)
    return dict(zip(gen.FLIGHTS, out))


@pytest.mark.parametrize("name", list(gen.FLIGHTS))
def test_c10_stat_names_the_channels_and_counts(name, stat_output, generated):
    rows = stat_output[name]
    expected = expected_packets(generated[name])
    assert {(ch, t) for ch, t, _, _ in rows} == set(expected)
    for ch, t, type_name, count in rows:
        assert type_name == TYPE_NAMES[t]
        if t == enc.TYPE_TIME:
            # c10-tools 1.1.4's walk_packets yields every time packet twice to `stat`
            assert count in (expected[ch, t], 2 * expected[ch, t])
        else:
            assert count == expected[ch, t], (ch, t)


@pytest.mark.parametrize("name", list(gen.FLIGHTS))
def test_c10_inspect_reads_every_packet_valid(name, inspect_output, generated):
    rows = inspect_output[name]
    g = generated[name]
    counts: dict = {}
    offset = 0
    sequences: dict = {}
    for channel, dtype, seq, size, _time, valid, off in rows:
        key = (int(channel), int(dtype))
        counts[key] = counts.get(key, 0) + 1
        assert valid == "Yes" and int(off) == offset
        assert int(seq) == sequences.get(key[0], 0)
        sequences[key[0]] = (int(seq) + 1) % 256
        offset += int(size)
    assert counts == expected_packets(g)
    assert rows[0][:2] == ["0", "1"]                                            # TMATS first
    size = (DATA / f"{name}.c10").stat().st_size
    if g.truncated_at is None:
        assert offset == size
    else:
        assert offset == g.truncated_at and size == g.truncated_at + g.truncated_keep


@pytest.mark.parametrize("name", list(gen.FLIGHTS))
def test_the_generator_makes_the_bundled_files_again(name, tmp_path):
    from flutter_ros.bags import decode, read_bag

    gen.write(gen.FLIGHTS[name], tmp_path)
    assert (tmp_path / f"{name}.c10").read_bytes() == (DATA / f"{name}.c10").read_bytes()
    if gen.FLIGHTS[name].damaged:
        assert not (DATA / f"{name}_truth").exists() and not (tmp_path / f"{name}_truth").exists()
        return

    def values(path):
        return [(m.topic, m.msgtype, m.timestamp, decode(m).data) for m in read_bag(path)]

    # bags compared decoded, as everywhere in the tests
    assert values(tmp_path / f"{name}_truth") == values(DATA / f"{name}_truth")


def test_the_readme_reports_what_the_generator_makes(generated):
    readme = (DATA / "README.md").read_text()
    for name, flight in gen.FLIGHTS.items():
        assert gen.summary(flight, generated[name]) in readme, name


def test_the_truth_follows_the_profiles(generated):
    """Truth steps at each frame's Mach word (1 s + k 0.1 s + 3 words' gaps), values within
    a word's resolution of the profile, the dropout's density gap where the map's max age
    puts it."""
    from flutter_ros.bags import air_data_steps
    from flutter_ros.make_flights import FLIGHTS
    from flutter_ros.replay import INPUT_TOPICS
    from solver_core.flutter import standard_atmosphere

    for name, flight in gen.FLIGHTS.items():
        g = generated[name]
        if flight.damaged:
            continue
        steps = air_data_steps(g.truth, INPUT_TOPICS)
        assert len(steps) == g.frames
        profile = FLIGHTS[flight.profile]
        for k, step in enumerate(steps):
            t = k / 10
            silent = profile.density_gap and profile.density_gap[0] <= t < profile.density_gap[1]
            # the Mach word follows the frame's other ARINC words (no 213 while it is silent)
            delay = (2 if silent else 3) * 2_880_000 if flight.source == "arinc429" else 0
            assert step.timestamp == gen.START_NS + 1_000_000_000 + k * 100_000_000 + delay
            assert step.values["mach"] == pytest.approx(float(profile.mach(np.array([t]))[0]),
                                                        abs=2 ** -14)
            h = float(profile.altitude(np.array([t]))[0])
            in_gap = profile.density_gap and profile.density_gap[0] + 0.15 < t < profile.density_gap[1]
            if in_gap:
                assert "density" not in step.values, (name, k)
            else:
                assert step.values["density"] == pytest.approx(standard_atmosphere(h)[2], rel=3e-3)
            H = gen.EARTH_RADIUS * h / (gen.EARTH_RADIUS + h)
            assert step.values["altitude"] == pytest.approx(H, abs=4 * 0.3048)
    dropout = air_data_steps(generated["density_dropout"].truth, INPUT_TOPICS)
    missing = [k for k, s in enumerate(dropout) if "density" not in s.values]
    assert missing == list(range(42, 70))   # the last 213 word (3.9 s) is 0.3058 s old at 4.2 s


def test_the_damaged_flight_as_pychapter10_reads_it(generated):
    from chapter10 import C10

    reasons: dict = {}
    seconds = []
    arinc = 0
    quantity = {label: name for name, (label, _, _) in gen.ARINC_LABELS.items()}
    with open(DATA / "damaged.c10", "rb") as f:
        for p in C10(f):
            if p.data_type == enc.TYPE_TIME:
                seconds.append(p.time.second + 60 * p.time.minute)
            elif p.data_type == enc.TYPE_ARINC429:
                assert p.validate(silent=True)
                for m in p:
                    word, = struct.unpack("<I", m.data)
                    label = f"{int(f'{word & 0xFF:08b}'[::-1], 2):03o}"
                    ssm = (word >> 29) & 3
                    reason = None
                    if popcount(word) % 2 == 0:
                        reason = "parity"
                    elif ssm != enc.SSM_NORMAL:
                        reason = {0: "failure_warning", 1: "no_computed_data", 2: "functional_test"}[ssm]
                    if reason:
                        reasons.setdefault(reason, set()).add((quantity[label], arinc))
                arinc += 1
    assert seconds == [s for s in range(12) if s != gen.MISSING_TIME_S]
    assert arinc == generated["damaged"].frames - 1                         # last one cut off
    assert {r: (next(iter(v))[0], len(v)) for r, v in reasons.items()} == \
        {r: (q, len(frames)) for r, (q, frames) in gen.DAMAGE.items()}
    assert {r: sorted(k for _, k in v) for r, v in reasons.items()} == \
        {r: list(frames) for r, (_, frames) in gen.DAMAGE.items()}
    assert generated["damaged"].refused == {r: len(frames) for r, (_, frames) in gen.DAMAGE.items()}


def test_the_maps_describe_the_words_the_generator_writes():
    arinc = yaml.safe_load((REPO / "config" / "telemetry" / "air_data_arinc429.yaml").read_text())
    for name, (label, bits, range_) in gen.ARINC_LABELS.items():
        q = arinc["quantities"][name]
        assert (q["source"], q["channel_id"], q["label"], q["encoding"], q["significant_bits"],
                q["range"]) == ("arinc429", gen.ARINC_CHANNEL, label, "bnr", bits, range_)
    accels = arinc["accelerometers"]
    assert [(a["channel_id"], a["subchannel"], a["sample_rate_hz"], a["scale"]) for a in accels] == \
        [(gen.ANALOG_CHANNEL, i, gen.ACCEL_RATE_HZ, gen.ACCEL_SCALE) for i in range(1, 5)]
    ms1553 = yaml.safe_load((REPO / "config" / "telemetry" / "air_data_ms1553.yaml").read_text())
    assert set(ms1553) == set(arinc) - {"accelerometers"}
    assert {k: ms1553[k] for k in ("format", "time", "step_quantity", "max_age_s")} == \
        {k: arinc[k] for k in ("format", "time", "step_quantity", "max_age_s")}
    assert set(ms1553["quantities"]) == set(gen.MS1553_WORDS)
    for name, (word, signed, lsb) in gen.MS1553_WORDS.items():
        q = ms1553["quantities"][name]
        assert (q["source"], q["channel_id"], q["rt"], q["subaddress"], q["transmit"], q["word"],
                q["encoding"], q["lsb"]) == \
            ("ms1553", gen.MS1553_CHANNEL, gen.MS1553_RT, gen.MS1553_SUBADDRESS, True, word,
             "twos_complement" if signed else "unsigned", lsb)
        assert q["unit"] == {"mach": "1", "pressure_altitude": "ft",
                             "static_air_temperature": "degC", "static_pressure": "hPa"}[name]


def test_the_bundled_recordings_stay_small():
    total = sum(f.stat().st_size for f in DATA.rglob("*") if f.is_file())
    assert total < 3_000_000
