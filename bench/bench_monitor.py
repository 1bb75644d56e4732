"""Monitor speed and load over DDS: latency input -> output, CPU share, memory growth,
samples answered and dropped.

    .venv/bin/python bench/bench_monitor.py [--duration 60] [--rate 100] [--table T]
                                            [--no-matched-point] [--qos reliable|sensor_data]
                                            [--mach-lag 0] [--warmup 10] [--stale-timeout 1]
                                            [--load N] [-p NAME:=VALUE ...] [--monitor-tree DIR]
                                            [--stamped] [--receiver wait_set|executor]

Starts the monitor as a separate process (loopback only, own ROS_DOMAIN_ID) on a 10-mode
table (default: the bundled BEM table of the HA145 aluminium wing), feeds it density,
altitude and Mach at ``--rate`` Hz for ``--duration`` s of a slow constant-altitude
acceleration (each Mach value distinct, so every answer names its sample), and prints:

- latency from publishing a sample's Mach value to receiving its answer, the typed
  FlutterMargin on ``/flutter/status`` (one per answer), p50/p99/max (answered samples
  only), as ratios to the in-process baseline, and the share of the samples sent that
  were answered within their period (1/``--rate``); the same to the sample's
  ``/diagnostics`` status where the monitor publishes one per answer (before issue 18, or
  ``-p diagnostics_period:=0.0``), and the rate of ``/diagnostics`` messages
- samples sent, answered (seen here), dropped as the monitor's own diagnostics count them
  (``dropped_samples``, read off the watchdog status that follows the end of the feed, when
  everything has settled), compared with sent − answered; values that never reached the
  monitor (sent − ``samples_received``) and answers lost on the way back
- CPU share of the monitor process and of this feeder (utime + stime over wall time; 1.0 =
  one core) during the feed, and of the ``--load`` burners
- the load average (``os.getloadavg``) before the run and at the end of the feed
- resident memory of the monitor before the feed, after ``--warmup`` s of it, the largest
  and at the end; the growth after warm-up (target < 10 MB)
- the baseline measured in the same run: MonitorCore alone in this process on the same
  inputs (no DDS), p50/p99 per sample, and the ratio of the DDS p50 to it.

Targets (issue 5): p99 <= 10 ms at 100 Hz, no lost samples in reliable mode, memory flat.
Issue 6 (load): at 1 kHz the monitor cannot solve every sample (about 1 ms each in-process);
it must not crash, must keep memory flat, and must count every sample it drops.
Issue 18 (fast path): 100 Hz quiet p50 <= 1.5 ms, p99 <= 3 ms, nothing dropped; 100 Hz with
``--load 1`` (one process keeping a core busy) p99 <= 10 ms and >= 99.9 % of the samples
answered within their period; 400 Hz keeps up or drops only superseded samples, memory
flat; monitor CPU share at 100 Hz below 0.35 of a core.

``--load N`` starts N CPU burners (``python -c 'while True: pass'``) before the baseline and
stops them by their PIDs at the end. ``-p NAME:=VALUE`` passes a parameter to the monitor
(e.g. ``-p diagnostics_period:=0.0``, ``-p executor:=events``; repeatable).
``--feeder-priority N`` puts this feeder under SCHED_FIFO (where permitted): on a busy
machine the latency is then the monitor's, not the feeder's own wait for a core.
``--stamped`` feeds one flutter_ros_msgs/AirData per sample on ``/air_data/sample``
(Mach, density and altitude together) instead of the three Float64 topics.
``--monitor-tree DIR`` runs the monitor of another checkout (its ``flutter_ros`` first on
the monitor's PYTHONPATH; e.g. the commit before a change, for before/after figures).
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

# One BLAS thread here too (before numpy is imported), as in the monitor node: idle OpenBLAS
# workers of this feeder spinning on the second core would slow the monitor it measures.
for _blas_threads in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_blas_threads, "1")


def _proc_cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _proc_rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


def _percentile(values, q):
    if not values:
        return float("nan")
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q / 100.0 * (len(ordered) - 1))))]


def _loads(averages) -> str:
    return "/".join(f"{x:.2f}" for x in averages)


def _flight(n, rate):
    from solver_core.flutter import standard_atmosphere

    altitude = 16000.0
    density = standard_atmosphere(altitude)[2]
    return [(1.5 + 0.3 * i / max(n - 1, 1), density, altitude) for i in range(n)]


def baseline(table, samples, params, gap: float = 0.0):
    """Per-sample seconds of MonitorCore on the same inputs, in this process, back to back
    or with ``gap`` s asleep before each sample (the feed's cadence: bench_ros_floor)."""
    from flutter_ros.monitor_core import MonitorCore, MonitorSettings
    from flutter_ros.table_solver import TableSolver
    from solver_core.flutter import standard_atmosphere

    solver = TableSolver(table, structural_damping=params["structural_damping"],
                         speed_range=(params["speed_min"], params["speed_max"]))
    solver.warm_up()
    core = MonitorCore(solver, MonitorSettings(matched_point=params["matched_point"],
                                               stale_timeout=60.0), standard_atmosphere)
    times = []
    for i, (m, rho, h) in enumerate(samples):
        core.on_input("density", rho, i * 0.01)
        core.on_input("altitude", h, i * 0.01)
        if gap:
            time.sleep(gap)
        start = time.perf_counter()
        core.on_input("mach", m, i * 0.01)
        times.append(time.perf_counter() - start)
    return times


def main(argv=None) -> int:
    from flutter_ros.make_flights import DEFAULT_TABLE

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=60.0, help="s of feeding (default 60)")
    parser.add_argument("--rate", type=float, default=100.0, help="samples per s (default 100)")
    parser.add_argument("--table", default=str(DEFAULT_TABLE))
    parser.add_argument("--no-matched-point", dest="matched_point", action="store_false")
    parser.add_argument("--qos", choices=("reliable", "sensor_data"), default="reliable")
    # Measured (reliable, load ~0.8): back to back lost 0 of 8000 samples; with flutter-replay's
    # 2 ms lag 13 of 11000 closed incomplete (Mach overtook its density anyway), so the
    # default is an air-data computer's back-to-back cycle.
    parser.add_argument("--mach-lag", type=float, default=0.0,
                        help="s between density/altitude and Mach (flutter-replay: 0.002); "
                             "0 publishes the three back to back (default)")
    parser.add_argument("--warmup", type=float, default=10.0,
                        help="s of feeding after which memory growth is counted (default 10)")
    parser.add_argument("--stale-timeout", type=float, default=1.0,
                        help="the monitor's stale_timeout, s (default 1): its watchdog status "
                             "after the feed carries the settled counts")
    parser.add_argument("--load", type=int, default=0,
                        help="CPU burner processes to run during the whole measurement (default 0)")
    parser.add_argument("-p", dest="monitor_params", action="append", default=[],
                        metavar="NAME:=VALUE", help="a monitor parameter (repeatable)")
    parser.add_argument("--monitor-tree", help="run the monitor from this source tree")
    parser.add_argument("--feeder-priority", type=int, default=0,
                        help="SCHED_FIFO priority of this feeder's threads (0: normal), so that on "
                             "a busy machine the figures are the monitor's, not the feeder's "
                             "waits for a core")
    parser.add_argument("--stamped", action="store_true",
                        help="feed the stamped AirData input instead of the three Float64 topics")
    parser.add_argument("--receiver", choices=("wait_set", "executor"), default="wait_set",
                        help="how this feeder takes the answers during the feed: on a wait set "
                             "of its own, timed as the wait returns (default), or with rclpy's "
                             "SingleThreadedExecutor (as before issue 18's fast path; adds the "
                             "executor's own dispatch to every latency)")
    parser.add_argument("--trace", help="write sample, sent (s from the feed start), latency "
                        "(ms, empty: dropped) per sample to this CSV file")
    args = parser.parse_args(argv)
    if args.trace:
        from solver_core.output_paths import OutputPathError, check_output

        try:
            check_output(args.trace, label="--trace", inputs=[args.table])   # before the feed
        except OutputPathError as exc:
            parser.error(str(exc))

    extra = {}
    for item in args.monitor_params:
        name, sep, value = item.partition(":=")
        if not sep or not name:
            parser.error(f"-p {item!r}: expected NAME:=VALUE")
        extra[name] = _param_value(name, value)
    burners = [_start_burner() for _ in range(max(0, args.load))]
    try:
        return _run(args, extra, burners)
    finally:
        for b in burners:      # by PID, each one this script started
            b.kill()
            b.wait()


def _param_value(name: str, text: str):
    """A -p value of the type of the monitor's parameter ``name`` (bool, int, float, str)."""
    from flutter_ros.monitor_node import PARAMETERS

    spec = {s.name: s for s in PARAMETERS}.get(name)
    if spec is not None and isinstance(spec.default, str):
        # rcl reads a -p value as YAML ("1" would be an integer): quoted, it is the string
        return "'" + text.replace("'", "''") + "'"
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _start_burner():
    """One process that keeps a core busy until killed."""
    import subprocess

    return subprocess.Popen([sys.executable, "-S", "-c", "while True: pass"],
                            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)


class _WaitSetPump:
    """A receiving side without rclpy's executor (the feeder's during the feed, both sides
    of bench_ros_floor's echo): one wait set on ``subscriptions`` ((subscription, callback)
    pairs), the arrival time read as the wait returns (before any Python dispatch), then
    every waiting message taken and handed to its callback with that time. (rclpy's executor, rebuilding its wait set and
    dispatching in Python, added about 0.3-0.6 ms to every measured latency here.)"""

    def __init__(self, context, subscriptions):
        from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy

        self._subscriptions = subscriptions
        self._wait_set = _rclpy.WaitSet(len(subscriptions), 0, 0, 0, 0, 0, context.handle)

    def spin_once(self, timeout_sec: float) -> None:
        ws = self._wait_set
        ws.clear_entities()
        for sub, _ in self._subscriptions:
            ws.add_subscription(sub.handle)
        ws.wait(max(0, int(timeout_sec * 1e9)))
        now = time.perf_counter()
        for sub, callback in self._subscriptions:
            while True:
                with sub.handle:
                    got = sub.handle.take_message(sub.msg_type, sub.raw)
                if got is None:
                    break
                callback(got[0], now)


def _run(args, extra, burners) -> int:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
    from diagnostic_msgs.msg import DiagnosticArray
    from flutter_ros_msgs.msg import FlutterMargin
    from std_msgs.msg import Float64

    from flutter_ros.diagnostics import STATUS_NAME, level_name
    from flutter_ros.processes import (clean_shared_memory, free_domain_id, ros_environment,
                                       start_node, stop_node)
    from solver_core.tables import load_table

    params = {"table_path": args.table, "input_qos": args.qos, "input_depth": 10000,
              "stale_timeout": args.stale_timeout, "matched_point": args.matched_point,
              "structural_damping": 0.03, "speed_min": 100.0, "speed_max": 2000.0}
    params.update(extra)
    load0 = os.getloadavg()
    n = int(round(args.duration * args.rate))
    samples = _flight(n, args.rate)
    modes = load_table(args.table).n_modes
    base = baseline(args.table, samples[: min(n, 300)], params)

    domain = free_domain_id(os.getpid() + 37)
    os.environ.update(ros_environment(domain))
    log = Path("/tmp") / f"bench_monitor_{os.getpid()}.log"
    launcher = None
    if args.monitor_tree:
        # the venv's editable install puts this tree first on sys.path, ahead of
        # PYTHONPATH: a launcher puts the other tree before it
        tree = str(Path(args.monitor_tree).resolve())
        launcher = Path("/tmp") / f"bench_monitor_{os.getpid()}_launcher.sh"
        code = (f"import sys; sys.path.insert(0, {tree!r}); "
                f"from flutter_ros.monitor_node import main; sys.exit(main())")
        launcher.write_text(f"#!/bin/sh\nexec {sys.executable} -c \"{code}\" \"$@\"\n")
        launcher.chmod(0o755)
    proc = start_node("monitor", domain, [REPO / "config/monitor.yaml"], params, log_path=log,
                      executable=str(launcher) if launcher else None)
    context = rclpy.context.Context()
    rclpy.init(args=[], context=context)
    node = Node("bench_monitor_feeder", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    qos = (QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE)
           if args.qos == "reliable" else qos_profile_sensor_data)
    if args.stamped:
        from flutter_ros_msgs.msg import AirData

        pubs = {"sample": node.create_publisher(AirData, "/air_data/sample", qos)}
        air = AirData()
    else:
        pubs = {k: node.create_publisher(Float64, f"/air_data/{k}", qos)
                for k in ("density", "altitude", "mach")}
    sent_at: dict[str, float] = {}
    latency: dict[str, float] = {}        # Mach -> FlutterMargin on /flutter/status
    diag_latency: dict[str, float] = {}   # Mach -> its /diagnostics status, when there is one
    seen = {"answers": 0, "stale": 0, "twice": 0,   # stale: STALE answers during the feed
            "diag_feed": 0}                          # /diagnostics messages during the feed
    counts: dict[str, int] = {}       # the monitor's counts, from its latest status
    phase = ["before"]                # before, feed, after (the feed)

    def on_answer(msg, now=None):
        now = time.perf_counter() if now is None else now
        if msg.level == FlutterMargin.STALE:
            # the watchdog (or an incomplete sample): no sample's answer to time
            seen["stale"] += phase[0] == "feed"
            return
        seen["answers"] += 1
        key = repr(float(msg.mach))
        if key in latency:
            seen["twice"] += 1
        elif key in sent_at:
            latency[key] = now - sent_at[key]

    def on_diag(msg, now=None):
        now = time.perf_counter() if now is None else now
        seen["diag_feed"] += phase[0] == "feed"
        for s in msg.status:
            if s.name != STATUS_NAME:
                continue
            values = {kv.key: kv.value for kv in s.values}
            key = values.get("input_mach")
            if level_name(s.level) != "STALE" and key in sent_at and key not in diag_latency:
                diag_latency[key] = now - sent_at[key]
            if values.get("samples_received", "").isdigit():
                fresh = {k: int(v) for k, v in values.items()
                         if k.startswith(("samples_", "dropped_")) and v.isdigit()}
                if fresh["samples_received"] >= counts.get("samples_received", -1):
                    counts.clear()
                    counts.update(fresh)
                    counts["stale_after_feed"] = int(phase[0] == "after"
                                                     and level_name(s.level) == "STALE")

    out_qos = QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE)
    diag_sub = node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, out_qos)
    status_sub = node.create_subscription(FlutterMargin, "/flutter/status", on_answer, out_qos)
    pump = executor
    if args.receiver == "wait_set":
        pump = _WaitSetPump(context, [(status_sub, on_answer), (diag_sub, on_diag)])
    rss_trace = []
    feeder_rt = []
    if args.feeder_priority:
        from flutter_ros.scheduling import apply as apply_scheduling

        feeder_rt = apply_scheduling("", args.feeder_priority)
    try:
        end = time.monotonic() + 60.0
        while time.monotonic() < end and not (
                all(p.get_subscription_count() for p in pubs.values())
                and node.count_publishers("/diagnostics") and status_sub.get_publisher_count()):
            executor.spin_once(timeout_sec=0.05)
        deadline = time.monotonic() + 2.0
        while time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        rss0 = _proc_rss_mb(proc.pid)
        cpu0, own0, wall0 = _proc_cpu_seconds(proc.pid), _proc_cpu_seconds(os.getpid()), time.monotonic()
        burn0 = sum(_proc_cpu_seconds(b.pid) for b in burners)
        period = 1.0 / args.rate
        phase[0] = "feed"
        t0 = time.perf_counter()
        next_rss = t0
        for i, (m, rho, h) in enumerate(samples):
            due = t0 + i * period
            while True:
                left = due - time.perf_counter()
                if left <= 0:
                    break
                pump.spin_once(timeout_sec=min(left, 0.002))
            key = repr(float(m))
            if args.stamped:
                air.header.stamp = node.get_clock().now().to_msg()
                air.mach, air.density, air.altitude = float(m), rho, h
                sent_at[key] = time.perf_counter()
                pubs["sample"].publish(air)
            else:
                pubs["density"].publish(Float64(data=rho))
                pubs["altitude"].publish(Float64(data=h))
                lag_end = time.perf_counter() + args.mach_lag
                while time.perf_counter() < lag_end:
                    pump.spin_once(timeout_sec=max(0.0, min(lag_end - time.perf_counter(),
                                                            0.001)))
                sent_at[key] = time.perf_counter()
                pubs["mach"].publish(Float64(data=float(m)))
            pump.spin_once(timeout_sec=0.0)
            if sent_at[key] >= next_rss:
                rss_trace.append((sent_at[key] - t0, _proc_rss_mb(proc.pid)))
                next_rss += 1.0
        feed_wall = time.perf_counter() - t0
        wall = time.monotonic() - wall0
        cpu = (_proc_cpu_seconds(proc.pid) - cpu0) / wall
        own = (_proc_cpu_seconds(os.getpid()) - own0) / wall
        burn = (sum(_proc_cpu_seconds(b.pid) for b in burners) - burn0) / wall
        load1 = os.getloadavg()
        phase[0] = "after"
        # settle: every sample answered or counted; the watchdog status that follows the
        # end of the feed (stale_timeout later) carries the final counts
        drain = time.monotonic() + 5.0 + 3.0 * args.stale_timeout
        while time.monotonic() < drain and not counts.get("stale_after_feed"):
            executor.spin_once(timeout_sec=0.01)
        rss1 = _proc_rss_mb(proc.pid)
        alive = proc.poll() is None
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)
        code = stop_node(proc)
        clean_shared_memory()

    lat_ms = [v * 1e3 for v in latency.values()]
    diag_ms = [v * 1e3 for v in diag_latency.values()]
    if args.trace:
        from solver_core.fileio import atomic_write

        def write_trace(tmp):
            with open(tmp, "w") as f:
                f.write("sample,sent_s,latency_ms\n")
                for i, (m, _, _) in enumerate(samples):
                    key = repr(float(m))
                    lat = latency.get(key)
                    f.write(f"{i},{sent_at[key] - t0:.6f},{'' if lat is None else f'{lat * 1e3:.3f}'}\n")

        atomic_write(args.trace, write_trace)
    base_ms = [v * 1e3 for v in base]
    b50, b99 = statistics.median(base_ms), _percentile(base_ms, 99)
    p50, p99 = _percentile(lat_ms, 50), _percentile(lat_ms, 99)
    answered = len(latency)
    period_ms = 1e3 / args.rate
    in_period = sum(v <= period_ms for v in lat_ms)
    print(f"bench_monitor: {modes}-mode table {Path(args.table).name}, {args.rate:g} Hz for "
          f"{args.duration:g} s ({n} samples, fed in {feed_wall:.1f} s), QoS {args.qos}, "
          f"matched point {'on' if args.matched_point else 'off'}, "
          f"{'stamped AirData input' if args.stamped else f'Mach lag {args.mach_lag * 1e3:g} ms'}, "
          f"--load {len(burners)}, receiver {args.receiver}; monitor parameters {extra or 'as config/monitor.yaml'}"
          f"{'; monitor from ' + args.monitor_tree if args.monitor_tree else ''}")
    ran = [line.split("flutter_ros from", 1)[1].strip() for line in
           log.read_text(errors="replace").splitlines() if "flutter_ros from" in line]
    print(f"  monitor's flutter_ros: {ran[0] if ran else '(not in its log)'}"
          + (f"; feeder {'; '.join(feeder_rt)}" if feeder_rt else ""))
    print(f"  load average (1/5/15 min) before {_loads(load0)}, at the end of the feed "
          f"{_loads(load1)}")
    print(f"  latency Mach -> answer (FlutterMargin on /flutter/status, answered samples): "
          f"p50 {p50:.2f} ms, p99 {p99:.2f} ms, max {max(lat_ms, default=float('nan')):.2f} ms; "
          f"= {p50 / b50:.2f} x / {p99 / b99:.2f} x the baseline's p50 / p99")
    print(f"  answered within the period ({period_ms:g} ms): {in_period} of {n} sent "
          f"({100.0 * in_period / n:.2f} %)")
    print(f"  /diagnostics: {seen['diag_feed']} messages during the feed "
          f"({seen['diag_feed'] / feed_wall:.1f} per s); per-sample statuses {len(diag_ms)}"
          + (f", latency Mach -> status p50 {_percentile(diag_ms, 50):.2f} ms, p99 "
             f"{_percentile(diag_ms, 99):.2f} ms, max {max(diag_ms):.2f} ms"
             if len(diag_ms) > answered // 2 else ""))
    dropped = counts.get("dropped_samples")
    print(f"  samples: sent {n}, answered {answered} (seen here), sent - answered {n - answered}; "
          f"the monitor's diagnostics{'' if counts.get('stale_after_feed') else ' (NOT settled)'}: "
          f"received {counts.get('samples_received')}, answered {counts.get('samples_answered')}, "
          f"dropped {dropped} (superseded {counts.get('dropped_superseded')}, incomplete "
          f"{counts.get('dropped_incomplete')})")
    if dropped is not None:
        unseen = n - counts["samples_received"]
        print(f"  check: dropped {dropped} {'==' if dropped == n - answered else '!='} sent - "
              f"answered {n - answered}; never reached the monitor {unseen}; answers lost on "
              f"the way back {counts['samples_answered'] - answered}; answered twice "
              f"{seen['twice']}; STALE answers during the feed {seen['stale']}")
    print(f"  CPU share during the feed: monitor {cpu:.3f}, feeder {own:.2f}, burners {burn:.2f} "
          f"of one core")
    warm = [r for t, r in rss_trace if t >= args.warmup] or [rss_trace[-1][1]] if rss_trace else []
    rss_w = warm[0] if warm else float("nan")
    print(f"  monitor RSS: {rss0:.1f} MB before the feed, {rss_w:.1f} MB after {args.warmup:g} s "
          f"of it, max {max([r for _, r in rss_trace] + [rss1]):.1f} MB, {rss1:.1f} MB at the end: "
          f"growth after warm-up {rss1 - rss_w:+.1f} MB (target < 10 MB)")
    print(f"  monitor process {'alive' if alive else 'DIED'} at the end; exit status {code} "
          f"after SIGINT")
    print(f"  baseline (MonitorCore in-process, no DDS, first {len(base)} samples, same load): "
          f"p50 {b50:.2f} ms, p99 {b99:.2f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
