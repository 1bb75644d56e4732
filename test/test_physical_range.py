"""The one physical-range record that the wing file's and the Nastran deck's checks share."""
from __future__ import annotations

import math

import pytest

from solver_core.physical_range import PhysicalRange
from solver_core.structure import bdf_cards
from solver_core.wing import ranges


def test_closed_range_holds_both_ends_and_nothing_outside():
    rng = PhysicalRange(1e-3, 100.0, "m", "a wing from 1 mm to 100 m")
    assert rng.contains(1e-3) and rng.contains(100.0) and rng.contains(1.0)
    assert not rng.contains(math.nextafter(1e-3, 0.0))
    assert not rng.contains(math.nextafter(100.0, math.inf))
    assert not rng.contains(0.0)
    assert rng.text() == "[0.001, 100] m"


def test_open_high_range_excludes_its_upper_end():
    rng = PhysicalRange(1e-4, 0.5, "", "thickness ratio", open_high=True)
    assert rng.contains(math.nextafter(0.5, 0.0)) and not rng.contains(0.5)
    assert rng.text() == "[0.0001, 0.5)"


def test_zero_allowed_admits_zero_and_not_the_gap_below_low():
    rng = PhysicalRange(1e-6, 1.0, "m", "plate thickness", zero_allowed=True)
    assert rng.contains(0.0) and rng.contains(-0.0) and rng.contains(1e-6)
    assert not rng.contains(5e-7) and not rng.contains(-1e-7)
    assert rng.text() == "0 or [1e-06, 1] m"


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_values_are_never_inside(value):
    for rng in (PhysicalRange(-1e3, 1e3, "m", "x"),
                PhysicalRange(0.0, 1.0, "", "x", open_high=True, zero_allowed=True)):
        assert not rng.contains(value)


@pytest.mark.parametrize("low, high", [(1.0, 1.0), (2.0, 1.0), (math.nan, 1.0), (0.0, math.inf)])
def test_a_range_without_finite_low_below_high_is_refused(low, high):
    with pytest.raises(ValueError, match="need finite low < high"):
        PhysicalRange(low, high, "m", "bad")


def test_wing_and_deck_ranges_are_the_one_record():
    assert all(type(r) is PhysicalRange for r in ranges.RANGES.values())
    assert all(type(r) is PhysicalRange for r in bdf_cards.RANGES.values())
