"""Unit conversion factors to SI, used only at the edges (file readers and writers).

Each constant is the SI value of one of the named unit, e.g. ``INCH = 0.0254`` (m).
"""

__all__ = [
    "INCH", "FOOT", "MILLIMETRE", "LBF", "PSI", "LBF_S2_PER_IN4", "SLUG_PER_FT3",
    "LB_PER_IN3", "STANDARD_GRAVITY", "LENGTH_UNITS", "length_factor",
]

STANDARD_GRAVITY = 9.80665          # m/s², exact by definition
INCH = 0.0254                       # m, exact
FOOT = 12.0 * INCH                  # m
MILLIMETRE = 1.0e-3                 # m
LBF = 4.4482216152605               # N (avoirdupois pound × standard gravity)
PSI = LBF / INCH**2                 # Pa = 6894.757...
LBF_S2_PER_IN4 = LBF / INCH**4      # kg/m³ = 1.0688e7, mass density in lbf-in-s decks
SLUG_PER_FT3 = (LBF / FOOT) / FOOT**3   # kg/m³ = 515.379 (1 slug = 1 lbf·s²/ft)
LB_PER_IN3 = 0.45359237 / INCH**3   # kg/m³ of one pound-mass per cubic inch

#: Length units a wing file may declare, with their size in metres.
LENGTH_UNITS = {"m": 1.0, "mm": MILLIMETRE, "in": INCH, "ft": FOOT}


def length_factor(unit: str) -> float:
    """Metres per ``unit`` (one of :data:`LENGTH_UNITS`); KeyError for an unknown unit."""
    return LENGTH_UNITS[unit]
