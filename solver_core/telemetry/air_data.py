"""Air-data steps from decoded words: the map's step rule, SI units, and density.

One step per valid value of the map's ``step_quantity`` (Mach in the bundled maps), at that
value's time. Every other quantity enters the step with its newest valid value if that is no
older than ``max_age_s``; an older one is left out, so a silent sensor makes a gap, never a
held number. Published values (the suite's flight format, :data:`OUTPUTS`):

- ``mach``;
- ``altitude``: the geopotential pressure altitude in metres (the pressure altitude the air
  data computer sends, converted from feet; on a standard day it equals the geopotential
  altitude);
- ``density`` = p / (R·T) with R = R*/M of the 1976 standard
  (:data:`solver_core.flutter.atmosphere.GAS_CONSTANT`), T the static air temperature and
  p the static pressure — rule ``static pressure``; where the static pressure is absent or
  stale, p of the ICAO standard atmosphere at the pressure altitude — rule ``pressure
  altitude``. Each step says which rule gave its density.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

from solver_core.telemetry.telemetry_map import TelemetryMap
from solver_core.telemetry.units import to_si

__all__ = ["AirDataStep", "AirDataAssembler", "OUTPUTS", "RULE_STATIC_PRESSURE",
           "RULE_PRESSURE_ALTITUDE"]

OUTPUTS = ("mach", "altitude", "density")
RULE_STATIC_PRESSURE = "static pressure"
RULE_PRESSURE_ALTITUDE = "pressure altitude"


@dataclass(frozen=True)
class AirDataStep:
    """Published values of one step (by :data:`OUTPUTS` name, SI) at ``time_ns``."""

    time_ns: int
    values: Mapping[str, float]
    density_rule: str | None


class AirDataAssembler:
    """Holds the newest valid value of each quantity and closes steps (module docstring)."""

    def __init__(self, telemetry_map: TelemetryMap):
        from solver_core.flutter.atmosphere import GAS_CONSTANT, pressure_altitude_state

        self.map = telemetry_map
        self._gas_constant = GAS_CONSTANT
        self._standard = pressure_altitude_state
        self._max_age_ns = int(round(telemetry_map.max_age_s * 1e9))
        self.latest: dict[str, tuple[int, float]] = {}
        self.rules = {RULE_STATIC_PRESSURE: 0, RULE_PRESSURE_ALTITUDE: 0, "none": 0}

    def accept(self, quantity: str, time_ns: int, value_si: float) -> AirDataStep | None:
        """Take a valid value (SI); return the step it closes, if it is the step quantity."""
        self.latest[quantity] = (time_ns, value_si)
        if quantity == self.map.step_quantity:
            return self._step(time_ns)
        return None

    def to_si(self, quantity: str, value: float) -> float:
        return float(to_si(quantity, self.map.quantities[quantity].unit, value))

    def _fresh(self, quantity: str, time_ns: int) -> float | None:
        held = self.latest.get(quantity)
        if held is None or abs(time_ns - held[0]) > self._max_age_ns:
            return None
        return held[1]

    def _step(self, time_ns: int) -> AirDataStep:
        mach = self._fresh("mach", time_ns)
        altitude = self._fresh("pressure_altitude", time_ns)
        temperature = self._fresh("static_air_temperature", time_ns)
        pressure = self._fresh("static_pressure", time_ns)
        rule = None
        if temperature is not None and pressure is not None:
            rule = RULE_STATIC_PRESSURE
        elif temperature is not None and altitude is not None:
            try:
                pressure = self._standard(altitude)[1]
                rule = RULE_PRESSURE_ALTITUDE
            except ValueError:
                pressure = None
        values = {}
        if mach is not None:
            values["mach"] = mach
        if altitude is not None:
            values["altitude"] = altitude
        if rule is not None:
            values["density"] = pressure / (self._gas_constant * temperature)
        self.rules[rule or "none"] += 1
        return AirDataStep(time_ns, values, rule)
