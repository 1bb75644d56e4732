"""Monitor speed over DDS: latency input -> output, CPU share, memory growth, lost samples.

    .venv/bin/python bench/bench_monitor.py [--duration 60] [--rate 100] [--table T]
                                            [--no-matched-point] [--qos reliable|sensor_data]
                                            [--mach-lag 0]

Starts the monitor as a separate process (loopback only, own ROS_DOMAIN_ID) on a 10-mode
table (default: the bundled BEM table of the HA145 aluminium wing), feeds it density,
altitude and Mach at ``--rate`` Hz for ``--duration`` s of a slow constant-altitude
acceleration (each Mach value distinct, so every answer names its sample), and prints:

- latency from publishing a sample's Mach value to receiving its DiagnosticArray, p50/p99/max
- samples sent, answered, lost (no answer by 5 s after the end)
- CPU share of the monitor process (utime + stime over wall time; 1.0 = one core)
- resident memory of the monitor after warm-up and at the end, and the growth
- the baseline measured in the same run: MonitorCore alone in this process on the same
  inputs (no DDS), p50/p99 per sample, and the ratio of the DDS p50 to it.

Targets (issue 5): p99 <= 10 ms, no lost samples in reliable mode, memory flat.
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


def _flight(n, rate):
    from solver_core.flutter import standard_atmosphere

    altitude = 16000.0
    density = standard_atmosphere(altitude)[2]
    return [(1.5 + 0.3 * i / max(n - 1, 1), density, altitude) for i in range(n)]


def baseline(table, samples, params):
    """Per-sample seconds of MonitorCore on the same inputs, in this process."""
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
        start = time.perf_counter()
        core.on_input("mach", m, i * 0.01)
        times.append(time.perf_counter() - start)
    return times


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=60.0, help="s of feeding (default 60)")
    parser.add_argument("--rate", type=float, default=100.0, help="samples per s (default 100)")
    parser.add_argument("--table", default=str(REPO / "test/data/tables/ha145_aluminium_bem.npz"))
    parser.add_argument("--no-matched-point", dest="matched_point", action="store_false")
    parser.add_argument("--qos", choices=("reliable", "sensor_data"), default="reliable")
    # Measured (reliable, load ~0.8): back to back lost 0 of 8000 samples; with flutter-replay's
    # 2 ms lag 13 of 11000 closed incomplete (Mach overtook its density anyway), so the
    # default is an air-data computer's back-to-back cycle.
    parser.add_argument("--mach-lag", type=float, default=0.0,
                        help="s between density/altitude and Mach (flutter-replay: 0.002); "
                             "0 publishes the three back to back (default)")
    args = parser.parse_args(argv)

    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
    from diagnostic_msgs.msg import DiagnosticArray
    from std_msgs.msg import Float64

    from flutter_ros.diagnostics import STATUS_NAME
    from flutter_ros.processes import (clean_shared_memory, free_domain_id, ros_environment,
                                       start_node, stop_node)
    from solver_core.tables import load_table

    params = {"table_path": args.table, "input_qos": args.qos, "input_depth": 10000,
              "stale_timeout": 60.0, "matched_point": args.matched_point,
              "structural_damping": 0.03, "speed_min": 100.0, "speed_max": 2000.0}
    load0 = Path("/proc/loadavg").read_text().split()[0]
    n = int(round(args.duration * args.rate))
    samples = _flight(n, args.rate)
    modes = load_table(args.table).n_modes
    base = baseline(args.table, samples[: min(n, 300)], params)

    domain = free_domain_id(os.getpid() + 37)
    os.environ.update(ros_environment(domain))
    log = Path("/tmp") / f"bench_monitor_{os.getpid()}.log"
    proc = start_node("monitor", domain, [REPO / "config/monitor.yaml"], params, log_path=log)
    context = rclpy.context.Context()
    rclpy.init(args=[], context=context)
    node = Node("bench_monitor_feeder", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    qos = (QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE)
           if args.qos == "reliable" else qos_profile_sensor_data)
    pubs = {k: node.create_publisher(Float64, f"/air_data/{k}", qos)
            for k in ("density", "altitude", "mach")}
    sent_at: dict[str, float] = {}
    latency: dict[str, float] = {}
    complete = [0]     # highest complete-sample number the monitor reported

    def on_diag(msg):
        now = time.perf_counter()
        for s in msg.status:
            if s.name != STATUS_NAME:
                continue
            for kv in s.values:
                if kv.key == "input_mach" and kv.value in sent_at and kv.value not in latency:
                    latency[kv.value] = now - sent_at[kv.value]
                elif kv.key == "sample" and kv.value.isdigit():
                    complete[0] = max(complete[0], int(kv.value))

    node.create_subscription(DiagnosticArray, "/diagnostics", on_diag,
                             QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE))
    try:
        end = time.monotonic() + 60.0
        while time.monotonic() < end and not (
                all(p.get_subscription_count() for p in pubs.values())
                and node.count_publishers("/diagnostics")):
            executor.spin_once(timeout_sec=0.05)
        deadline = time.monotonic() + 2.0
        while time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        rss0, cpu0, wall0 = _proc_rss_mb(proc.pid), _proc_cpu_seconds(proc.pid), time.monotonic()
        period = 1.0 / args.rate
        t0 = time.perf_counter()
        for i, (m, rho, h) in enumerate(samples):
            due = t0 + i * period
            while True:
                left = due - time.perf_counter()
                if left <= 0:
                    break
                executor.spin_once(timeout_sec=min(left, 0.002))
            pubs["density"].publish(Float64(data=rho))
            pubs["altitude"].publish(Float64(data=h))
            lag_end = time.perf_counter() + args.mach_lag
            while time.perf_counter() < lag_end:
                executor.spin_once(timeout_sec=max(0.0, min(lag_end - time.perf_counter(), 0.001)))
            key = repr(float(m))
            sent_at[key] = time.perf_counter()
            pubs["mach"].publish(Float64(data=float(m)))
            executor.spin_once(timeout_sec=0.0)
        feed_wall = time.perf_counter() - t0
        drain = time.monotonic() + 5.0
        while time.monotonic() < drain and len(latency) < n:
            executor.spin_once(timeout_sec=0.01)
        cpu = (_proc_cpu_seconds(proc.pid) - cpu0) / (time.monotonic() - wall0)
        rss1 = _proc_rss_mb(proc.pid)
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)
        stop_node(proc)
        clean_shared_memory()

    lat_ms = [v * 1e3 for v in latency.values()]
    base_ms = [v * 1e3 for v in base]
    print(f"bench_monitor: {modes}-mode table {Path(args.table).name}, {args.rate:g} Hz for "
          f"{args.duration:g} s ({n} samples, fed in {feed_wall:.1f} s), QoS {args.qos}, "
          f"matched point {'on' if args.matched_point else 'off'}, Mach lag {args.mach_lag * 1e3:g} ms; "
          f"load average before {load0}")
    print(f"  latency Mach -> diagnostics: p50 {_percentile(lat_ms, 50):.2f} ms, "
          f"p99 {_percentile(lat_ms, 99):.2f} ms, max {max(lat_ms, default=float('nan')):.2f} ms "
          f"(target p99 <= 10 ms)")
    lost = [i for i, (m, _, _) in enumerate(samples) if repr(float(m)) not in latency]
    print(f"  samples: sent {n}, answered {len(latency)}, lost {n - len(latency)}"
          + (f" (sample numbers {', '.join(map(str, lost[:10]))}{' ...' if len(lost) > 10 else ''})"
             if lost else ""))
    print(f"  the monitor counted {complete[0]} complete samples: "
          f"{n - complete[0]} Mach values closed incomplete (pairing), "
          f"{complete[0] - len(latency)} answers missing on the way back")
    print(f"  monitor CPU share {cpu:.2f} of one core; RSS {rss0:.1f} MB after warm-up -> "
          f"{rss1:.1f} MB at the end ({rss1 - rss0:+.1f} MB)")
    print(f"  baseline (MonitorCore in-process, no DDS, first {len(base)} samples): "
          f"p50 {statistics.median(base_ms):.2f} ms, p99 {_percentile(base_ms, 99):.2f} ms; "
          f"DDS p50 / baseline p50 = {_percentile(lat_ms, 50) / statistics.median(base_ms):.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
