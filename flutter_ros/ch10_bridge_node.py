"""The ``ch10_bridge`` node: IRIG 106 Chapter 10 packets in, the monitor's air-data inputs out.

Packets come from UDP (the IRIG 106 UDP transfer format 1, whole or segmented packets;
``bind_address``/``port``, loopback by default) or from a recording played at its recorded
speed (``file_path``, ``rate``). They are decoded with the telemetry map (``map_path``,
:mod:`solver_core.telemetry`) and published stamped with Chapter 10 time:

- each complete air-data step as one ``flutter_ros_msgs/AirData`` on ``air_data_topic``
  (``output: stamped``, the default), or its values as std_msgs/Float64 on the three
  air-data topics (``output: topics``, the flight-bag format);
- each accelerometer as ``sensor_msgs/Imu`` (linear_acceleration.z, m/s²) on
  ``<accel_topic_prefix>/<name>``.

On /diagnostics, every ``diagnostics_period`` s, status ``<node>: telemetry``: packets and
words per second, words refused by reason, the time source's state, datagrams lost,
damaged packets. Levels: OK; WARN for refused words, incomplete steps, a time gap or jump,
lost datagrams or damaged packets in the period, or a map quantity that has not come
within ``stale_timeout`` of the first packet; ERROR when the data cannot be decoded at all
(no year for day-format time, a damaged recording); STALE when no packet has come for
``stale_timeout`` s.
"""
from __future__ import annotations

import socket
import sys
import threading
import time
from collections import Counter

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node
from sensor_msgs.msg import Imu
from std_msgs.msg import Float64

from flutter_ros.diagnostics import status_name
from flutter_ros.params import FILE, TEXT, TOPIC, ParamSpec, declare
from flutter_ros.qos import OUTPUT_QOS
from solver_core.resources import resolve_user_path

__all__ = ["Ch10BridgeNode", "PARAMETERS", "STATUS_WHAT", "main"]

STATUS_WHAT = "telemetry"

PARAMETERS = [
    ParamSpec("map_path", "config/telemetry/air_data_arinc429.yaml", "telemetry map (relative "
              "paths: working directory, then share/flutter_ros)", read_only=True, kind=FILE,
              resolve=resolve_user_path, lookup="the working directory, then share/flutter_ros"),
    ParamSpec("source", "udp", "where packets come from: udp (IRIG 106 UDP transfer format 1) "
              "or file (file_path played at its recorded speed)", choices=("udp", "file"),
              read_only=True),
    ParamSpec("bind_address", "127.0.0.1", "UDP address to listen on", read_only=True,
              kind=TEXT),
    ParamSpec("port", 50000, "UDP port to listen on", low=1, high=65535, read_only=True),
    ParamSpec("file_path", "", "Chapter 10 recording to play (source file)", read_only=True,
              kind=FILE, optional=True, resolve=resolve_user_path,
              lookup="the working directory, then share/flutter_ros"),
    ParamSpec("rate", 1.0, "playback speed of a recording (1: recorded speed)", unit="1",
              low=0.01, high=1000.0, read_only=True),
    ParamSpec("year", 0, "year of the data for time packets in IRIG day format; 0: from the "
              "TMATS record (G\\OD)", low=0, high=2037, read_only=True),
    ParamSpec("output", "stamped", "air data as flutter_ros_msgs/AirData (stamped) or as the "
              "three Float64 topics (topics)", choices=("stamped", "topics"), read_only=True),
    ParamSpec("air_data_topic", "air_data/sample", "stamped air-data output (AirData)",
              read_only=True, kind=TOPIC),
    ParamSpec("mach_topic", "air_data/mach", "Mach output with output topics", read_only=True,
              kind=TOPIC),
    ParamSpec("density_topic", "air_data/density", "density output with output topics",
              read_only=True, kind=TOPIC),
    ParamSpec("altitude_topic", "air_data/altitude", "altitude output with output topics "
              "(geopotential pressure altitude, m)", read_only=True, kind=TOPIC),
    ParamSpec("accel_topic_prefix", "flutter/accel", "accelerometers are published on "
              "<prefix>/<name> (sensor_msgs/Imu)", read_only=True, kind=TOPIC),
    ParamSpec("stale_timeout", 2.0, "STALE when no packet has come for this long", unit="s",
              low=0.01, high=3600.0, read_only=True),
    ParamSpec("diagnostics_period", 1.0, "period of the telemetry status", unit="s", low=0.05,
              high=60.0, read_only=True),
    ParamSpec("hardware_id", "", "hardware_id of the /diagnostics statuses; empty: the node's "
              "name", read_only=True, kind=TEXT),
]


class Ch10BridgeNode(Node):
    """See the module docstring. The packets are read and published by one reader thread;
    the diagnostics timer runs on the executor and reads the counts under ``lock``."""

    def __init__(self, **kwargs):
        super().__init__("ch10_bridge", **kwargs)
        from flutter_ros_msgs.msg import AirData

        from solver_core.telemetry.decoder import Ch10Decoder
        from solver_core.telemetry.telemetry_map import load_map
        from solver_core.telemetry.udp_transfer import UdpReassembler

        self._p = declare(self, PARAMETERS)
        if self._p["source"] == "file" and not self._p["file_path"]:
            from flutter_ros.params import ParameterValueError

            raise ParameterValueError("file_path = '': source file needs a recording to play")
        self.map = load_map(resolve_user_path(self._p["map_path"]))
        year = self._p["year"] or None
        from solver_core.telemetry.clock import YEARS

        if year is not None and not YEARS[0] <= year <= YEARS[1]:
            from flutter_ros.params import ParameterValueError

            raise ParameterValueError(f"year = {year}: must be 0 (from the TMATS record) or in "
                                      f"{YEARS[0]} to {YEARS[1]}")
        self.decoder = Ch10Decoder(self.map, year=year, year_source="parameter year",
                                   where=self._p["file_path"] or "UDP stream")
        self.udp = UdpReassembler()
        self.lock = threading.Lock()
        self._AirData = AirData
        self._status_name = status_name(self.get_fully_qualified_name(), STATUS_WHAT)
        self._hardware_id = self._p["hardware_id"] or self.get_name()
        self._diag = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        if self._p["output"] == "stamped":
            self._air_pub = self.create_publisher(AirData, self._p["air_data_topic"], OUTPUT_QOS)
        else:
            self._topic_pubs = {name: self.create_publisher(Float64, self._p[f"{name}_topic"],
                                                            OUTPUT_QOS)
                                for name in ("density", "altitude", "mach")}
        prefix = self._p["accel_topic_prefix"].rstrip("/")
        self._imu_pubs = {a.name: self.create_publisher(Imu, f"{prefix}/{a.name}", OUTPUT_QOS)
                          for a in self.map.accelerometers}
        self.published: Counter = Counter()
        self.incomplete_steps = 0
        self.datagram_problems: Counter = Counter()
        self.damaged = 0
        self.time_errors = 0
        self.fatal: str | None = None
        self.last_error: str | None = None
        self._started = time.monotonic()
        self._first_packet: float | None = None
        self._last_packet: float | None = None
        self._period_mark: tuple[dict, Counter] = ({}, Counter())
        self._words_seen: dict[str, tuple[int, float | None]] = {}
        self._stop = threading.Event()
        self._socket = None
        if self._p["source"] == "udp":
            self._socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            self._socket.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
            self._socket.bind((self._p["bind_address"], self._p["port"]))
            self._socket.settimeout(0.1)
            target = self._read_udp
        else:
            target = self._read_file
        self.create_timer(self._p["diagnostics_period"], self._publish_status)
        self._reader = threading.Thread(target=self._guarded, args=(target,), name="ch10-reader",
                                        daemon=True)
        self._reader.start()

    # -- reading -----------------------------------------------------------------------------
    def _guarded(self, target) -> None:
        try:
            target()
        except Exception as exc:    # the node stays up and says why on its diagnostics
            with self.lock:
                self.fatal = f"reader stopped: {type(exc).__name__}: {exc}"

    def _read_udp(self) -> None:
        from solver_core.telemetry.udp_transfer import UdpTransferError

        while not self._stop.is_set():
            try:
                data = self._socket.recv(65536)
            except socket.timeout:
                continue
            except OSError as exc:
                if not self._stop.is_set():
                    with self.lock:
                        self.fatal = f"UDP socket failed: {exc}"
                return
            try:
                blobs = self.udp.datagram(data)
            except UdpTransferError as exc:
                with self.lock:
                    self.datagram_problems[str(exc)] += 1
                continue
            for blob in blobs:
                self._packets_of(blob)

    def _packets_of(self, blob: bytes) -> None:
        """The packets of one datagram's payload; damage drops the rest of that payload
        (counted) and the stream goes on."""
        import io

        from solver_core.telemetry.ch10_stream import Ch10Error, iter_packets

        try:
            for raw in iter_packets(io.BytesIO(blob), "UDP stream"):
                self._handle(raw)
        except Ch10Error as exc:
            with self.lock:
                self.damaged += 1
                self.last_error = str(exc)

    def _read_file(self) -> None:
        """Play the recording at its recorded speed × rate, paced by the relative time counter
        from the first time or data packet (a setup record's counter may be anything); a
        counter that goes back (a recorder restart) starts the pacing again there. Damage
        ends the playback, as it ends ``ch10-to-bag``."""
        from solver_core.telemetry.ch10_stream import Ch10Error, iter_packets, open_recording

        path = resolve_user_path(self._p["file_path"])
        rate = self._p["rate"]
        origin = None
        with open_recording(path) as stream:
            try:
                for raw in iter_packets(stream, str(self._p["file_path"])):
                    if self._stop.is_set():
                        return
                    if raw.data_type != 0x01:
                        if origin is None:
                            origin = (time.monotonic(), raw.rtc)
                        ticks = (raw.rtc - origin[1]) % (1 << 48)
                        if ticks >= (1 << 47):
                            origin, ticks = (time.monotonic(), raw.rtc), 0
                        delay = origin[0] + ticks / 1e7 / rate - time.monotonic()
                        if delay > 0 and self._stop.wait(delay):
                            return
                    if not self._handle(raw):
                        return
            except Ch10Error as exc:
                with self.lock:
                    self.damaged += 1
                    self.fatal = f"recording damaged: {exc}"

    def _handle(self, raw) -> bool:
        """Decode and publish one packet. False when a recording must stop here (a packet
        that cannot be decoded or dated: the whole file is then suspect, as for
        ch10-to-bag); on a UDP stream such a packet is counted and the stream goes on."""
        from solver_core.telemetry.air_data import AirDataStep
        from solver_core.telemetry.ch10_stream import Ch10Error

        now = time.monotonic()
        with self.lock:
            if self._first_packet is None:
                self._first_packet = now
            self._last_packet = now
            try:
                items = self.decoder.feed(raw)
            except Ch10Error as exc:
                if self._p["source"] == "file":
                    self.fatal = f"recording cannot be decoded: {exc}"
                    return False
                if raw.data_type == 0x11:
                    self.time_errors += 1
                else:
                    self.damaged += 1
                self.last_error = str(exc)
                return True
        for item in items:
            if isinstance(item, AirDataStep):
                self._publish_step(item)
            else:
                self._publish_accel(item)
        return True

    def _publish_step(self, step) -> None:
        values = step.values
        if self._p["output"] == "stamped":
            if not all(k in values for k in ("mach", "density", "altitude")):
                with self.lock:
                    self.incomplete_steps += 1
                return
            msg = self._AirData()
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(step.time_ns, 1_000_000_000)
            msg.header.frame_id = self.map.name
            msg.mach, msg.density, msg.altitude = (float(values[k]) for k in
                                                   ("mach", "density", "altitude"))
            self._air_pub.publish(msg)
        else:
            for name in ("density", "altitude", "mach"):
                if name in values:
                    self._topic_pubs[name].publish(Float64(data=float(values[name])))
            if len(values) < 3:
                with self.lock:
                    self.incomplete_steps += 1
        with self.lock:
            self.published["air data"] += 1

    def _publish_accel(self, block) -> None:
        pub = self._imu_pubs[block.name]
        msg = Imu()
        msg.header.frame_id = block.name
        msg.orientation_covariance[0] = -1.0
        msg.angular_velocity_covariance[0] = -1.0
        for t, v in zip(block.times_ns.tolist(), block.values.tolist()):
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(t, 1_000_000_000)
            msg.linear_acceleration.z = v
            pub.publish(msg)
        with self.lock:
            self.published[block.name] += len(block.times_ns)

    # -- diagnostics -------------------------------------------------------------------------
    def snapshot(self) -> tuple[int, str, dict]:
        """(level, message, values) of the telemetry status now (see the module docstring).
        Counts that grew since the previous snapshot are what the period's WARN names."""
        d = self.decoder
        now = time.monotonic()
        with self.lock:
            refused = d.refused_total()
            counts = {"packets": sum(d.packets.values()), "words": d.words,
                      "incomplete": self.incomplete_steps, "damaged": self.damaged,
                      "lost": self.udp.lost, "late": self.udp.late,
                      "problems": sum(self.datagram_problems.values()),
                      "time_errors": self.time_errors, "events": len(d.clock.events),
                      "analog_breaks": d.analog_breaks}
            before, refused_before = self._period_mark
            t0 = before.get("at", self._started)
            grew = {k: v - before.get(k, 0) for k, v in counts.items()}
            span = max(now - t0, 1e-9)
            for name, seen in d.words_seen.items():
                if seen != self._words_seen.get(name, (0, None))[0]:
                    self._words_seen[name] = (seen, now)
            values = {
                "packets_per_s": f"{grew['packets'] / span:.1f}",
                "words_per_s": f"{grew['words'] / span:.1f}",
                "packets": counts["packets"], "words": counts["words"],
                "air_data_published": self.published["air data"],
                "incomplete_steps": self.incomplete_steps,
                "time_source": self._time_state(),
                "datagrams_lost": self.udp.lost, "datagrams_late": self.udp.late,
                "damaged_packets": self.damaged, "time_packets_refused": self.time_errors,
                "untimed_packets": d.untimed_packets, "analog_breaks": d.analog_breaks,
            }
            for reason in sorted(refused):
                values[f"refused_{reason.replace(' ', '_')}"] = refused[reason]
            for a in self.map.accelerometers:
                values[f"accel_{a.name}_published"] = self.published[a.name]
            if self.last_error:
                values["last_error"] = self.last_error
            self._period_mark = ({**counts, "at": now}, Counter(refused))
            period_refused = refused - refused_before
            events = d.clock.events
            stale = self._p["stale_timeout"]
            waited = self._first_packet is not None and now - self._first_packet > stale
            if self.fatal:
                return DiagnosticStatus.ERROR, self.fatal, values
            if self._last_packet is None:
                return DiagnosticStatus.STALE, "no Chapter 10 packet yet", values
            silent = now - self._last_packet
            if silent > stale:
                return DiagnosticStatus.STALE, f"no Chapter 10 packet for {silent:.1f} s", values
            if not d.clock.synchronised and self.time_errors:
                return DiagnosticStatus.ERROR, (f"the data cannot be dated: {self.last_error}"), \
                    values
            warnings = []
            if not d.clock.synchronised:
                warnings.append("no time packet yet: values are not published")
            free = d.clock.free_running_s(d.latest_packet_ns)
            if free is not None:
                warnings.append(f"time free-running: no time packet for {free:.1f} s, values "
                                "timed by the relative time counter")
            if period_refused:
                warnings.append("refused words: " + ", ".join(
                    f"{r} {n}" for r, n in sorted(period_refused.items())))
            if grew["incomplete"]:
                warnings.append(f"{grew['incomplete']} incomplete air-data steps")
            if grew["events"]:
                warnings.extend(e.text for e in events[-min(grew["events"], 3):])
            for key, text in (("lost", "datagrams lost"), ("late", "datagrams late or twice "
                              "(dropped)"), ("problems", "datagrams not used"),
                              ("analog_breaks", "analog packets not following on (filter "
                               "restarted)")):
                if grew[key]:
                    warnings.append(f"{grew[key]} {text}")
            if grew["damaged"] or grew["time_errors"]:
                warnings.append(f"{grew['damaged'] + grew['time_errors']} packets not decoded: "
                                f"{self.last_error}")
            missing = d.missing()
            if missing and waited:
                warnings.append("named in the map, not come: " + "; ".join(missing))
            quiet = [f"{name} ({now - at:.1f} s)" for name, (_, at) in sorted(self._words_seen.items())
                     if at is not None and now - at > stale]
            if quiet:
                warnings.append("no words for over stale_timeout: " + ", ".join(quiet))
            if warnings:
                return DiagnosticStatus.WARN, "; ".join(warnings), values
            return DiagnosticStatus.OK, (f"{values['packets_per_s']} packets/s, "
                                         f"{values['words_per_s']} words/s"), values

    def _time_state(self) -> str:
        clock = self.decoder.clock
        if not clock.synchronised:
            return "waiting for the first time packet"
        return f"{clock.time_packets} time packets; {clock.year_text()}"

    def _publish_status(self) -> None:
        level, message, values = self.snapshot()
        msg = DiagnosticArray()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.status = [DiagnosticStatus(level=level, name=self._status_name, message=message,
                                       hardware_id=self._hardware_id,
                                       values=[KeyValue(key=k, value=str(v))
                                               for k, v in values.items()])]
        self._diag.publish(msg)

    def destroy_node(self):
        self._stop.set()
        if self._reader.is_alive():
            self._reader.join(timeout=2.0)
        if self._socket is not None:
            self._socket.close()
        return super().destroy_node()


def main(args=None) -> int:
    """Entry point of ``lib/flutter_ros/ch10_bridge``: a bad parameter or map, or a port that
    cannot be bound: one line ``ch10_bridge: error: …`` on stderr, exit status 2."""
    from flutter_ros.params import run_node
    from solver_core.errors import FlutterCoreError

    return run_node("ch10_bridge", args, Ch10BridgeNode, rclpy.spin,
                    errors=(FlutterCoreError, OSError))


if __name__ == "__main__":
    sys.exit(main())
