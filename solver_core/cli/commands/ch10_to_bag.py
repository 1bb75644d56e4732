"""``flutter-core ch10-to-bag``: an IRIG 106 Chapter 10 recording as a flight bag.

    flutter-core ch10-to-bag IN.c10 -o FLIGHT.mcap [--map MAP.yaml] [--year YYYY]
        [--storage mcap|sqlite3]

The bag has the bundled flights' topics and types (air data as std_msgs/Float64 on
/air_data/{mach,density,altitude}, accelerometers as sensor_msgs/Imu on
/flutter/accel/<name>), bag time = Chapter 10 time, so ``flutter-replay`` and ``--check``
take it unchanged. The map (default: the bundled ARINC 706 air-data map,
config/telemetry/air_data_arinc429.yaml) says which channel and word carries what.
A summary follows on stdout: packets, time span and source of the year, values and refused
words per quantity by reason, the density rule of each step, gaps and jumps of time.

Damage (a wrong sync pattern, a checksum that does not match, a packet cut short) ends the
conversion: everything before the damaged packet is written, and the command exits with
status 2 and one line naming the byte offset. An air-data quantity of the map that never
comes is an error too (no bag is written: the map does not fit the recording); an
accelerometer that never comes is named in the summary.
"""
from __future__ import annotations

COMMAND = "ch10-to-bag"
HELP = "convert an IRIG 106 Chapter 10 recording into a flight bag for flutter-replay"
INPUTS = {"recording": "Chapter 10 file"}
OUTPUTS = ("output",)
OUTPUT_KINDS = {"output": "bag"}
DEFAULT_MAP = "config/telemetry/air_data_arinc429.yaml"
#: Recordings larger than this are decoded in a second process by default (--jobs).
PARALLEL_FROM_BYTES = 16 << 20


def add_arguments(parser) -> None:
    parser.add_argument("recording", metavar="IN.c10", help="Chapter 10 recording (.c10/.ch10)")
    parser.add_argument("-o", "--output", required=True, metavar="FLIGHT.mcap",
                        help="bag directory to write (must not exist)")
    parser.add_argument("--map", dest="map_path", metavar="MAP.yaml", default=None,
                        help=f"telemetry map (default: the bundled {DEFAULT_MAP})")
    parser.add_argument("--year", type=int, default=None,
                        help="year of the recording, for time packets in IRIG day format "
                             "(default: from the TMATS record's G\\OD)")
    parser.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap")
    parser.add_argument("--jobs", type=int, choices=(1, 2), default=None,
                        help="2: decode in a second process while this one writes the bag "
                             "(default for recordings over 16 MB when there are two cores); "
                             "1: all in this process. The bag is the same")


def implicit_inputs(args) -> list:
    return [_map_path(args)]


def _map_path(args):
    from solver_core.resources import resolve_user_path

    return args.map_path if args.map_path is not None else str(resolve_user_path(DEFAULT_MAP))


def run(args) -> int:
    import os
    import sys

    from solver_core.errors import InputError
    from solver_core.telemetry.telemetry_map import load_map

    from solver_core.telemetry.clock import YEARS

    if args.year is not None and not YEARS[0] <= args.year <= YEARS[1]:
        raise InputError(f"--year = {args.year}: must be in [{YEARS[0]}, {YEARS[1]}] (a bag's "
                         "time has 32-bit seconds)")
    map_path = _map_path(args)
    telemetry_map = load_map(map_path)
    if os.path.lexists(args.output):
        raise InputError(f"--output = {args.output!r}: already exists (a bag is never "
                         "overwritten)")
    from flutter_ros.bags import write_bag
    from flutter_ros.ch10_bag import convert_recording
    from solver_core.telemetry.ch10_stream import Ch10Error

    name = os.path.basename(args.recording)
    # a second process costs about 2 s to start: worth it from some tens of seconds of work
    large = os.path.getsize(args.recording) > PARALLEL_FROM_BYTES
    jobs = args.jobs if args.jobs is not None else (min(2, os.cpu_count() or 1) if large else 1)
    stream, result = convert_recording(args.recording, map_path, year=args.year, where=name,
                                       jobs=jobs)

    class _Refused(Exception):
        """Raised inside the bag writer's loop so that it removes its staging directory."""

    def messages():
        yield from stream
        if result.missing and result.damage is None:
            raise _Refused(InputError(f"map {telemetry_map.name}: never came in {name}: "
                                      + "; ".join(result.missing)))
        if not result.messages:
            raise _Refused(Ch10Error(*result.damage) if result.damage else InputError(
                f"{name}: no air-data step could be decoded (nothing written)"))

    try:
        write_bag(args.output, messages(), storage=args.storage)
    except _Refused as refused:
        raise refused.args[0] from None
    missing = result.missing + result.missing_accelerometers
    print(f"{name} -> {args.output}: {result.messages} messages (map {telemetry_map.name})")
    for line in result.summary:
        print(f"  {line}")
    if missing:
        print("  named in the map, never came: " + "; ".join(missing))
    if result.damage:
        print(f"flutter-core ch10-to-bag: error: {result.damage[0]} (everything before it "
              "was converted)", file=sys.stderr)
        return 2
    return 0
