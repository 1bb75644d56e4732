"""The floor under the monitor's latency on this machine: what a sample costs when the
monitor does nothing, and what the same solve costs at the feed's cadence.

    .venv/bin/python bench/bench_ros_floor.py [--duration 20] [--rate 100] [--table T]

Prints three groups of figures, each a median (p50), p99 and maximum over the samples:

1. **Echo round trip over DDS.** A bare rclpy process (one subscription, one publisher, no
   table, no solve) answers each flutter_ros_msgs/AirData with a FlutterMargin carrying its
   Mach number back; this feeder publishes at ``--rate`` Hz and times publish -> answer, as
   ``bench/bench_monitor.py`` does for the monitor. Four combinations: the echo and the
   feeder each spun by rclpy's SingleThreadedExecutor or by a wait set of their own (the
   monitor's fast path, the benchmark's default receiver). No monitor can answer faster
   than the wait-set/wait-set row.
2. **The monitor's solve in this process, no DDS,** on the benchmark's inputs: back to back
   (``bench_monitor``'s baseline) and with the feed's period between samples (1/``--rate``
   s of sleep), which is how the monitor meets them.
3. **One 10 x 10 eigenvalue problem** (numpy) back to back and after 10 ms asleep: the same
   effect without any of the project's code.

Loopback only, own ROS_DOMAIN_ID. The figures are the machine's, not the project's: run
it beside ``bench_monitor`` to read the monitor's latency against what is possible here.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))
for _blas_threads in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_blas_threads, "1")

from bench.bench_monitor import _WaitSetPump, _flight, _percentile, baseline  # noqa: E402

PING, PONG = "/bench_floor/ping", "/bench_floor/pong"
MODES = ("executor", "wait_set")


def _qos():
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    return QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)


def echo(mode: str) -> int:
    """The bare echo node, spun by ``mode`` until SIGINT."""
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.node import Node
    from flutter_ros_msgs.msg import AirData, FlutterMargin

    rclpy.init()
    node = Node("bench_floor_echo")
    out = FlutterMargin()
    pub = node.create_publisher(FlutterMargin, PONG, _qos())

    def answer(msg, now=None):
        out.mach = msg.mach
        pub.publish(out)

    sub = node.create_subscription(AirData, PING, answer, _qos())
    pump = _WaitSetPump(node.context, [(sub, answer)])
    if mode == "executor":
        pump = SingleThreadedExecutor()
        pump.add_node(node)
    try:
        while rclpy.ok():
            pump.spin_once(timeout_sec=0.25)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


def _stats(values_ms) -> str:
    if not values_ms:
        return "no answer"
    return (f"p50 {_percentile(values_ms, 50):.3f} ms, p99 {_percentile(values_ms, 99):.3f} ms, "
            f"max {max(values_ms):.3f} ms")


def round_trips(echo_mode: str, feeder_mode: str, n: int, rate: float, domain: int):
    """Latencies (ms) publish -> echoed answer of ``n`` samples at ``rate`` Hz."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from flutter_ros_msgs.msg import AirData, FlutterMargin

    from flutter_ros.processes import clean_shared_memory, ros_environment

    env = ros_environment(domain)
    proc = subprocess.Popen([sys.executable, __file__, "--echo", echo_mode], env=env,
                            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)
    os.environ.update(env)
    context = rclpy.context.Context()
    rclpy.init(args=[], context=context)
    node = Node("bench_floor_feeder", context=context)
    arrived: dict[float, float] = {}

    def on_answer(msg, now=None):
        arrived.setdefault(msg.mach, time.perf_counter() if now is None else now)

    pub = node.create_publisher(AirData, PING, _qos())
    sub = node.create_subscription(FlutterMargin, PONG, on_answer, _qos())
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    pump = executor if feeder_mode == "executor" else _WaitSetPump(context, [(sub, on_answer)])
    sent: dict[float, float] = {}
    try:
        end = time.monotonic() + 60.0
        while time.monotonic() < end and not (pub.get_subscription_count()
                                              and sub.get_publisher_count()):
            executor.spin_once(timeout_sec=0.05)
        settle = time.monotonic() + 1.0
        while time.monotonic() < settle:
            executor.spin_once(timeout_sec=0.05)
        msg = AirData()
        period = 1.0 / rate
        t0 = time.perf_counter()
        for i in range(n):
            due = t0 + i * period
            while (left := due - time.perf_counter()) > 0:
                pump.spin_once(timeout_sec=min(left, 0.002))
            msg.mach = float(i)
            sent[msg.mach] = time.perf_counter()
            pub.publish(msg)
        drain = time.perf_counter() + 0.5
        while time.perf_counter() < drain:
            pump.spin_once(timeout_sec=0.01)
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)
        proc.send_signal(2)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        clean_shared_memory()
    return [(arrived[k] - t) * 1e3 for k, t in sent.items() if k in arrived]


def solve_at_cadence(table: str, n: int, gap: float):
    """ms per sample of MonitorCore on bench_monitor's inputs, ``gap`` s asleep between
    (bench_monitor's baseline, with the monitor's default damping and speed range there)."""
    params = {"structural_damping": 0.03, "speed_min": 100.0, "speed_max": 2000.0,
              "matched_point": True}
    return [t * 1e3 for t in baseline(table, _flight(n, 100.0), params, gap)]


def eigenvalues_after(gap: float, n: int = 300):
    import numpy as np

    a = np.random.default_rng(1).random((10, 10))
    out = []
    for _ in range(n):
        if gap:
            time.sleep(gap)
        start = time.perf_counter()
        np.linalg.eigvals(a)
        out.append((time.perf_counter() - start) * 1e3)
    return out


def main(argv=None) -> int:
    from flutter_ros.make_flights import DEFAULT_TABLE

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=20.0, help="s per echo run (default 20)")
    parser.add_argument("--rate", type=float, default=100.0, help="samples per s (default 100)")
    parser.add_argument("--table", default=str(DEFAULT_TABLE))
    parser.add_argument("--echo", choices=MODES, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.echo:
        return echo(args.echo)

    from flutter_ros.processes import free_domain_id

    n = int(round(args.duration * args.rate))
    load0 = os.getloadavg()
    print(f"bench_ros_floor: {args.rate:g} Hz, {n} samples per echo run; load average "
          f"(1/5/15 min) at the start {'/'.join(f'{x:.2f}' for x in load0)}")
    print("  1. echo round trip over DDS (bare rclpy process, no solve), publish -> answer:")
    for echo_mode in MODES:
        for feeder_mode in MODES:
            lat = round_trips(echo_mode, feeder_mode, n, args.rate, free_domain_id(os.getpid() + 41))
            print(f"     echo {echo_mode:8s}, feeder {feeder_mode:8s}: {len(lat)} of {n} answered; "
                  f"{_stats(lat)}")
    period = 1.0 / args.rate
    print("  2. the monitor's solve (MonitorCore, this process, no DDS), 600 samples:")
    print(f"     back to back:                {_stats(solve_at_cadence(args.table, 600, 0.0))}")
    print(f"     {period * 1e3:g} ms asleep between samples: "
          f"{_stats(solve_at_cadence(args.table, 600, period))}")
    print("  3. numpy eigvals of one 10 x 10 matrix, 300 times:")
    print(f"     back to back:                {_stats(eigenvalues_after(0.0))}")
    print(f"     10 ms asleep before each:    {_stats(eigenvalues_after(0.01))}")
    print(f"  load average at the end {'/'.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
