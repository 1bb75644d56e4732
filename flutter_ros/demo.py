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
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

from flutter_ros.processes import PACKAGE_ROOT

__all__ = ["main"]


def main(argv=None) -> int:
    from flutter_ros.make_flights import (DEFAULT_TABLE, DEFAULT_TABLE_REQUEST, FLIGHT_DIR,
                                          FLIGHTS, REPLAY_PARAMS)

    parser = argparse.ArgumentParser(prog="python -m flutter_ros.demo", description=__doc__.split("\n\n")[0])
    parser.add_argument("--flight", default="accel_12km", choices=sorted(FLIGHTS))
    parser.add_argument("--out", default=str(PACKAGE_ROOT / "out"), help="output directory")
    parser.add_argument("--rebuild", action="store_true", help="rebuild the table even if it matches")
    args = parser.parse_args(argv)
    out = Path(args.out)

    from flutter_ros.processes import (clean_shared_memory, free_domain_id, ros_environment,
                                       start_node, stop_node)
    from flutter_ros.replay import replay
    from flutter_ros.table_build import build_or_reuse
    from flutter_ros.timeline import format_timeline, plot_timeline, read_timeline
    from solver_core.errors import FlutterCoreError
    from solver_core.output_paths import BAG, FILE, check_output

    request = DEFAULT_TABLE_REQUEST()
    out_bag = out / "demo" / f"{args.flight}_out"
    png = out / "demo" / f"{args.flight}.png"
    log_path = out / "demo" / "monitor.log"
    built_table = out / "tables" / DEFAULT_TABLE.name
    try:
        # every file the demo writes, before a table build of minutes: none is an input, and
        # none lies inside the flight bag; the demo makes the folders under --out itself
        inputs = [FLIGHT_DIR / args.flight, DEFAULT_TABLE, request.wing, *REPLAY_PARAMS]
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
    domain = free_domain_id()
    os.environ.update(ros_environment(domain))
    log_path.parent.mkdir(parents=True, exist_ok=True)
    print(f"demo: monitor on table {table_path.name} (hash {table.content_hash[:12]}), "
          f"ROS_DOMAIN_ID {domain}, loopback only; log {log_path}")
    proc = start_node("monitor", domain, REPLAY_PARAMS, {"table_path": str(table_path)},
                      log_path=log_path)
    try:
        print(f"demo: replaying {args.flight} ({FLIGHTS[args.flight].description})")
        summary = replay(FLIGHT_DIR / args.flight, out_bag, overwrite=True, log=lambda s: None)
    except Exception as exc:      # report, with the monitor's log, then fail
        print(f"demo: replay failed: {exc}\n--- monitor log\n{log_path.read_text()}", file=sys.stderr)
        return 1
    finally:
        stop_node(proc)
        clean_shared_memory()
    rows = read_timeline(out_bag)
    print(f"demo: {summary['answered']} answers to {summary['steps']} samples; timeline "
          "(every 10th row and every change of level):")
    print(format_timeline(rows, every=10))
    png = plot_timeline(rows, png,
                        title=f"{args.flight}: {FLIGHTS[args.flight].description}")
    print(f"demo: output bag {out_bag}\ndemo: plot {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
