"""The bundled flights and their golden outputs — generated deliberately, never by the tests.

    python -m flutter_ros.make_flights            # input bags  test/data/flights/<name>/
    python -m flutter_ros.make_flights --golden   # + golden outputs test/data/golden/<name>/
    python -m flutter_ros.make_flights --table    # + rebuild the bundled default table first

Each flight is air data at 10 Hz (mcap; the dropout flight in sqlite3, so both storages are read) (bag time from 1 s, integer ns): Mach, geometric altitude
(m) and density (kg/m³, the 1976 standard atmosphere at that altitude,
:func:`solver_core.flutter.standard_atmosphere`). ``--golden`` starts a monitor on the
bundled table (:data:`DEFAULT_TABLE`) with config/monitor.yaml + config/flights/
monitor_replay.yaml, replays every flight in lockstep and writes its outputs as the golden
bag. Regenerate the golden bags only when a change of the monitor's answers is intended,
and say so in the commit.
"""
from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from flutter_ros.processes import PACKAGE_ROOT
from solver_core.resources import resolve_user_path, share_root

__all__ = ["FLIGHTS", "Flight", "DEFAULT_TABLE", "DEFAULT_TABLE_NAME", "DEFAULT_TABLE_REQUEST", "FLIGHT_DIR",
           "GOLDEN_DIR", "flight_messages", "write_flight", "main", "REPLAY_PARAMS"]

#: The bundled flights and their golden replays are test data of the source tree.
DATA = PACKAGE_ROOT / "test" / "data"
FLIGHT_DIR = DATA / "flights"
GOLDEN_DIR = DATA / "golden"
#: The bundled default table as config/monitor.yaml names it (relative: looked up in
#: share/flutter_ros, where an install puts data/), and the file itself.
DEFAULT_TABLE_NAME = "data/tables/ha145_aluminium_bem.npz"
DEFAULT_TABLE = share_root() / DEFAULT_TABLE_NAME
REPLAY_PARAMS = [share_root() / "config" / "monitor.yaml",
                 share_root() / "config" / "flights" / "monitor_replay.yaml"]
RATE_HZ = 10
START_NS = 1_000_000_000


def _default_request():
    """The bundled table's request: the precompute node's defaults (config/precompute.yaml
    gives the same values) on the bundled default wing."""
    from flutter_ros.precompute_node import PARAMETERS
    from flutter_ros.table_build import TableRequest

    p = {s.name: s.default for s in PARAMETERS}
    return TableRequest(wing=str(resolve_user_path(p["wing"])), machs=list(p["machs"]),
                        ks=list(p["ks"]), method=p["method"], thickness=p["thickness"],
                        n_modes=p["n_modes"], bem_formulation=p["bem_formulation"])


DEFAULT_TABLE_REQUEST = _default_request


@dataclass(frozen=True)
class Flight:
    """A flight: duration (s) and Mach(t), altitude(t) m; ``density_gap`` (t0, t1) s
    during which the density sensor is silent."""

    name: str
    description: str
    duration: float
    mach: Callable[[np.ndarray], np.ndarray]
    altitude: Callable[[np.ndarray], np.ndarray]
    density_gap: tuple[float, float] | None = None
    storage: str = "mcap"


FLIGHTS = {f.name: f for f in (
    Flight("accel_12km", "supersonic acceleration at 12.4 km, Mach 1.6 -> 2.98 in 27.6 s; "
           "crosses the 15 % warning line and then the flutter boundary",
           27.6, lambda t: 1.6 + 0.05 * t, lambda t: np.full_like(t, 12400.0)),
    Flight("climb", "climb 12 km -> 18 km while accelerating Mach 1.25 -> 2.9 in 30 s",
           30.0, lambda t: 1.25 + 0.055 * t, lambda t: 12000.0 + 200.0 * t),
    Flight("leave_table", "at 16 km, Mach 2.6 -> 3.3 -> 2.6 in 20 s: leaves the table "
           "(Mach 1.2-3.0) and comes back", 20.0,
           lambda t: 3.3 - 0.07 * np.abs(t - 10.0), lambda t: np.full_like(t, 16000.0)),
    Flight("density_dropout", "steady Mach 1.8 at 16 km for 12 s; the density sensor is "
           "silent from 4 s to 7 s", 12.0,
           lambda t: np.full_like(t, 1.8), lambda t: np.full_like(t, 16000.0),
           density_gap=(4.0, 7.0), storage="sqlite3"),
)}


def flight_messages(flight: Flight):
    """The flight's messages as :class:`flutter_ros.bags.BagMessage` (bag time order)."""
    from flutter_ros.bags import FLOAT64, BagMessage, encode, typestore
    from flutter_ros.replay import INPUT_TOPICS
    from solver_core.flutter import standard_atmosphere

    Float64 = typestore().types[FLOAT64]
    steps = np.arange(int(round(flight.duration * RATE_HZ)) + 1)
    t = steps / RATE_HZ
    mach, altitude = flight.mach(t), flight.altitude(t)
    out = []
    for i, (ti, m, h) in enumerate(zip(t, mach, altitude)):
        stamp = START_NS + int(steps[i]) * (1_000_000_000 // RATE_HZ)
        values = {"mach": float(m), "altitude": float(h),
                  "density": float(standard_atmosphere(float(h))[2])}
        if flight.density_gap and flight.density_gap[0] <= ti < flight.density_gap[1]:
            del values["density"]
        for name in ("density", "altitude", "mach"):
            if name in values:
                out.append(BagMessage(INPUT_TOPICS[name], FLOAT64, stamp,
                                      encode(Float64(data=values[name]), FLOAT64)))
    return out


def write_flight(flight: Flight, directory: Path = FLIGHT_DIR) -> Path:
    from flutter_ros.bags import write_bag

    return write_bag(directory / flight.name, flight_messages(flight), storage=flight.storage,
                     overwrite=True)


def make_golden(names, table: str = DEFAULT_TABLE_NAME, log=print) -> None:
    """Replay each flight through a fresh monitor on ``table``; write the golden bags."""
    import os

    from flutter_ros.processes import (clean_shared_memory, free_domain_id, ros_environment,
                                       start_node, stop_node)
    from flutter_ros.replay import replay

    domain = free_domain_id()
    os.environ.update(ros_environment(domain))   # this process replays: same isolated domain
    for name in names:
        # a fresh monitor per flight: every golden starts from the same state
        proc = start_node("monitor", domain, REPLAY_PARAMS, {"table_path": str(table)})
        try:
            replay(FLIGHT_DIR / name, GOLDEN_DIR / name, overwrite=True, log=log)
        finally:
            stop_node(proc)
    clean_shared_memory()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m flutter_ros.make_flights",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--golden", action="store_true", help="also replay and write golden bags")
    parser.add_argument("--table", action="store_true", help="rebuild the bundled table first")
    parser.add_argument("names", nargs="*", help=f"flights (default all: {', '.join(FLIGHTS)})")
    args = parser.parse_args(argv)
    names = args.names or list(FLIGHTS)
    for name in names:
        if name not in FLIGHTS:
            print(f"make_flights: unknown flight {name!r}; known: {', '.join(FLIGHTS)}",
                  file=sys.stderr)
            return 2
    from solver_core.errors import InputError
    from solver_core.output_paths import BAG, check_output

    try:
        # every output before any work: the table never the wing, a golden bag never the
        # flight it replays (write_flight, replay and build_or_reuse check again as they write)
        for name in names:
            check_output(FLIGHT_DIR / name, label=f"flight {name}", kind=BAG)
            if args.golden:
                check_output(GOLDEN_DIR / name, label=f"golden {name}", kind=BAG,
                             inputs=[FLIGHT_DIR / name, DEFAULT_TABLE])
        if args.table:
            from flutter_ros.table_build import build_or_reuse, check_output as check_table

            check_table(DEFAULT_TABLE, inputs=[DEFAULT_TABLE_REQUEST().wing])
            build_or_reuse(DEFAULT_TABLE_REQUEST(), DEFAULT_TABLE, reuse=False, log=print)
    except InputError as exc:
        print(f"make_flights: error: {exc}", file=sys.stderr)
        return 2
    for name in names:
        print(f"flight {name}: {write_flight(FLIGHTS[name])}")
    if args.golden:
        make_golden(names)
    return 0


if __name__ == "__main__":
    sys.exit(main())
