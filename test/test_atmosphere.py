"""Standard atmosphere against the tabulated U.S. Standard Atmosphere 1976 (NOAA/NASA/USAF,
Table I, geometric altitude)."""
import pytest

from solver_core.errors import InputError
from solver_core.flutter import standard_atmosphere

# altitude m: (T K, p Pa, ρ kg/m³, a m/s) as printed in the 1976 tables
TABLE_1976 = {
    0.0: (288.150, 101325.0, 1.2250, 340.29),
    5000.0: (255.676, 54048.0, 0.73643, 320.55),
    10000.0: (223.252, 26500.0, 0.41351, 299.53),
    20000.0: (216.650, 5529.3, 0.088910, 295.07),
    30000.0: (226.509, 1197.0, 0.018410, 301.71),
    40000.0: (250.350, 287.14, 0.0039957, 317.19),
}


@pytest.mark.parametrize("h", [0.0, 5000.0, 10000.0, 20000.0, 30000.0, 40000.0])
def test_against_the_1976_table(h):
    T, p, rho, a = standard_atmosphere(h)
    T_ref, p_ref, rho_ref, a_ref = TABLE_1976[h]
    assert T == pytest.approx(T_ref, abs=2e-3)
    assert p == pytest.approx(p_ref, rel=2e-4)
    assert rho == pytest.approx(rho_ref, rel=2e-4)
    assert a == pytest.approx(a_ref, abs=0.01)


def test_continuous_across_layer_boundaries():
    for h in (11019.1, 20063.1, 32161.9, 47350.1, 51412.5, 71802.0):
        below, above = standard_atmosphere(h - 1e-3), standard_atmosphere(h + 1e-3)
        for x, y in zip(below, above):
            assert x == pytest.approx(y, rel=1e-6)


@pytest.mark.parametrize("h", [-1000.0, 90000.0, float("nan")])
def test_outside_the_model_is_refused(h):
    with pytest.raises(InputError, match=r"altitude = .* m: the standard atmosphere model covers -610 to 86000 m"):
        standard_atmosphere(h)
