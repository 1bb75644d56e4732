"""An air-data publisher as a process of its own, for fault tests that kill it (SIGKILL).

    python test/air_data_source.py --log FILE [--rate HZ] [--qos reliable|sensor_data]
                                   NAME=VALUE [NAME=VALUE ...]

Publishes std_msgs/Float64 VALUE on /air_data/NAME for every NAME=VALUE given (in the
order given), RATE times a second on an absolute schedule, from one node in its own DDS
participant (the environment sets ROS_DOMAIN_ID and loopback discovery, see
flutter_ros.processes.ros_environment), until it is killed. Runs forever: it has no clean
shutdown on purpose (the test kills it with SIGKILL, so its participant just vanishes).

FILE gets one line per event, written with os.write straight after the event (so every
line written before a SIGKILL is in the file): ``matched T`` once every publisher has a
subscriber, then ``sent N T`` after the N-th round of publishing, T being
time.monotonic() (CLOCK_MONOTONIC, the same clock in every process of the machine).
A round killed between its publish and its line is missing from FILE: the true last
publication is then up to one period later than the last line says.
"""
from __future__ import annotations

import argparse
import os
import sys
import time


def parse_args(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--log", required=True, help="event file (appended)")
    parser.add_argument("--rate", type=float, default=20.0, help="rounds per second")
    parser.add_argument("--qos", choices=("reliable", "sensor_data"), default="reliable")
    parser.add_argument("topics", nargs="+", metavar="NAME=VALUE")
    args = parser.parse_args(argv)
    if not args.rate > 0.0:
        parser.error(f"--rate = {args.rate!r}: must be > 0")
    values = []
    for item in args.topics:
        name, sep, text = item.partition("=")
        if not sep or name not in ("mach", "density", "altitude"):
            parser.error(f"topic {item!r}: expected mach=V, density=V or altitude=V")
        try:
            values.append((name, float(text)))
        except ValueError:
            parser.error(f"topic {item!r}: value {text!r} is not a number")
    return args, values


def main(argv=None) -> int:
    args, values = parse_args(sys.argv[1:] if argv is None else argv)
    import rclpy
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
    from std_msgs.msg import Float64

    log = os.open(args.log, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
    rclpy.init(args=[])
    node = Node(f"air_data_source_{os.getpid()}")
    qos = (qos_profile_sensor_data if args.qos == "sensor_data"
           else QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
    pubs = [(node.create_publisher(Float64, f"/air_data/{name}", qos), Float64(data=value))
            for name, value in values]
    period = 1.0 / args.rate
    matched = False
    start = time.monotonic()
    n = 0
    while True:
        for pub, msg in pubs:
            pub.publish(msg)
        n += 1
        os.write(log, f"sent {n} {time.monotonic():.6f}\n".encode())
        if not matched and all(pub.get_subscription_count() > 0 for pub, _ in pubs):
            matched = True
            os.write(log, f"matched {time.monotonic():.6f}\n".encode())
        delay = start + n * period - time.monotonic()
        if delay > 0.0:
            time.sleep(delay)


def read_log(path):
    """(time of ``matched`` or None, [(N, T) of every ``sent`` line]) of an event FILE."""
    matched, sent = None, []
    try:
        text = open(path).read()
    except FileNotFoundError:
        return None, []
    for line in text.splitlines():
        parts = line.split()
        if parts[:1] == ["matched"] and len(parts) == 2:
            matched = float(parts[1])
        elif parts[:1] == ["sent"] and len(parts) == 3:
            sent.append((int(parts[1]), float(parts[2])))
    return matched, sent


if __name__ == "__main__":
    sys.exit(main())
