"""Chapter 10 speed (issue 17): a one-hour recording converted to a bag, and the ch10_bridge
node's CPU share streaming it live.

    .venv/bin/python bench/bench_ch10.py [--minutes 60] [--repeat 1] [--work-dir DIR]
                                         [--bridge-seconds 60] [--warmup 5] [--regenerate]
                                         [--skip-conversion] [--skip-bridge] [--keep-bag]
                                         [--profile FILE.prof] [--breakdown]

The recording (generated once into ``--work-dir``, default out/bench_ch10/, git-ignored,
and reused while its parameters are unchanged): a TMATS record first (G\\OD gives the year
of the IRIG day-format time packets), a time packet (channel 1) each second, air data at
50 Hz (one ARINC 429 packet on channel 3 per 20 ms frame with the labels 203, 213, 217, 205
of config/telemetry/air_data_arinc429.yaml, the words built with numpy from the standard's
bit layout and read back through the decoder's word functions), four accelerometers
at 2 kHz (one analog packet on channel 16 per 100 ms: 200 instants x 4 interleaved 16-bit
samples, written as ONE pychapter10 message holding the whole sample block; building 28.8
million one-sample messages per hour would take longer than the conversion measured).
No data checksums. The flight: pressure altitude 6 +- 4 km and Mach 0.6 +- 0.2 (slow
sines), standard-day temperature and pressure; accelerometers 6.2 Hz and 17.5 Hz sines
with noise.

1. **Conversion**: ``python -m solver_core ch10-to-bag REC -o BAG --map MAP`` as a child
   process; wall time (median of ``--repeat`` runs), its CPU time, messages written (the
   accelerometers are decimated to 200 Hz: 4 x 200 x 3600 Imu plus 3 x 50 x 3600 Float64
   per hour, less the decimation filter's start-up of 8 outputs per accelerometer), bag
   size, the command's summary lines. Target: <= 60 s for 60 minutes (pro rata for
   ``--minutes``, start-up included). ``--profile FILE`` adds one untimed run under
   cProfile and prints its top functions; ``--breakdown`` times reading, decoding (per
   packet type), building the bag messages and writing them, in this process.
2. **Bridge CPU**: the ch10_bridge node (UDP, loopback, own ROS_DOMAIN_ID), fed the
   recording's packets at recorded speed (paced by their 10 MHz RTC) as IRIG 106 UDP
   transfer format 1 datagrams of at most 1472 bytes (the 1628-byte analog packets go as
   two segments); after ``--warmup`` s of it, ``--bridge-seconds`` s are measured: the
   bridge process's utime + stime (/proc/PID/stat, all its threads) over wall time = share
   of one core, target <= 0.20. AirData and Imu messages received here (reliable QoS)
   against what the bridge says it published, and its last diagnostics: packets received
   against packets sent, datagrams lost.

Prints the load average (``os.getloadavg``) at each step and a final block of the figures
with each target met or not met. At the defaults it takes about 2.5 min (plus about 15 s
to generate the 69.5 MB recording the first time).

Measured 2026-12-21 (2 cores, load 0.3-1.0): conversion of the hour 70.5 s, and 74.6 /
85.6 / 79.2 s in three runs (target NOT met; 3 419 968 messages, bag 1.1 GB); in-process
stages of one conversion: decode 62 % (ARINC 429 32 s, analog 11 s), rosbags' writing
24 % (17 s), building the messages 9 %, reading 4 %. Bridge 0.090 of one core (target
met), 3660 packets, 3000 AirData and 48 000 Imu in the 60 s window, nothing lost.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import socket
import statistics
import subprocess
import sys
import time
from datetime import datetime, timedelta
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

for _blas_threads in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_blas_threads, "1")

import numpy as np  # noqa: E402

MAP = REPO / "config" / "telemetry" / "air_data_arinc429.yaml"
DEFAULT_WORK_DIR = REPO / "out" / "bench_ch10"
#: Bump when the recording's content changes (the cache is keyed on it).
GENERATOR_VERSION = 2

START = datetime(2026, 7, 14, 10, 0, 0)
RTC0 = 0x0012_3456_7890
RTC_HZ = 10_000_000
RTC_MASK = (1 << 48) - 1
ARINC_LOW_SPEED_GAP = 28_800      # 0.1 us: a 32-bit word and a 4-bit gap at 12.5 kbit/s
SSM_NORMAL = 0b11
FRAME_HZ = 50                      # ARINC 429 frames (air data)
FRAME_RTC = RTC_HZ // FRAME_HZ
ACCEL_HZ = 2000
ANALOG_PACKET_HZ = 10
INSTANTS = ACCEL_HZ // ANALOG_PACKET_HZ       # 200 per analog packet
PUBLISH_HZ = 200
N_ACCEL = 4
TIME_CHANNEL, ARINC_CHANNEL, ANALOG_CHANNEL = 1, 3, 16
MAX_DATAGRAM = 1472
TARGET_CONVERSION_S = 60.0          # for 60 minutes
TARGET_BRIDGE_SHARE = 0.20

#: label -> (quantity of the generator, significant bits, range); the frame's order, Mach last
LABELS = (("203", "pressure_altitude_ft", 17, 131072.0),
          ("213", "static_air_temperature_degc", 11, 512.0),
          ("217", "static_pressure_inhg", 16, 64.0),
          ("205", "mach", 16, 4.096))
FT, INHG = 0.3048, 3386.389
ACCEL_SCALE = 0.01
ACCEL_SINES = ((3.0, 0.0, 1.2, 0.5), (2.5, 0.9, 1.8, 2.1), (1.5, 0.3, 0.6, 1.0),
               (1.2, 1.7, 0.9, 2.8))


def _loads(averages=None) -> str:
    return "load " + "/".join(f"{x:.2f}" for x in (averages or os.getloadavg()))


def _proc_cpu_seconds(pid: int) -> float:
    """utime + stime of process ``pid`` (the whole thread group, exited threads included)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _threads_cpu_seconds(pid: int) -> float:
    """The same summed over /proc/PID/task/* (the live threads), as a cross-check."""
    total = 0.0
    for task in Path(f"/proc/{pid}/task").iterdir():
        try:
            fields = (task / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        total += (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    return total


def _dir_bytes(path: Path) -> int:
    return sum(f.stat().st_size for f in path.rglob("*") if f.is_file())


# ---------------------------------------------------------------- the recording

def _flight(t: np.ndarray) -> dict[str, np.ndarray]:
    """Air-data computer values at times ``t`` (s): a slow climb and descent on a standard
    day (troposphere: pressure altitude = geopotential altitude)."""
    h = 6000.0 + 4000.0 * np.sin(2 * np.pi * t / 1800.0)         # m, 2 .. 10 km
    temperature = 288.15 - 0.0065 * h
    pressure = 101325.0 * (temperature / 288.15) ** 5.25588
    return {"pressure_altitude_ft": h / FT, "static_air_temperature_degc": temperature - 273.15,
            "static_pressure_inhg": pressure / INHG,
            "mach": 0.6 + 0.2 * np.sin(2 * np.pi * t / 1200.0)}


def _parity(words: np.ndarray) -> np.ndarray:
    """``words`` (bit 31 clear) with bit 31 set where needed for odd parity over 32 bits."""
    w = words.copy()
    for shift in (16, 8, 4, 2, 1):
        w ^= w >> np.uint32(shift)
    even = (w & np.uint32(1)) == 0
    return words | (even.astype(np.uint32) << np.uint32(31))


def arinc_words(t: np.ndarray) -> np.ndarray:
    """(frames, 4) uint32 BNR words (SSM normal, SDI 0) of the frames at times ``t``, in
    :data:`LABELS` order, from the standard's bit layout (docs/TELEMETRY.md), vectorised."""
    values = _flight(t)
    out = np.empty((len(t), len(LABELS)), dtype=np.uint32)
    for j, (label, name, bits, range_) in enumerate(LABELS):
        count = np.rint(values[name] / (range_ / 2 ** bits)).astype(np.int64)  # half to even
        field = (count & ((1 << (bits + 1)) - 1)).astype(np.uint32)
        word = (np.uint32(_label_bits(label)) | (field << np.uint32(18 - bits + 10))
                | np.uint32(SSM_NORMAL << 29))
        out[:, j] = _parity(word)
    return out


def _label_bits(label: str) -> int:
    """The low byte of a data word holding octal ``label``: ARINC sends the label's most
    significant bit first, and bit 1 on the bus is bit 0 here."""
    return int(f"{int(label, 8):08b}"[::-1], 2)


def _check_words(t: np.ndarray, words: np.ndarray) -> None:
    """The words read back as the values they were made from, to within half an LSB, at
    some frames (the generator's own consistency; a mismatch stops the benchmark before it
    measures anything)."""
    from solver_core.telemetry.arinc429 import word_bnr, word_label, word_parity_ok

    values = _flight(t)
    for i in np.unique(np.linspace(0, len(t) - 1, 50).astype(int)):
        for j, (label, name, bits, range_) in enumerate(LABELS):
            w = int(words[i, j])
            back = word_bnr(w, bits, range_)
            if word_label(w) != int(label, 8) or not word_parity_ok(w) or \
                    abs(back - float(values[name][i])) > range_ / 2 ** bits / 2:
                raise RuntimeError(f"generator: frame {i} label {label}: word 0x{w:08X} reads "
                                   f"{back}, made from {float(values[name][i])}")


def _tmats_packet(text: str) -> bytes:
    from chapter10.computer import ComputerF1

    return bytes(ComputerF1(channel_id=0, data_type=0x01, rtc=RTC0, header_version=0x07,
                            version=0x0B, data=text.encode("ascii")))


def _time_packet(when: datetime, rtc: int, sequence: int) -> bytes:
    from chapter10.time import TimeF1

    # pychapter10 1.1.19 replaces a time given to TimeF1() by now(): set it afterwards
    p = TimeF1(channel_id=TIME_CHANNEL, data_type=0x11, rtc=rtc & RTC_MASK, header_version=0x07,
               sequence_number=sequence % 256, date_format=0, time_source=1, time_format=0)
    p.time = when
    return bytes(p)


def _arinc_packet(words: list[int], rtc: int, sequence: int) -> bytes:
    from chapter10.arinc429 import ARINC429F0

    p = ARINC429F0(channel_id=ARINC_CHANNEL, data_type=0x38, rtc=rtc & RTC_MASK,
                   header_version=0x07, sequence_number=sequence % 256)
    for i, w in enumerate(words):
        p.append(ARINC429F0.Message(data=w.to_bytes(4, "little"),
                                    gap_time=0 if i == 0 else ARINC_LOW_SPEED_GAP, bus=0))
    p.count = len(words)      # pychapter10 does not count the appended words itself
    return bytes(p)


def udp_datagrams(packet: bytes, sequence: int) -> list[bytes]:
    """IRIG 106 UDP transfer format 1 datagrams of one packet from sequence number
    ``sequence``: whole (message type 0) if it fits in :data:`MAX_DATAGRAM`, else segments
    (type 1: channel ID, channel sequence number, reserved, byte offset)."""
    def header(kind: int, seq: int) -> bytes:
        return (1 | kind << 4 | (seq & 0xFFFFFF) << 8).to_bytes(4, "little")

    if 4 + len(packet) <= MAX_DATAGRAM:
        return [header(0, sequence) + packet]
    step = MAX_DATAGRAM - 12
    return [header(1, sequence + i) + packet[2:4] + packet[13:14] + b"\x00"
            + offset.to_bytes(4, "little") + packet[offset:offset + step]
            for i, offset in enumerate(range(0, len(packet), step))]


def accel_counts(first_sample: int, n: int, rng) -> np.ndarray:
    """(n, 4) int16 counts of the accelerometers from sample ``first_sample`` (2 kHz)."""
    t = (first_sample + np.arange(n)) / ACCEL_HZ
    noise = rng.normal(0.0, 0.05, size=(n, N_ACCEL))
    out = np.empty((n, N_ACCEL), dtype=np.int16)
    for c, (a1, p1, a2, p2) in enumerate(ACCEL_SINES):
        x = a1 * np.sin(2 * np.pi * 6.2 * t + p1) + a2 * np.sin(2 * np.pi * 17.5 * t + p2)
        out[:, c] = np.rint((x + noise[:, c]) / ACCEL_SCALE).astype(np.int16)
    return out


def tmats_text() -> str:
    lines = ["G\\PN:flutter_ros bench_ch10", "G\\106:15", f"G\\OD:{START:%m-%d-%Y}",
             "G\\DSI\\N:1", "G\\DSI-1:REC", "G\\DST-1:STO",
             "G\\COM:synthetic air data and accelerometers, bench/bench_ch10.py",
             "R-1\\ID:REC", "R-1\\N:3"]
    for i, (ch, dsi, cdt) in enumerate(((TIME_CHANNEL, "TIME", "TIMEIN"),
                                        (ARINC_CHANNEL, "ADC429", "429IN"),
                                        (ANALOG_CHANNEL, "ACCEL", "ANAIN")), 1):
        lines += [f"R-1\\TK1-{i}:{ch}", f"R-1\\DSI-{i}:{dsi}", f"R-1\\CHE-{i}:T",
                  f"R-1\\CDT-{i}:{cdt}"]
        if cdt == "ANAIN":
            lines.append(f"R-1\\ACH\\N-{i}:{N_ACCEL}")
    return "".join(line + ";\r\n" for line in lines)


def analog_packet(counts: np.ndarray, *, rtc: int, sequence: int) -> bytes:
    """An analog packet (0x21, format 1, packed 16-bit, one CSDW for all subchannels) with the
    whole sample block as one pychapter10 message (AnalogF1 writes its messages' bytes
    back to back, so one message of 1600 bytes = 800 messages of 2)."""
    from chapter10.analog import AnalogF1

    p = AnalogF1(channel_id=ANALOG_CHANNEL, data_type=0x21, rtc=rtc & RTC_MASK,
                 sequence_number=sequence % 256, header_version=0x07, data_checksum=0, mode=0,
                 length=16, subchannel=1, subchannel_count=counts.shape[1], same=1, factor=0)
    p.append(AnalogF1.Message(counts.astype("<i2").tobytes()))
    return bytes(p)


def generate(path: Path, seconds: int) -> dict:
    """Write the recording of ``seconds`` s to ``path`` (atomically); what it holds."""
    t_frames = np.arange(seconds * FRAME_HZ) / FRAME_HZ
    words = arinc_words(t_frames)
    _check_words(t_frames, words)
    rng = np.random.default_rng(20260714)
    packets = {"tmats": 0, "time": 0, "arinc429": 0, "analog": 0}
    tmp = path.with_name(path.name + ".part")
    per_packet = FRAME_HZ // ANALOG_PACKET_HZ
    with open(tmp, "wb", buffering=1 << 20) as f:
        f.write(_tmats_packet(tmats_text()))
        packets["tmats"] += 1
        analog_seq = 0
        for s in range(seconds):
            f.write(_time_packet(START + timedelta(seconds=s), RTC0 + s * RTC_HZ, s))
            packets["time"] += 1
            counts = accel_counts(s * ACCEL_HZ, ACCEL_HZ, rng)
            for k in range(FRAME_HZ):
                rtc = RTC0 + s * RTC_HZ + k * FRAME_RTC
                frame = words[s * FRAME_HZ + k].tolist()
                f.write(_arinc_packet(frame, rtc, packets["arinc429"]))
                packets["arinc429"] += 1
                if k % per_packet == 0:
                    j = k // per_packet
                    f.write(analog_packet(counts[j * INSTANTS:(j + 1) * INSTANTS], rtc=rtc,
                                          sequence=analog_seq))
                    analog_seq += 1
                    packets["analog"] += 1
    os.replace(tmp, path)
    return packets


def recording(work_dir: Path, minutes: float, regenerate: bool) -> tuple[Path, dict]:
    """The cached recording of ``minutes`` (generated when missing or stale) and its facts."""
    seconds = int(round(minutes * 60))
    path = work_dir / f"bench_ch10_{seconds}s.c10"
    meta_path = path.with_suffix(".json")
    meta = {}
    if meta_path.exists():
        try:
            meta = json.loads(meta_path.read_text())
        except ValueError:
            meta = {}
    fresh = (not regenerate and path.exists() and meta.get("version") == GENERATOR_VERSION
             and meta.get("bytes") == path.stat().st_size)
    if not fresh:
        work_dir.mkdir(parents=True, exist_ok=True)
        print(f"  generating {seconds} s of recording into {path} ...", flush=True)
        t0 = time.perf_counter()
        packets = generate(path, seconds)
        meta = {"version": GENERATOR_VERSION, "seconds": seconds, "bytes": path.stat().st_size,
                "packets": packets, "generation_s": time.perf_counter() - t0,
                "generated": time.strftime("%Y-%m-%d %H:%M:%S")}
        meta_path.write_text(json.dumps(meta, indent=1))
        meta["cached"] = False
    else:
        meta["cached"] = True
    return path, meta


# ---------------------------------------------------------------- 1. conversion

def _child_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def convert_once(rec_path: Path, work_dir: Path, run: int, keep: bool, profile: str | None = None,
                 jobs: int | None = None):
    """One ``ch10-to-bag`` child (``jobs`` None: the command's default): (wall s, CPU s,
    stdout lines, bag bytes, return code, stderr)."""
    bag = work_dir / f"bench_ch10_bag_{os.getpid()}_{run}"
    if bag.exists():
        shutil.rmtree(bag)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO)] + [p for p in
                                                       env.get("PYTHONPATH", "").split(os.pathsep) if p])
    cmd = [sys.executable]
    if profile:
        cmd += ["-m", "cProfile", "-o", str(Path(profile).resolve())]
    cmd += ["-m", "solver_core", "ch10-to-bag", str(rec_path.resolve()), "-o", bag.name,
            "--map", str(MAP)] + ([] if jobs is None else ["--jobs", str(jobs)])
    cpu0, t0 = _child_cpu(), time.perf_counter()
    out = subprocess.run(cmd, cwd=work_dir, env=env, capture_output=True, text=True)
    wall, cpu = time.perf_counter() - t0, _child_cpu() - cpu0
    size = _dir_bytes(bag) if bag.exists() else 0
    if bag.exists() and not keep:
        shutil.rmtree(bag)
    return wall, cpu, out.stdout.splitlines(), size, out.returncode, out.stderr.strip(), bag


def expected_messages(seconds: int) -> tuple[int, int]:
    """(Imu, Float64) messages the map should give for ``seconds`` s: 4 accelerometers at
    200 Hz after the decimation filter's start-up (outputs at input m = 80, 90, ...: the
    first one needs a full 81-tap window), three air-data values per 50 Hz frame."""
    factor = ACCEL_HZ // PUBLISH_HZ
    taps = 8 * factor + 1
    n = seconds * ACCEL_HZ
    per_channel = max(0, (n - 1 - (taps - 1)) // factor + 1)
    return N_ACCEL * per_channel, 3 * FRAME_HZ * seconds


def section_conversion(args, rec_path: Path, meta: dict, work_dir: Path) -> dict:
    seconds = meta["seconds"]
    print(f"1. conversion: python -m solver_core ch10-to-bag, {seconds / 60:g} min recording, "
          f"median of {args.repeat} ({_loads()})", flush=True)
    walls, cpus, lines, size, code, err = [], [], [], 0, 0, ""
    baseline = []
    for run in range(args.repeat):
        wall, cpu, lines, size, code, err, bag = convert_once(rec_path, work_dir, run,
                                                              args.keep_bag)
        walls.append(wall)
        cpus.append(cpu)
        print(f"   run {run + 1}: {wall:6.1f} s wall, {cpu:6.1f} s CPU, exit status {code} "
              f"({_loads()})", flush=True)
        if code != 0:
            print(f"   FAILED: {err.splitlines()[-1] if err else '(no message)'}")
            break
        if args.baseline:
            # the one-process path, interleaved so that both see the same machine
            b_wall, b_cpu, *_rest = convert_once(rec_path, work_dir, run + 1000, False, jobs=1)
            baseline.append(b_wall)
            print(f"   run {run + 1}, --jobs 1 (baseline): {b_wall:6.1f} s wall, {b_cpu:6.1f} s "
                  f"CPU ({_loads()})", flush=True)
    wall = statistics.median(walls)
    if baseline:
        print(f"   default (two processes) / --jobs 1: {wall:.1f} s / "
              f"{statistics.median(baseline):.1f} s = {wall / statistics.median(baseline):.2f} "
              "(medians, same run)")
    cpu = statistics.median(cpus)
    messages = None
    if lines and " messages (map " in lines[0]:
        messages = int(lines[0].split(": ")[-1].split(" messages")[0])
    imu, f64 = expected_messages(seconds)
    target = TARGET_CONVERSION_S * seconds / 3600.0
    print("   the command's summary:")
    for line in lines:
        print(f"     {line}")
    print(f"   messages written {messages}; expected {imu + f64} ({imu} Imu + {f64} Float64)"
          + ("" if messages is None else f", difference {messages - (imu + f64)}"))
    print(f"   bag {size / 1e6:.1f} MB{' kept: ' + str(bag) if args.keep_bag else ' (removed)'}; "
          f"recording {meta['bytes'] / 1e6:.1f} MB; {meta['bytes'] / 1e6 / wall:.1f} MB/s in, "
          f"{(messages or 0) / wall / 1e3:.0f} k messages/s out")
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
    print(f"   wall {wall:.1f} s (CPU {cpu:.1f} s; largest child RSS so far {peak:.0f} MB): "
          f"target <= {target:.0f} s for {seconds / 60:g} min "
          f"{'MET' if code == 0 and wall <= target else 'NOT MET'}")
    if args.profile and code == 0:
        _profile(rec_path, work_dir, args.profile)
    if args.breakdown and code == 0:
        section_breakdown(rec_path, work_dir, wall)
    return {"wall": wall, "cpu": cpu, "messages": messages, "expected": imu + f64,
            "bag_mb": size / 1e6, "target": target, "ok": code == 0 and wall <= target,
            "code": code, "seconds": seconds}


def _profile(rec_path: Path, work_dir: Path, path: str) -> None:
    import pstats

    print(f"   profile (one more run under cProfile, not timed) -> {path}", flush=True)
    wall, *_ = convert_once(rec_path, work_dir, 999, False, profile=path)
    stats = pstats.Stats(path)
    total = stats.total_tt

    def where(file, line):
        text = file.replace(str(REPO) + "/", "").split("site-packages/")[-1]
        return f"{text}:{line}"

    print(f"   {wall:.1f} s wall under the profiler ({total:.1f} s profiled); by cumulative "
          "time:")
    wrappers = {"<module>", "run_module", "_run_code", "main", "run", "<built-in method "
                "builtins.exec>"}
    rows = sorted(stats.stats.items(), key=lambda kv: kv[1][3], reverse=True)
    rows = [r for r in rows if r[0][2] not in wrappers and not r[0][0].startswith("<frozen")
            and "__import__" not in r[0][2] and r[0][2] != "_handle_fromlist"][:16]
    for (file, line, name), (cc, nc, tt, ct, _) in rows:
        print(f"     {ct:7.1f} s cum ({100 * ct / total:4.1f} %) {tt:6.1f} s own {nc:>9} calls  "
              f"{name} ({where(file, line)})")
    print("   by own time:")
    for (file, line, name), (cc, nc, tt, ct, _) in sorted(
            stats.stats.items(), key=lambda kv: kv[1][2], reverse=True)[:12]:
        print(f"     {tt:7.1f} s own ({100 * tt / total:4.1f} %) {nc:>9} calls  {name} "
              f"({where(file, line)})")


def section_breakdown(rec_path: Path, work_dir: Path, child_wall: float | None) -> dict:
    """One conversion in this process with a timer on each stage, per packet: reading and
    checking (iter_packets), decoding (Ch10Decoder.feed, per packet type), building the bag
    messages (ch10_bag.step_messages / accel_messages) and writing them (rosbags' Writer,
    as flutter_ros.bags.write_bag does, its close included)."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    from flutter_ros.bags import typestore
    from flutter_ros.ch10_bag import Float64Encoder, ImuEncoder, accel_messages, step_messages
    from solver_core.telemetry.air_data import AirDataStep
    from solver_core.telemetry.ch10_stream import iter_packets, open_recording
    from solver_core.telemetry.decoder import Ch10Decoder
    from solver_core.telemetry.telemetry_map import load_map

    print(f"   breakdown: one conversion in this process, each stage timed ({_loads()}):",
          flush=True)
    name = rec_path.name
    telemetry_map = load_map(MAP)
    decoder = Ch10Decoder(telemetry_map, where=name)
    float64 = Float64Encoder()
    imus = {a.name: ImuEncoder(a.name) for a in telemetry_map.accelerometers}
    bag = work_dir / f"bench_ch10_breakdown_{os.getpid()}"
    if bag.exists():
        shutil.rmtree(bag)
    clock = time.perf_counter
    read = build = write = 0.0
    by_type: dict[int, float] = {}
    n_packets = n_messages = 0
    start = clock()
    try:
        writer = Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP)
        writer.open()
        connections = {}
        with open_recording(rec_path) as stream:
            packets = iter_packets(stream, name)
            while True:
                t0 = clock()
                raw = next(packets, None)
                t1 = clock()
                read += t1 - t0
                if raw is None:
                    break
                n_packets += 1
                items = decoder.feed(raw)
                t2 = clock()
                by_type[raw.data_type] = by_type.get(raw.data_type, 0.0) + t2 - t1
                messages = []
                for item in items:
                    if isinstance(item, AirDataStep):
                        messages.extend(step_messages(item, float64))
                    else:
                        messages.extend(accel_messages(item, imus[item.name]))
                t3 = clock()
                build += t3 - t2
                for m in messages:
                    key = (m.topic, m.msgtype)
                    if key not in connections:
                        connections[key] = writer.add_connection(m.topic, m.msgtype,
                                                                 typestore=typestore())
                    writer.write(connections[key], int(m.timestamp), m.data)
                write += clock() - t3
                n_messages += len(messages)
        t0 = clock()
        writer.close()
        write += clock() - t0
    finally:
        shutil.rmtree(bag, ignore_errors=True)
    total = clock() - start
    decode = sum(by_type.values())
    kinds = {0x38: "ARINC 429", 0x21: "analog", 0x11: "time", 0x01: "TMATS"}
    print(f"     {n_packets} packets, {n_messages} messages: {total:.1f} s in all")
    print(f"     read + check packets {read:6.1f} s ({100 * read / total:4.1f} %)")
    print(f"     decode               {decode:6.1f} s ({100 * decode / total:4.1f} %): "
          + ", ".join(f"{kinds.get(k, hex(k))} {v:.1f} s" for k, v in sorted(
              by_type.items(), key=lambda kv: -kv[1])))
    print(f"     build bag messages   {build:6.1f} s ({100 * build / total:4.1f} %)")
    print(f"     write them (rosbags) {write:6.1f} s ({100 * write / total:4.1f} %)"
          + ("" if child_wall is None else
             f"; the command took {child_wall:.1f} s (start-up and imports, and this "
             "machine's variation between runs)"))
    return {"read": read, "decode": decode, "build": build, "write": write, "total": total}


# ---------------------------------------------------------------- 2. the bridge

def iter_raw_packets(path: Path):
    """(rtc, bytes) of every packet of the recording (header length field only)."""
    with open(path, "rb", buffering=1 << 20) as f:
        while True:
            header = f.read(24)
            if len(header) < 24:
                return
            length = int.from_bytes(header[4:8], "little")
            yield int.from_bytes(header[16:22], "little"), header + f.read(length - 24)


def _free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def section_bridge(args, rec_path: Path, meta: dict) -> dict:
    import rclpy
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from diagnostic_msgs.msg import DiagnosticArray
    from flutter_ros_msgs.msg import AirData
    from sensor_msgs.msg import Imu

    from bench_monitor import _WaitSetPump
    from flutter_ros.processes import (clean_shared_memory, free_domain_id, ros_environment,
                                       start_node, stop_node)
    from solver_core.telemetry.telemetry_map import load_map

    span = min(args.warmup + args.bridge_seconds, meta["seconds"])
    window = span - args.warmup
    if window <= 0:
        print(f"2. bridge: the recording ({meta['seconds']} s) is shorter than the warm-up; "
              "skipped")
        return {}
    names = [a.name for a in load_map(MAP).accelerometers]
    port = _free_udp_port()
    domain = free_domain_id(os.getpid() + 53)
    os.environ.update(ros_environment(domain))
    log = Path("/tmp") / f"bench_ch10_bridge_{os.getpid()}.log"
    load0 = os.getloadavg()
    print(f"2. bridge: ch10_bridge on UDP 127.0.0.1:{port}, ROS_DOMAIN_ID {domain}; "
          f"{args.warmup:g} s warm-up + {window:g} s measured at recorded speed "
          f"({_loads(load0)}); log {log}", flush=True)
    proc = start_node("ch10_bridge", domain, [], {"source": "udp", "port": port,
                                                  "map_path": str(MAP)}, log_path=log)
    context = rclpy.context.Context()
    rclpy.init(args=[], context=context)
    node = Node("bench_ch10_listener", context=context)
    qos = QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE)
    got = {"air": 0, "imu": 0}
    diag: dict = {}
    phase = ["before"]

    def on_air(msg, now=None):
        got["air"] += 1

    def on_imu(msg, now=None):
        got["imu"] += 1

    def on_diag(msg, now=None):
        for s in msg.status:
            if s.name.endswith("telemetry"):
                values = {kv.key: kv.value for kv in s.values}
                values["_level"], values["_message"] = int.from_bytes(s.level, "little") \
                    if isinstance(s.level, bytes) else int(s.level), s.message
                values["_phase"] = phase[0]
                diag.clear()
                diag.update(values)

    subs = [(node.create_subscription(AirData, "/air_data/sample", on_air, qos), on_air)]
    subs += [(node.create_subscription(Imu, f"/flutter/accel/{n}", on_imu, qos), on_imu)
             for n in names]
    subs.append((node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, qos),
                 on_diag))
    pump = _WaitSetPump(context, subs)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sent = {"packets": 0, "datagrams": 0, "bytes": 0}
    result: dict = {}
    try:
        t_ready = time.monotonic()
        end = t_ready + 60.0
        while time.monotonic() < end and not (diag and all(s.get_publisher_count()
                                                           for s, _ in subs)):
            if proc.poll() is not None:
                break
            pump.spin_once(0.05)
        if proc.poll() is not None or not diag:
            tail = log.read_text(errors="replace").splitlines()[-5:] if log.exists() else []
            print("   the bridge did not come up: " + " | ".join(tail))
            return {}
        ready_s = time.monotonic() - t_ready
        seq = 0
        t0 = time.perf_counter()
        rtc_first = None
        marks = None                     # at the start of the measured window
        phase[0] = "stream"
        for rtc, raw in iter_raw_packets(rec_path):
            if rtc_first is None:
                rtc_first = rtc
            at = ((rtc - rtc_first) % (1 << 48)) / RTC_HZ
            if at >= span:
                break
            due = t0 + at
            while True:
                left = due - time.perf_counter()
                if left <= 0:
                    break
                pump.spin_once(min(left, 0.002))
            if marks is None and at >= args.warmup:
                marks = {"cpu": _proc_cpu_seconds(proc.pid),
                         "threads": _threads_cpu_seconds(proc.pid),
                         "me": _proc_cpu_seconds(os.getpid()), "wall": time.perf_counter(),
                         "packets": sent["packets"], "air": got["air"], "imu": got["imu"]}
            for d in udp_datagrams(raw, seq):
                sock.sendto(d, ("127.0.0.1", port))
                seq += 1
                sent["datagrams"] += 1
                sent["bytes"] += len(d)
            sent["packets"] += 1
            pump.spin_once(0.0)
        # the window ends at the last packet's due time plus what it leaves to the next one
        while time.perf_counter() < t0 + span:
            pump.spin_once(0.002)
        wall = time.perf_counter() - marks["wall"]
        cpu = _proc_cpu_seconds(proc.pid) - marks["cpu"]
        threads = _threads_cpu_seconds(proc.pid) - marks["threads"]
        me = _proc_cpu_seconds(os.getpid()) - marks["me"]
        lag = time.perf_counter() - (t0 + span)
        window_counts = {k: got[k] - marks[k] for k in ("air", "imu")}
        window_packets = sent["packets"] - marks["packets"]
        load1 = os.getloadavg()
        rss = _rss_mb(proc.pid)
        # settle: everything delivered, and a diagnostics status taken after the last packet
        phase[0] = "after"
        diag.clear()
        settle_end = time.monotonic() + 5.0
        while time.monotonic() < settle_end and not (
                diag and diag.get("_phase") == "after"
                and str(diag.get("packets")) == str(sent["packets"])):
            pump.spin_once(0.02)
        drain_end = time.monotonic() + 0.5
        while time.monotonic() < drain_end:
            pump.spin_once(0.02)
        alive = proc.poll() is None
        result = {"share": cpu / wall, "threads_share": threads / wall, "me": me / wall,
                  "wall": wall, "window_packets": window_packets, "window": window_counts,
                  "sent": dict(sent), "got": dict(got), "diag": dict(diag), "alive": alive,
                  "ready_s": ready_s, "lag": lag, "rss": rss, "load0": load0, "load1": load1,
                  "span": span}
    finally:
        sock.close()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
        code = stop_node(proc)
        clean_shared_memory()
    result["exit"] = code
    _print_bridge(result, names)
    return result


def _rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


def _print_bridge(r: dict, names) -> None:
    d = r["diag"]
    wall = r["wall"]

    def num(key):
        v = d.get(key)
        return int(v) if isinstance(v, str) and v.isdigit() else v

    published_imu = sum(num(f"accel_{n}_published") or 0 for n in names)
    published_air = num("air_data_published")
    print(f"   bridge up and matched in {r['ready_s']:.1f} s; stream of {r['span']:g} s sent "
          f"(ended {r['lag'] * 1e3:+.0f} ms from its schedule)")
    print(f"   measured window {wall:.1f} s: {r['window_packets']} packets sent "
          f"({r['window_packets'] / wall:.1f}/s); received here AirData {r['window']['air']} "
          f"({r['window']['air'] / wall:.1f}/s), Imu {r['window']['imu']} "
          f"({r['window']['imu'] / wall:.1f}/s)")
    print(f"   CPU share of the bridge {r['share']:.3f} of one core (its live threads "
          f"{r['threads_share']:.3f}; this feeder and listener {r['me']:.3f}); "
          f"{r['share'] * 1e6 / max(1, r['window_packets'] / wall):.0f} us per packet, "
          f"{r['share'] * 1e6 / max(1, (r['window']['air'] + r['window']['imu']) / wall):.0f} "
          f"us per message published; "
          f"RSS {r['rss']:.0f} MB")
    s = r["sent"]
    print(f"   whole stream: sent {s['packets']} packets in {s['datagrams']} datagrams "
          f"({s['bytes'] / 1e6:.2f} MB); received here AirData {r['got']['air']}, "
          f"Imu {r['got']['imu']}")
    settled = d.get("_phase") == "after"
    print(f"   the bridge's last diagnostics{'' if settled else ' (NOT after the stream)'}: "
          f"level {d.get('_level')} {d.get('_message')!r}")
    print(f"     packets {num('packets')} (sent {s['packets']}), datagrams lost "
          f"{num('datagrams_lost')}, damaged packets {num('damaged_packets')}, untimed "
          f"{num('untimed_packets')}, words {num('words')}; time source "
          f"{d.get('time_source')!r}")
    print(f"     published AirData {published_air} (received {r['got']['air']}, lost "
          f"{(published_air or 0) - r['got']['air']}), Imu {published_imu} (received "
          f"{r['got']['imu']}, lost {published_imu - r['got']['imu']}); refused "
          + (", ".join(f"{k[8:]} {v}" for k, v in d.items() if k.startswith("refused_"))
             or "none"))
    print(f"   bridge process {'alive' if r['alive'] else 'DIED'} at the end; exit status "
          f"{r['exit']} after SIGINT; {_loads(r['load0'])} before, {_loads(r['load1'])} at "
          "the end of the window")
    print(f"   CPU share {r['share']:.3f}: target <= {TARGET_BRIDGE_SHARE:.2f} "
          f"{'MET' if r['share'] <= TARGET_BRIDGE_SHARE else 'NOT MET'}")


# ---------------------------------------------------------------- main

def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--minutes", type=float, default=60.0,
                        help="length of the recording converted (default 60)")
    parser.add_argument("--repeat", type=int, default=1,
                        help="conversion runs, the median reported (default 1)")
    parser.add_argument("--work-dir", default=str(DEFAULT_WORK_DIR),
                        help="cache of the recording, and where bags are written "
                             "(default out/bench_ch10)")
    parser.add_argument("--regenerate", action="store_true",
                        help="generate the recording even if a cached one fits")
    parser.add_argument("--bridge-seconds", type=float, default=60.0,
                        help="s of streaming measured (default 60)")
    parser.add_argument("--warmup", type=float, default=5.0,
                        help="s of streaming before the measured window (default 5)")
    parser.add_argument("--no-baseline", dest="baseline", action="store_false",
                        help="skip the --jobs 1 runs (the one-process baseline)")
    parser.add_argument("--skip-conversion", action="store_true")
    parser.add_argument("--skip-bridge", action="store_true")
    parser.add_argument("--keep-bag", action="store_true", help="keep the converted bag")
    parser.add_argument("--profile", metavar="FILE.prof",
                        help="one more conversion under cProfile; print its top functions")
    parser.add_argument("--breakdown", action="store_true",
                        help="time reading, decoding, building and writing separately in this "
                             "process (four more passes over the recording)")
    args = parser.parse_args(argv)
    if args.minutes <= 0 or args.repeat < 1 or args.bridge_seconds <= 0 or args.warmup < 0:
        parser.error("--minutes, --repeat, --bridge-seconds must be positive, --warmup >= 0")
    work_dir = Path(args.work_dir).resolve()
    start_load = os.getloadavg()
    print(f"bench_ch10: {os.cpu_count()} cores, {_loads(start_load)}; recording "
          f"{args.minutes:g} min, work dir {work_dir}", flush=True)
    # the bridge streams the first warm-up + window seconds: a recording at least that long
    need_minutes = max(args.minutes, 0.0 if args.skip_bridge else
                       (args.warmup + args.bridge_seconds + 1.0) / 60.0)
    rec_path, meta = recording(work_dir, args.minutes, args.regenerate)
    print(f"  recording {rec_path.name}: {meta['bytes'] / 1e6:.1f} MB, packets "
          + ", ".join(f"{k} {v}" for k, v in meta["packets"].items())
          + f"; generated in {meta['generation_s']:.1f} s"
          + (f" (cached, made {meta['generated']})" if meta["cached"] else ""), flush=True)
    conv = bridge = {}
    if not args.skip_conversion:
        conv = section_conversion(args, rec_path, meta, work_dir)
    if not args.skip_bridge:
        bridge_rec, bridge_meta = rec_path, meta
        if need_minutes > args.minutes:
            bridge_rec, bridge_meta = recording(work_dir, need_minutes, args.regenerate)
        bridge = section_bridge(args, bridge_rec, bridge_meta)
    print(f"bench_ch10: summary ({_loads()} at the end, {_loads(start_load)} at the start; "
          f"{os.cpu_count()} cores)")
    print(f"  recording: {meta['seconds'] / 60:g} min, {meta['bytes'] / 1e6:.1f} MB, generated "
          f"in {meta['generation_s']:.1f} s{' (cached)' if meta['cached'] else ''}")
    if conv:
        print(f"  conversion: {conv['wall']:.1f} s wall (median of {args.repeat}; CPU "
              f"{conv['cpu']:.1f} s), {conv['messages']} messages (expected "
              f"{conv['expected']}), bag {conv['bag_mb']:.0f} MB; target <= "
              f"{conv['target']:.0f} s: {'MET' if conv['ok'] else 'NOT MET'}")
    if bridge:
        d = bridge["diag"]
        print(f"  bridge: CPU share {bridge['share']:.3f} of one core over {bridge['wall']:.0f} s; "
              f"AirData {bridge['window']['air'] / bridge['wall']:.1f}/s, Imu "
              f"{bridge['window']['imu'] / bridge['wall']:.1f}/s received; packets "
              f"{d.get('packets')} received of {bridge['sent']['packets']} sent, datagrams lost "
              f"{d.get('datagrams_lost')}; target <= {TARGET_BRIDGE_SHARE:.2f}: "
              f"{'MET' if bridge['share'] <= TARGET_BRIDGE_SHARE else 'NOT MET'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
