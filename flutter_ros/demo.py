"""``make demo``: the main job end to end on the bundled default wing and flight.

1. Reuse by content hash — the bundled data/tables/ha145_aluminium_bem.npz, or a
   table built earlier in out/tables/ — or build the Q table of the 15° swept aluminium
   wing (config/wings/ha145_aluminium.yaml; BEM + thickness, 10 modes, about 2 min).
2. Start the monitor (config/monitor.yaml + config/flights/monitor_replay.yaml) as a
   separate process on loopback in its own ROS domain.
3. Replay the bundled flight test/data/flights/accel_12km through it in lockstep.
4. Print the timeline (time, Mach, altitude, margin, flutter frequency, level) and write
   out/demo/accel_12km_out (the output bag) and out/demo/accel_12km.png (margin and
   frequency over the flight).

Every file it writes is checked first (:mod:`solver_core.output_paths`): none may be one of
its inputs (the flight, the bundled table, the wing, the params files) or lie inside the
flight bag, whatever ``--out`` says.

    python -m flutter_ros.demo [--flight NAME] [--out DIR] [--rebuild]
    python -m flutter_ros.demo --ch10 [NAME]      (make demo-ch10)

With ``--ch10`` the flight is a bundled Chapter 10 recording instead (test/data/ch10/NAME.c10,
default accel_12km: ARINC 429 air data and four accelerometers): it is first converted by
``flutter-core ch10-to-bag`` into out/demo/NAME_ch10 (its summary printed; the bag of an
earlier demo run is removed first), and that bag is replayed: .c10 → bag → monitor →
margins and plot.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

from flutter_ros.processes import PACKAGE_ROOT

__all__ = ["main", "CH10_DIR", "CH10_FLIGHTS"]

#: The bundled Chapter 10 recordings (test/data/ch10/README.md) and the map each needs.
CH10_DIR = PACKAGE_ROOT / "test" / "data" / "ch10"
CH10_FLIGHTS = {"accel_12km": "air_data_arinc429.yaml", "climb": "air_data_ms1553.yaml",
                "leave_table": "air_data_arinc429.yaml",
                "density_dropout": "air_data_arinc429.yaml"}


def convert_ch10(name: str, bag: Path) -> bool:
    """``flutter-core ch10-to-bag`` of the bundled recording ``name`` into ``bag``, the demo's
    own output (a previous one is removed first: the command never replaces a bag); False
    if it failed."""
    import shutil

    from solver_core.cli import main as flutter_core
    from solver_core.resources import share_root

    bag.parent.mkdir(parents=True, exist_ok=True)
    if (bag / "metadata.yaml").is_file():
        shutil.rmtree(bag)
    return flutter_core(["ch10-to-bag", str(CH10_DIR / f"{name}.c10"), "-o", str(bag), "--map",
                         str(share_root() / "config" / "telemetry" / CH10_FLIGHTS[name])]) == 0


def main(argv=None) -> int:
    from flutter_ros.make_flights import (DEFAULT_TABLE, DEFAULT_TABLE_REQUEST, FLIGHT_DIR,
                                          FLIGHTS, REPLAY_PARAMS)

    parser = argparse.ArgumentParser(prog="python -m flutter_ros.demo", description=__doc__.split("\n\n")[0])
    parser.add_argument("--flight", default="accel_12km", choices=sorted(FLIGHTS))
    parser.add_argument("--out", default=str(PACKAGE_ROOT / "out"), help="output directory")
    parser.add_argument("--rebuild", action="store_true", help="rebuild the table even if it matches")
    parser.add_argument("--ch10", nargs="?", const="accel_12km", default=None, metavar="NAME",
                        choices=sorted(CH10_FLIGHTS), help="replay a bundled Chapter 10 "
                        "recording (default accel_12km) converted to a bag first")
    args = parser.parse_args(argv)
    out = Path(args.out)
    if args.ch10:
        args.flight = args.ch10

    from flutter_ros.processes import (clean_shared_memory, free_domain_id, ros_environment,
                                       start_node, stop_node)
    from flutter_ros.replay import replay
    from flutter_ros.table_build import build_or_reuse
    from flutter_ros.timeline import format_timeline, plot_timeline, read_timeline
    from solver_core.errors import FlutterCoreError
    from solver_core.output_paths import BAG, FILE, check_output

    request = DEFAULT_TABLE_REQUEST()
    suffix = "_ch10" if args.ch10 else ""
    flight_bag = out / "demo" / f"{args.flight}_ch10" if args.ch10 else FLIGHT_DIR / args.flight
    out_bag = out / "demo" / f"{args.flight}{suffix}_out"
    png = out / "demo" / f"{args.flight}{suffix}.png"
    log_path = out / "demo" / "monitor.log"
    built_table = out / "tables" / DEFAULT_TABLE.name
    try:
        # every file the demo writes, before a table build of minutes: none is an input, and
        # none lies inside the flight bag; the demo makes the folders under --out itself
        inputs = [FLIGHT_DIR / args.flight, DEFAULT_TABLE, request.wing, *REPLAY_PARAMS]
        if args.ch10:
            inputs[0] = CH10_DIR / f"{args.ch10}.c10"
            check_output(flight_bag, label="demo: converted bag", inputs=inputs, kind=BAG,
                         create_within=out)
        outputs: dict = {}
        for label, path, kind in (("output bag", out_bag, BAG), ("plot", png, FILE),
                                  ("monitor log", log_path, FILE), ("table", built_table, FILE)):
            check_output(path, label=f"demo: {label}", inputs=inputs, outputs=outputs, kind=kind,
                         create_within=out)
            outputs[label] = path
    except FlutterCoreError as exc:
        print(f"demo: error: {exc}", file=sys.stderr)
        return 2
    print(f"demo: table for {Path(request.wing).name}: {request.method}"
          f"{' + thickness' if request.thickness else ''}, {request.n_modes} modes, "
          f"Mach {request.machs[0]}-{request.machs[-1]}, {len(request.ks)} reduced frequencies")
    last = [0.0]

    def progress(done, total, mach, k, elapsed):
        if done == total or time.monotonic() - last[0] > 1.0:
            last[0] = time.monotonic()
            print(f"  building: {done}/{total} (M = {mach:g}, k = {k:g}) {elapsed:.1f} s", flush=True)

    try:
        table, table_path, reused = None, None, False
        if not args.rebuild:
            # the bundled table answers the same request: use it when it still does
            from flutter_ros.table_build import matches_request

            table = matches_request(DEFAULT_TABLE, request)
            table_path, reused = (DEFAULT_TABLE, True) if table is not None else (None, False)
            if reused:
                print(f"  reusing the bundled {DEFAULT_TABLE} (same wing hash and grid)")
        if table is None:
            # the demo's own output folder: made here, so that build_or_reuse's rule (missing
            # directories only inside the working directory) holds wherever --out points
            (out / "tables").mkdir(parents=True, exist_ok=True)
            table, table_path, reused = build_or_reuse(
                request, built_table, reuse=not args.rebuild,
                progress=progress, log=lambda s: print(f"  {s}"))
    except FlutterCoreError as exc:
        print(f"demo: error: {exc}", file=sys.stderr)
        return 2
    if args.ch10:
        print(f"demo: converting {CH10_DIR.name}/{args.ch10}.c10 (Chapter 10) -> {flight_bag}")
        if not convert_ch10(args.ch10, flight_bag):
            return 2
    domain = free_domain_id()
    os.environ.update(ros_environment(domain))
    log_path.parent.mkdir(parents=True, exist_ok=True)
    print(f"demo: monitor on table {table_path.name} (hash {table.content_hash[:12]}), "
          f"ROS_DOMAIN_ID {domain}, loopback only; log {log_path}")
    proc = start_node("monitor", domain, REPLAY_PARAMS, {"table_path": str(table_path)},
                      log_path=log_path)
    try:
        print(f"demo: replaying {args.flight} ({FLIGHTS[args.flight].description})")
        summary = replay(flight_bag, out_bag, overwrite=True, log=lambda s: None)
    except Exception as exc:      # report, with the monitor's log, then fail
        print(f"demo: replay failed: {exc}\n--- monitor log\n{log_path.read_text()}", file=sys.stderr)
        return 1
    finally:
        stop_node(proc)
        clean_shared_memory()
    rows = read_timeline(out_bag)
    if args.ch10 and rows:
        # bag time is Chapter 10 time (ns since 1970): the timeline counts from the first answer
        import dataclasses
        import datetime as dt

        origin = rows[0].time
        start = dt.datetime.fromtimestamp(origin, dt.timezone.utc).isoformat(timespec="milliseconds")
        print(f"demo: times below in s since the first answer, {start} (Chapter 10 time)")
        rows = [dataclasses.replace(r, time=r.time - origin) for r in rows]
    print(f"demo: {summary['answered']} answers to {summary['steps']} samples; timeline "
          "(every 10th row and every change of level):")
    print(format_timeline(rows, every=10))
    png = plot_timeline(rows, png,
                        title=f"{args.flight}{' (from Chapter 10)' if args.ch10 else ''}: "
                              f"{FLIGHTS[args.flight].description}")
    print(f"demo: output bag {out_bag}\ndemo: plot {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
