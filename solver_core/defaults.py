"""The flutter settings every entry point starts from, in one place.

``flutter-core flutter``/``matched``/``qtable``, the ``monitor`` and ``precompute`` nodes'
built-in parameter defaults and the shipped params files (``config/monitor.yaml``,
``config/precompute.yaml``) all take these values, so the same table, Mach number and density
give the same answer whichever way a user asks (a test holds the params files to them).
"""
from __future__ import annotations

__all__ = ["FLUTTER_METHOD", "STRUCTURAL_DAMPING", "SPEED_MIN", "SPEED_MAX", "N_MODES",
           "N_MODES_RULE", "MAX_N_SPEEDS", "SPEED_LIMITS", "DENSITY_LIMITS"]

#: Flutter solution method: "pk" (the p-k method) or "k" (the K method, eq. 33).
FLUTTER_METHOD = "pk"

#: Structural damping g (= 2ζ) assumed on every mode, viscous form (docs/FLUTTER.md). 0.03 is
#: typical of built-up metal wings and the MIL-A-8870C threshold; replace it with ground
#: vibration test values for a real aircraft.
STRUCTURAL_DAMPING = 0.03

#: Searched true airspeeds, m/s: from a slow approach speed to Mach 6 at altitude. A range the
#: table's reduced frequencies do not cover at one end leaves those roots unevaluated (the
#: answer says which); a flutter speed above SPEED_MAX is reported as "none in the range"
#: (the margin is then a lower bound, and every answer says so).
SPEED_MIN = 100.0
SPEED_MAX = 2000.0
#: Most speeds of one p-k sweep (a V-g diagram or a flutter search): far more than a plot
#: resolves or a crossing needs (the search refines by root finding); 5000 speeds of the
#: bundled 10-mode table take about 5 s, and 10 million asked for hours.
MAX_N_SPEEDS = 5000
#: Bounds of any speed range asked for, m/s: a walking pace to ten times orbital speed.
#: A lower end of 4.9e-324 m/s overflowed k = ω b / V.
SPEED_LIMITS = (0.1, 1.0e5)
#: Bounds of a fluid density given to a flutter solution, kg/m³: the air above 100 km to
#: ten times a pressurised heavy-gas tunnel's (R-134a at 1 atm is 4.25). 1.8e308 made the
#: p-k matrices infinite (a LinAlgError traceback). The monitor's plausibility band for air
#: data is narrower (flutter_ros.monitor_core.DENSITY_MIN / DENSITY_MAX).
DENSITY_LIMITS = (1.0e-9, 100.0)

#: Natural modes retained in a table, and the rule they come from.
N_MODES = 10
N_MODES_RULE = ("10 modes: on the bundled 15° swept wings the flutter speed changes by 1.4 % "
                "from 9 to 10 modes (mode 10, near 2.7 kHz, couples) and by under 0.2 % from 10 "
                "to 14 (piston theory and the direct BEM alike, docs/FLUTTER.md 'Modes "
                "retained'); `flutter` reports the change from dropping the top two modes of the "
                "table (truncation_change) so the rule can be checked on any wing")
