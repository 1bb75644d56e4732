"""Property (issue 15): any mutation of a bundled wing file ends in a loaded wing whose values
are finite and inside the documented ranges (docs/WING_SCHEMA.md, "Ranges"), or in one
InputError line that starts with the file's name (and names the field when one is at
fault) — never another exception, a warning, or a wing with a value no wing has.

The ranges asserted are written out here from the schema document, not taken from the code.
"""
from __future__ import annotations

import math
import warnings
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from solver_core.errors import InputError
from solver_core.wing import load_wing

REPO = Path(__file__).resolve().parents[1]
WINGS = sorted((REPO / "config" / "wings").glob("*.yaml"))
TEXTS = [p.read_text() for p in WINGS]

# the documented ranges, SI (docs/WING_SCHEMA.md "Ranges")
LENGTH = (1e-3, 100.0)
SWEEP_DEG = (0.0, 80.0)
YOUNGS = (1e6, 1.5e12)
DENSITY = (10.0, 25000.0)

HOSTILE_VALUES = [
    "1:0", "020", "1_6", "0x10", "0b11", "16.0", "1e400", "-1e400", ".inf", "-.inf", ".nan",
    "1e-300", "1e300", "0", "-0", "-1", "1" + "0" * 400, "yes", "off", "~", "null", "", "[]",
    "{}", "[1, 2]", "{a: 1}", "&a [*a]", "*nope", "!!python/object:os.system", "!foo 1",
    "'5.5'", '"abc"', "2 in", "89.9999", "90", "80", "1e9", "5e-4", "2024-01-01", "|\n  x",
    "[[0.1, 0.2]]", "[[0.0625, 0.1250000001]]", "clamped", "cosine", "plate", "biconvex",
]
_numbers = st.one_of(st.integers(-10**6, 10**6).map(str),
                     st.floats(allow_nan=True, allow_infinity=True).map(repr),
                     st.builds(lambda m, e: f"{m}e{e}", st.integers(-99, 99),
                               st.integers(-400, 400)))
_values = st.one_of(st.sampled_from(HOSTILE_VALUES), _numbers,
                    st.text(alphabet=st.characters(codec="utf-8", exclude_categories=["Cs"]),
                            max_size=12))


def _value_lines(text: str) -> list[int]:
    return [i for i, line in enumerate(text.splitlines())
            if ":" in line and not line.lstrip().startswith("#")]


@st.composite
def mutated_wing(draw) -> str:
    text = draw(st.sampled_from(TEXTS))
    lines = text.splitlines()
    kind = draw(st.sampled_from(["value", "value", "value", "delete", "duplicate", "insert",
                                 "truncate"]))
    if kind == "value":
        i = draw(st.sampled_from(_value_lines(text)))
        key, _, rest = lines[i].partition(":")
        comment = ("  #" + rest.split("#", 1)[1]) if "#" in rest else ""
        lines[i] = f"{key}: {draw(_values)}{comment}"
    elif kind == "delete":
        del lines[draw(st.integers(0, len(lines) - 1))]
    elif kind == "duplicate":
        i = draw(st.integers(0, len(lines) - 1))
        lines.insert(i, lines[i])
    elif kind == "insert":
        at = draw(st.integers(0, len(text)))
        noise = draw(st.text(alphabet=":-[]{}&*!|>'\"#, \n\t0123456789.eE_x", max_size=6))
        return text[:at] + noise + text[at:]
    else:
        return text[:draw(st.integers(0, len(text)))]
    return "\n".join(lines) + "\n"


def _inside(value: float, bounds: tuple[float, float]) -> bool:
    return math.isfinite(value) and bounds[0] <= value <= bounds[1]


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz") / "wing.yaml"


@settings(max_examples=400, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(text=mutated_wing())
def test_a_mutated_wing_file_loads_in_range_or_is_refused_in_one_line(scratch, text):
    scratch.write_text(text, encoding="utf-8")
    with warnings.catch_warnings():
        warnings.simplefilter("error")           # no RuntimeWarning before (or instead of) it
        try:
            wing = load_wing(scratch)
        except InputError as exc:
            message = str(exc)
            assert "\n" not in message and message.startswith(f"{scratch}: "), message
            field = getattr(exc, "field", None)
            assert field is None or field in message, message
            return
    p, m = wing.planform, wing.material
    assert _inside(p.root_chord, LENGTH) and _inside(p.semispan, LENGTH)
    assert p.tip_chord == 0.0 or _inside(p.tip_chord, LENGTH)
    assert _inside(math.degrees(p.leading_edge_sweep), SWEEP_DEG)
    assert _inside(wing.reference_chord, LENGTH)
    assert _inside(m.youngs_modulus, YOUNGS) and _inside(m.density, DENSITY)
    assert -1.0 < m.poisson_ratio < 0.5
    t = wing.thickness
    assert math.isfinite(t.max_thickness) and 0.0 < t.max_thickness < 0.5 * p.root_chord
    assert all(math.isfinite(v) for v in t.parameters.values())
    assert 1 <= wing.structural_mesh.n_chord <= 1000 and 1 <= wing.structural_mesh.n_span <= 1000
    assert 1 <= wing.aero_mesh.n_chord <= 400 and 1 <= wing.aero_mesh.n_span <= 400
