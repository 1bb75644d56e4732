"""``flutter-replay``: play a recorded flight through a running monitor and record its answers.

    flutter-replay IN_BAG OUT_BAG [--storage mcap|sqlite3] [--overwrite] [--mode lockstep|rate]
    flutter-replay --check OUT_BAG GOLDEN_BAG [--rtol R] [--atol A] [--stamp-tol S]

Replay reads the air-data topics of IN_BAG (rosbag2, mcap or sqlite3), groups them into
steps of equal bag time and, for each step, publishes ``/clock`` = the step's bag time,
then the step's values (density, altitude, Mach) through real rclpy publishers (reliable).
In lockstep (default) it then waits for the monitor's answer to that step — the
FlutterMargin on /flutter/status stamped with the step's time (the per-sample answer;
/diagnostics carries the margin status about once a second), and the margin / speed /
frequency messages that answer says were published — before the next step; a step that cannot complete a
sample (a sensor missing) waits at most ``--partial-wait`` s for a STALE answer. Every
message on the output topics is recorded with the bag time of the step it answers, in a
fixed topic order, together with the input messages, into OUT_BAG (written to a temp
directory and renamed). The monitor must run with ``use_sim_time:=true`` and
``input_qos:=reliable`` (--params-file config/flights/monitor_replay.yaml); a monitor
that is not (answers stamped off the replay's /clock), is silent for --silence-timeout s
or cannot match the replay's QoS ends the replay at once, saying so. Exit status: 0 done /
no difference, 1 a step went unanswered or the monitor is set up wrong / differences,
2 bad input.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time
from collections import defaultdict
from typing import Optional, Sequence, TextIO

from flutter_ros.bags import (CLOCK, DIAGNOSTIC_ARRAY, FLOAT64, FLUTTER_MARGIN, BagError,
                              BagMessage, air_data_steps, read_bag, write_bag)
from flutter_ros.progress import ProgressLine
from flutter_ros.stamps import format_ns, split_ns, stamp_ns
from solver_core.errors import InputError

__all__ = ["main", "replay", "OUTPUT_TOPICS", "INPUT_TOPICS", "ReplayError"]

INPUT_TOPICS = {"mach": "/air_data/mach", "density": "/air_data/density",
                "altitude": "/air_data/altitude"}
#: Output topics in the order their messages are written for one step.
OUTPUT_TOPICS = (("/flutter/margin", FLOAT64), ("/flutter/speed", FLOAT64),
                 ("/flutter/frequency", FLOAT64), ("/flutter/status", FLUTTER_MARGIN),
                 ("/diagnostics", DIAGNOSTIC_ARRAY))
_PUBLISH_ORDER = ("density", "altitude", "mach")


class ReplayError(RuntimeError):
    """The replay could not be carried out as asked (no monitor, unanswered step)."""


#: How the replay tells a monitor to run (named in the errors that say it does not).
MONITOR_SETUP = ("use_sim_time:=true and input_qos:=reliable "
                 "(--params-file config/flights/monitor_replay.yaml)")

#: A stamp this close to the replay's own wall clock is taken for the monitor's wall clock.
_WALL_CLOCK_WINDOW_NS = 24 * 3600 * 1_000_000_000


class _ForeignStamp(Exception):
    """A monitor status answering a sample, stamped with no time this replay published."""

    def __init__(self, stamp: int, sample: str):
        super().__init__(stamp, sample)
        self.stamp, self.sample = stamp, sample


def clock_mismatch_message(index: int, step_ns: int, stamp: int, sample: str,
                           bag_range: tuple[int, int], wall_ns: int) -> str:
    """One line saying that the monitor answered step ``index`` (bag time ``step_ns``)
    with a stamp off the replay's /clock, and what is probably wrong."""
    head = (f"step {index} (t = {format_ns(step_ns)} s): the monitor answered sample {sample} "
            f"stamped {format_ns(stamp)} s")
    if abs(stamp - wall_ns) < _WALL_CLOCK_WINDOW_NS:
        return (f"{head}, the wall clock, not the bag time: it is not on this replay's "
                f"/clock; start it with {MONITOR_SETUP}")
    domain = os.environ.get("ROS_DOMAIN_ID", "0")
    return (f"{head}, no time of this bag ({format_ns(bag_range[0])} to "
            f"{format_ns(bag_range[1])} s): its clock is not this replay's /clock; start it "
            f"with {MONITOR_SETUP}, and make sure no other node publishes /clock in "
            f"ROS_DOMAIN_ID={domain}")


class _Player:
    """rclpy side of the replay: publishers, raw recording subscriptions, lockstep waits."""

    def __init__(self, node, outputs):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from flutter_ros.qos import reliable_qos
        from rosgraph_msgs.msg import Clock
        from std_msgs.msg import Float64
        from diagnostic_msgs.msg import DiagnosticArray
        from flutter_ros_msgs.msg import FlutterMargin
        from rclpy.serialization import deserialize_message

        self._rclpy, self._Clock, self._Float64 = rclpy, Clock, Float64
        self._deserialize, self._DiagnosticArray = deserialize_message, DiagnosticArray
        self.node = node
        self.executor = SingleThreadedExecutor(context=node.context)
        self.executor.add_node(node)
        # reliable, as the monitor's outputs and its inputs with input_qos reliable
        qos = reliable_qos(1000)
        self.mach_lag = 0.002
        self.clock_pub = node.create_publisher(Clock, "/clock", qos)
        self.input_pubs = {n: node.create_publisher(Float64, t, qos) for n, t in INPUT_TOPICS.items()}
        self.received: dict[str, list[bytes]] = defaultdict(list)
        self.subscriptions = {}
        classes = {DIAGNOSTIC_ARRAY: DiagnosticArray, FLOAT64: Float64,
                   FLUTTER_MARGIN: FlutterMargin}
        for topic, msgtype in outputs:
            self.subscriptions[topic] = node.create_subscription(
                classes[msgtype], topic,
                lambda raw, t=topic: self.received[t].append(raw), qos, raw=True)
        self.diagnostics_sub = self.subscriptions["/diagnostics"]
        self._FlutterMargin = FlutterMargin

    def spin_for(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while True:
            left = end - time.monotonic()
            if left <= 0:
                break
            self.executor.spin_once(timeout_sec=min(left, 0.01))

    def unmatched(self) -> list[str]:
        """Topics on which an endpoint of the monitor is discovered but not matched with
        this replay's (reliable, volatile) endpoint: a QoS incompatibility."""
        out = [t for n, t in INPUT_TOPICS.items()
               if self.node.count_subscribers(t) > 0 and self.input_pubs[n].get_subscription_count() == 0]
        if self.node.count_publishers("/diagnostics") > 0 and self.diagnostics_sub.get_publisher_count() == 0:
            out.append("/diagnostics")
        return out

    def wait_for_monitor(self, timeout: float, qos_grace: float = 5.0) -> None:
        """Return once a monitor subscribes every input topic and its /diagnostics is
        matched; ReplayError when not within ``timeout`` s, or at once when its endpoints
        have been discovered but not matched for ``qos_grace`` s (incompatible QoS)."""
        end = time.monotonic() + timeout
        unmatched_since = None
        while time.monotonic() < end:
            if all(p.get_subscription_count() > 0 for p in self.input_pubs.values()) and \
                    self.diagnostics_sub.get_publisher_count() > 0:
                self.spin_for(0.2)   # let the monitor's reader match ours as well
                return
            unmatched = self.unmatched()
            if not unmatched:
                unmatched_since = None
            elif unmatched_since is None:
                unmatched_since = time.monotonic()
            elif time.monotonic() - unmatched_since > qos_grace:
                raise ReplayError(
                    f"the monitor's endpoints on {', '.join(unmatched)} are discovered but "
                    f"do not match this replay's reliable, volatile ones for {qos_grace:g} s: "
                    f"incompatible QoS (the flutter_ros monitor publishes /diagnostics "
                    f"reliable and takes its inputs as input_qos says; is this another node?)")
            self.spin_for(0.05)
        domain = os.environ.get("ROS_DOMAIN_ID", "0")
        reach = os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET")
        raise ReplayError(f"no monitor subscribed to {', '.join(INPUT_TOPICS.values())} "
                          f"and publishing /diagnostics within {timeout:g} s in "
                          f"ROS_DOMAIN_ID={domain} (discovery range {reach}): is it running, "
                          f"in the same domain and discovery range? (A monitor on a cold "
                          f"numba cache subscribes only after compiling: --discovery-timeout)")

    def publish_step(self, step, clock: bool, clock_lead: float) -> None:
        if clock:
            msg = self._Clock()
            msg.clock.sec, msg.clock.nanosec = split_ns(step.timestamp)
            self.clock_pub.publish(msg)
            # Give the clock a head start over the data so the monitor stamps the data
            # with this step's time (topics are not ordered against each other).
            self.spin_for(clock_lead)
        # Density and altitude first, Mach (which closes the monitor's sample) a moment
        # later, so that on loopback it never overtakes them; the monitor also takes its
        # subscriptions in creation order (density, altitude, Mach) when all are ready.
        for name in _PUBLISH_ORDER:
            if name not in step.values:
                continue
            if name == "mach" and len(step.values) > 1:
                self.spin_for(self.mach_lag)
            self.input_pubs[name].publish(self._Float64(data=float(step.values[name])))

    def answer_for(self, start: dict[str, int], step_ns: Optional[int],
                   after_sample: Optional[int], published: Optional[set] = None):
        """The monitor's answer (a FlutterMargin on /flutter/status) received since
        ``start`` that answers the step, or None.

        A complete step (``after_sample`` = the last answered sample number, -1 at first)
        is answered by a non-STALE answer with a higher sample number (and, on sim time,
        stamped with the step's time, exactly in int ns); a partial step by any answer so
        stamped. Raises :class:`_ForeignStamp` for an answer to a sample stamped with none
        of the bag times in ``published`` (the times sent on /clock so far): the monitor
        is on another clock. (A stamp of an earlier step is a late answer, not that.)
        """
        for raw in self.received["/flutter/status"][start["/flutter/status"]:]:
            answer = self._deserialize(raw, self._FlutterMargin)
            stamp = stamp_ns(answer.header.stamp)
            # a complete sample is never answered STALE; a STALE answer carries the number
            # of the last complete sample, which may already exceed -1
            answers_sample = after_sample is not None \
                and answer.level != self._FlutterMargin.STALE and answer.sample > after_sample
            if step_ns is None:
                if answers_sample:
                    return answer
            elif stamp == step_ns:
                if after_sample is None or answers_sample:
                    return answer
            elif answers_sample and published is not None and stamp not in published:
                raise _ForeignStamp(stamp, str(answer.sample))
        return None

    def heard_from_monitor(self, start: dict[str, int]) -> bool:
        """True if anything came on /flutter/status or /diagnostics since ``start`` (a
        sign of life)."""
        return any(len(self.received[t]) > start[t] for t in ("/flutter/status", "/diagnostics"))

    def silence_message(self, index: int, step, silence: float) -> str:
        """One line saying that nothing came back for ``silence`` s after step ``index``,
        with what is probably wrong."""
        head = (f"step {index} (t = {format_ns(step.timestamp)} s): nothing on /flutter/status "
                f"or /diagnostics for {silence:g} s (--silence-timeout)")
        if self.diagnostics_sub.get_publisher_count() == 0:
            return (f"{head} and no /diagnostics publisher matched any more: has the monitor "
                    f"exited, or does it publish with a QoS other than reliable?")
        gone = [t for n, t in INPUT_TOPICS.items() if self.input_pubs[n].get_subscription_count() == 0]
        if gone:
            return f"{head}: nothing subscribes {', '.join(gone)} any more: has the monitor exited?"
        return (f"{head} although the monitor is matched: is it stuck or busy (a table "
                f"announced at run time is being loaded: raise --silence-timeout), or are its "
                f"inputs remapped? It must run with {MONITOR_SETUP}")

    def companions_done(self, start, answer) -> bool:
        """True once the Float64 values ``answer`` says were published have come (the
        monitor publishes them before the FlutterMargin; NaN in it: not published)."""
        trusted = answer.trusted
        need = {"/flutter/margin": trusted and not math.isnan(answer.margin),
                "/flutter/speed": trusted and not math.isnan(answer.flutter_speed),
                "/flutter/frequency": trusted and not math.isnan(answer.flutter_speed)}
        return all(len(self.received[t]) > start[t] for t, needed in need.items() if needed)


def replay(in_bag, out_bag, *, storage: str = "mcap", overwrite: bool = False,
           mode: str = "lockstep", rate: float = 1.0, clock: bool = True,
           answer_timeout: float = 300.0, partial_wait: float = 0.3, clock_lead: float = 0.004,
           discovery_timeout: float = 180.0, silence_timeout: float = 20.0, log=print,
           progress: Optional[TextIO] = None) -> dict:
    """Replay ``in_bag`` through a running monitor; write the outputs to ``out_bag``.

    Returns a summary dict (steps, answered, unanswered partial steps, messages written).
    With a ``progress`` stream (a terminal) one line on it shows the steps sent and the
    samples answered as the replay goes (:class:`flutter_ros.progress.ProgressLine`).
    Raises :class:`ReplayError` if a complete step goes unanswered in lockstep (nothing at
    all on /diagnostics for ``silence_timeout`` s, or no answer within ``answer_timeout``
    s), or is answered with a stamp off the replay's /clock (a monitor not on sim time:
    detected at its first answer), and :class:`flutter_ros.bags.BagError` for unreadable
    or unwritable bags, and :class:`solver_core.output_paths.OutputPathError` (before
    anything else) for an ``out_bag`` that is ``in_bag`` under any name, lies inside it or
    contains it, is not a bag, or cannot be written.
    """
    from solver_core.output_paths import BAG, check_output

    # before any ROS set-up: never the input (under any name), nor inside it, nor around it
    check_output(out_bag, label="OUT_BAG", inputs=[in_bag], kind=BAG, create_within=os.getcwd())
    import rclpy
    from rclpy.node import Node

    if os.path.exists(out_bag) and not overwrite:      # say so now, not after the replay
        raise BagError(f"bag {out_bag}: already exists (pass --overwrite to replace it)")
    inputs = read_bag(in_bag)
    steps = air_data_steps(inputs, INPUT_TOPICS)
    if not steps:
        raise BagError(f"bag {in_bag}: none of {', '.join(INPUT_TOPICS.values())} in it")
    context = rclpy.context.Context()
    rclpy.init(args=[], context=context)
    node = Node("flutter_replay", context=context)
    player = None
    line = ProgressLine(progress) if progress is not None else None
    try:
        player = _Player(node, OUTPUT_TOPICS)
        player.wait_for_monitor(discovery_timeout)
        written: list[BagMessage] = [m for m in inputs if m.topic in INPUT_TOPICS.values()]
        answered = partial_silent = 0
        last_sample = -1
        t_wall0 = time.monotonic()
        recorded = {t: 0 for t, _ in OUTPUT_TOPICS}

        def flush(timestamp):
            for topic, msgtype in OUTPUT_TOPICS:
                for raw in player.received[topic][recorded[topic]:]:
                    written.append(BagMessage(topic, msgtype, bag_time(topic, raw, timestamp),
                                              bytes(raw)))
                recorded[topic] = len(player.received[topic])

        def bag_time(topic, raw, timestamp):
            """The bag time of the step a message answers: ``timestamp`` (the step being
            flushed), except for a /diagnostics array stamped with the time of a step sent
            earlier. The lockstep waits for the FlutterMargin of a step, not for its
            /diagnostics array (there is one about every second): one that arrives after
            the replay has moved on is recorded at its own step all the same."""
            if topic != "/diagnostics":
                return timestamp
            stamp = stamp_ns(player._deserialize(raw, player._DiagnosticArray).header.stamp)
            return stamp if stamp in published and stamp <= timestamp else timestamp

        published: set[int] = set()       # bag times sent on /clock so far
        bag_range = (steps[0].timestamp, steps[-1].timestamp)
        for i, step in enumerate(steps):
            start = {t: len(player.received[t]) for t, _ in OUTPUT_TOPICS}
            if mode == "rate" and i > 0:
                due = t_wall0 + (step.timestamp - steps[0].timestamp) * 1e-9 / rate
                player.spin_for(max(0.0, due - time.monotonic()))
            player.publish_step(step, clock, clock_lead)
            published.add(step.timestamp)
            complete = set(step.values) == set(INPUT_TOPICS)
            if mode == "lockstep":
                wait = answer_timeout if complete else partial_wait
                sent = time.monotonic()
                values = None
                while time.monotonic() < sent + wait:
                    try:
                        values = player.answer_for(start, step.timestamp if clock else None,
                                                   last_sample if complete else None,
                                                   published if clock else None)
                    except _ForeignStamp as foreign:
                        raise ReplayError(clock_mismatch_message(
                            i, step.timestamp, foreign.stamp, foreign.sample, bag_range,
                            time.time_ns())) from None
                    if values is not None and player.companions_done(start, values):
                        break
                    if complete and not player.heard_from_monitor(start) \
                            and time.monotonic() - sent > silence_timeout:
                        raise ReplayError(player.silence_message(i, step, silence_timeout))
                    player.spin_for(0.002)
                if values is None and complete:
                    raise ReplayError(f"step {i} (t = {format_ns(step.timestamp)} s, "
                                      f"{step.values}) unanswered after {wait:g} s although "
                                      f"the monitor publishes: is it on this replay's clock "
                                      f"({MONITOR_SETUP})?")
                if values is None:
                    partial_silent += 1
                else:
                    answered += 1
                    if complete:
                        last_sample = int(values.sample)
            else:
                player.spin_for(0.0)
            flush(step.timestamp)
            if line is not None:
                line.update(_progress_text(i + 1, len(steps), step.timestamp, answered
                                           if mode == "lockstep" else None, player))
        # answers still in flight (rate mode), the last step's /diagnostics array (lockstep)
        player.spin_for(0.5 if mode == "rate" else 0.2)
        flush(steps[-1].timestamp)
        if line is not None:
            line.update(_progress_text(len(steps), len(steps), steps[-1].timestamp, answered
                                       if mode == "lockstep" else None, player), force=True)
            line.close()
        if clock:
            written += [_clock_message(s.timestamp) for s in steps]
        write_bag(out_bag, written, storage=storage, overwrite=overwrite)
        summary = {"steps": len(steps), "answered": answered, "silent_partial_steps": partial_silent,
                   "messages": len(written)}
        log(f"flutter-replay: {in_bag} -> {out_bag}: {summary}")
        return summary
    finally:
        if line is not None:
            line.close()       # an error message then starts on a line of its own
        if player is not None:
            player.executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)


def _progress_text(sent: int, total: int, step_ns: int, answered: Optional[int], player) -> str:
    """The progress line: steps sent, samples answered (lockstep) or monitor statuses
    received (rate: nothing is matched to a step), bag time of the last step."""
    got = (f"{answered} answered" if answered is not None
           else f"{len(player.received['/flutter/status'])} answers received")
    return f"flutter-replay: {sent}/{total} steps sent, {got}, bag time {format_ns(step_ns)} s"


def _clock_message(timestamp: int) -> BagMessage:
    from flutter_ros.bags import encode, typestore

    types = typestore().types
    Time = types["builtin_interfaces/msg/Time"]
    sec, nsec = split_ns(timestamp)
    return BagMessage("/clock", CLOCK, timestamp, encode(types[CLOCK](clock=Time(sec=sec, nanosec=nsec)), CLOCK))


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="flutter-replay", description=__doc__.split("\n\n")[2],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("bags", nargs=2, metavar="BAG", help="IN_BAG OUT_BAG (or OUT_BAG GOLDEN_BAG with --check)")
    p.add_argument("--check", action="store_true", help="compare OUT_BAG with GOLDEN_BAG instead of replaying")
    p.add_argument("--rtol", type=float, default=1e-6, help="relative tolerance of --check (default 1e-6)")
    p.add_argument("--atol", type=float, default=1e-9, help="absolute tolerance of --check (default 1e-9)")
    p.add_argument("--stamp-tol", type=float, default=0.0,
                   help="tolerance of --check on bag times and header stamps, s (default 0: "
                        "equal in integer ns)")
    p.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap", help="OUT_BAG storage")
    p.add_argument("--overwrite", action="store_true", help="replace an existing OUT_BAG (atomically)")
    p.add_argument("--mode", choices=("lockstep", "rate"), default="lockstep",
                   help="lockstep (default: wait for each answer) or rate (free-running, not deterministic)")
    p.add_argument("--rate", type=float, default=1.0, help="real-time factor of --mode rate")
    p.add_argument("--no-clock", dest="clock", action="store_false",
                   help="do not publish /clock (monitor on wall time; answers matched by sample)")
    p.add_argument("--answer-timeout", type=float, default=300.0,
                   help="s to wait for a complete step's answer (a cold numba cache compiles on first use)")
    p.add_argument("--partial-wait", type=float, default=0.3, help="s to wait after a step with a sensor missing")
    p.add_argument("--discovery-timeout", type=float, default=180.0,
                   help="s to wait for the monitor (its start compiles kernels on a cold numba cache)")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="one updating line of steps sent / samples answered on stderr "
                        "(default: when stderr is a terminal)")
    p.add_argument("--silence-timeout", type=float, default=20.0,
                   help="s a complete step may go without anything on /diagnostics before the "
                        "replay gives up (a warmed-up monitor answers in milliseconds)")
    return p


def _progress_stream(wanted: Optional[bool]) -> Optional[TextIO]:
    """stderr when progress is wanted (--progress), or not refused (--no-progress) and
    stderr is a terminal; else None."""
    show = sys.stderr.isatty() if wanted is None else wanted
    return sys.stderr if show else None


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if args.check:
            from flutter_ros.bag_check import Tolerances, compare_bags

            for name, value in (("--rtol", args.rtol), ("--atol", args.atol), ("--stamp-tol", args.stamp_tol)):
                if not value >= 0:
                    raise BagError(f"{name} = {value}: must be >= 0")
            if not math.isfinite(args.stamp_tol):     # it is taken in whole ns
                raise BagError(f"--stamp-tol = {args.stamp_tol}: must be a finite number of s")
            diffs = compare_bags(*args.bags, Tolerances(args.rtol, args.atol, args.stamp_tol))
            for line in diffs:
                print(line)
            print(f"flutter-replay --check: {len(diffs)} difference(s) between {args.bags[0]} and "
                  f"golden {args.bags[1]} (rtol {args.rtol:g}, atol {args.atol:g})")
            return 1 if diffs else 0
        if not args.rate > 0:
            raise BagError(f"--rate = {args.rate}: must be > 0")
        for name, value in (("--answer-timeout", args.answer_timeout),
                            ("--partial-wait", args.partial_wait),
                            ("--discovery-timeout", args.discovery_timeout),
                            ("--silence-timeout", args.silence_timeout)):
            if not value > 0:
                raise BagError(f"{name} = {value}: must be > 0 s")
        replay(args.bags[0], args.bags[1], storage=args.storage, overwrite=args.overwrite,
               mode=args.mode, rate=args.rate, clock=args.clock, answer_timeout=args.answer_timeout,
               partial_wait=args.partial_wait, discovery_timeout=args.discovery_timeout,
               silence_timeout=args.silence_timeout, progress=_progress_stream(args.progress))
        return 0
    except InputError as exc:        # BagError, OutputPathError, InputPathError
        print(f"flutter-replay: error: {exc}", file=sys.stderr)
        return 2
    except ReplayError as exc:
        print(f"flutter-replay: failed: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
