"""The flutter, vg, matched and import-nastran commands: contract fields, files, errors."""
import json
import re
from pathlib import Path

import numpy as np
import pytest
from reference_data import HA145B_OP4, require

from solver_core.cli import main
from solver_core import defaults
from solver_core.flutter import find_flutter
from solver_core.tables import QTable, save_table


def two_mode_table():
    """Pitch-plunge piston-theory section (as in test_flutter_typical_section.py)."""
    c, xe, xcg, m, b = 1.0, 0.55, 0.6, 30.0, 0.5
    i_ea = m * (0.25 * b * b + (xcg - xe) ** 2)
    M = np.array([[m, -m * (xcg - xe)], [-m * (xcg - xe), i_ea]])
    K = np.diag([m * (2 * np.pi * 5.0) ** 2, i_ea * (2 * np.pi * 8.0) ** 2])
    i1, i2 = c * c / 2 - xe * c, (c - xe) ** 3 / 3 + xe**3 / 3
    machs, ks = np.array([2.0, 3.0, 4.0]), np.linspace(0.0, 2.0, 9)
    Q = np.array([[-(4 / mm) * (np.array([[0, -c], [0, i1]]) + 1j * k / b * np.array([[c, -i1], [-i1, i2]]))
                   for k in ks] for mm in machs])
    return QTable(machs, ks, Q, M, K, np.zeros((2, 2)), b, np.array([5.0, 8.0]), "piston", False)


@pytest.fixture(scope="module")
def table_path(tmp_path_factory):
    return str(save_table(two_mode_table(), tmp_path_factory.mktemp("cli") / "section.npz"))


def test_flutter_json_contract(table_path, capsys):
    assert main(["flutter", table_path, "--mach", "3", "--density", "0.4", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    # the command's defaults are the monitor's (solver_core.defaults)
    ref = find_flutter(two_mode_table(), 3.0, 0.4, structural_damping=defaults.STRUCTURAL_DAMPING,
                       speed_range=(defaults.SPEED_MIN, defaults.SPEED_MAX))
    for key in ("flutter_speed", "flutter_frequency", "critical_mode", "reduced_frequency",
                "divergence_speed", "speed_range", "n_modes", "truncation_change"):
        assert key in out
    assert out["flutter_speed"] == pytest.approx(ref.flutter_speed, rel=1e-9)
    assert out["critical_mode"] == ref.critical_mode
    assert out["divergence_speed"] == pytest.approx(ref.divergence_speed, rel=1e-9)
    assert out["n_modes"] == 2 and out["truncation_change"] is None   # nothing to drop
    assert main(["flutter", table_path, "--mach", "3", "--density", "0.4", "--damping", "0",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["flutter_speed"] < ref.flutter_speed     # less damping, lower flutter speed
    assert out["critical_mode"] == 1
    assert main(["flutter", table_path, "--mach", "3", "--density", "0.4", "--method", "k",
                 "--damping", "0.02", "--json"]) == 0
    k_out = json.loads(capsys.readouterr().out)
    assert k_out["flutter_speed"] > out["flutter_speed"]


def test_flutter_none_in_range_is_null(table_path, capsys):
    assert main(["flutter", table_path, "--mach", "3", "--density", "0.4", "--speed-range", "20", "60",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["flutter_speed"] is None and out["speed_range"] == [20.0, 60.0]


@pytest.mark.parametrize("argv, match", [
    (["--mach", "3", "--density", "0"], "density = 0: must be a density from 1e-09 to 100 kg/m³"),
    # solver_core.defaults.DENSITY_LIMITS; 1.8e308 made the p-k matrices infinite (a
    # LinAlgError traceback in vg, found by the fuzz campaign)
    (["--mach", "3", "--density", "1.7976931348623155e+308"],
     "density = 1.7976931348623155e[+]308: must be a density from 1e-09 to 100 kg/m³"),
    (["--mach", "5", "--density", "0.4"], r"Mach = 5 is outside the Q table range \[2.0, 4.0\]"),
])
def test_flutter_bad_input_exits_2_with_one_line(table_path, capsys, argv, match):
    assert main(["flutter", table_path, *argv]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert re.search(match, err)


def test_flutter_not_a_table(tmp_path, capsys):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    assert main(["flutter", str(bad), "--mach", "3", "--density", "0.4"]) == 2
    assert "not a Q table" in capsys.readouterr().err


def test_vg_writes_plot_and_csv(table_path, tmp_path, capsys):
    png, csv = tmp_path / "vg.png", tmp_path / "vg.csv"
    assert main(["vg", table_path, "--mach", "3", "--density", "0.4", "--plot", str(png), "--csv", str(csv),
                 "--n-speeds", "25"]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    header = csv.read_text().splitlines()[0]
    assert header == "speed_m_s,g_mode0,f_hz_mode0,g_mode1,f_hz_mode1"
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert data.shape == (25, 5)


def test_matched_json(table_path, capsys):
    assert main(["matched", table_path, "--altitude", "30000", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert 2.0 < out["mach"] < 4.0
    assert out["flutter_speed"] == pytest.approx(out["mach"] * out["speed_of_sound"], rel=1e-9)


def test_import_nastran_then_flutter(tmp_path, capsys):
    OP4 = require(HA145B_OP4)
    out = tmp_path / "ha145b.npz"
    assert main(["import-nastran", str(OP4), "--k", "0.000001", "0.001", "0.05", "0.1", "0.2", "0.5", "1.0",
                 "--refc", "131.232", "-o", str(out)]) == 0
    capsys.readouterr()
    assert main(["flutter", str(out), "--mach", "0", "--density", "1.2256", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["flutter_speed"] is not None and res["critical_mode"] == 1


WING = Path(__file__).resolve().parents[1] / "config" / "wings" / "ha145_aluminium.yaml"


@pytest.mark.skipif(not WING.is_file(), reason="wing definition not present")
def test_flutter_from_a_wing_file_builds_the_table_first(capsys):
    """TABLE|WING.yaml: a piston-theory table is built at the one Mach, then solved; the answer
    equals the solution of the same table built explicitly."""
    from solver_core.cli.commands.flutter import DEFAULT_WING_K
    from solver_core.coupling.table_builder import build_qtable
    from solver_core.structure import build_plate_model, solve_modes
    from solver_core.wing import load_wing
    argv = ["flutter", str(WING), "--mach", "3.0", "--density", "0.2525", "--aero", "piston",
            "--modes", "3", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    wing = load_wing(WING)
    table = build_qtable(wing, solve_modes(build_plate_model(wing), 3), [3.0], list(DEFAULT_WING_K),
                         method="piston", n_modes=3)
    ref = find_flutter(table, 3.0, 0.2525, structural_damping=defaults.STRUCTURAL_DAMPING,
                       speed_range=(defaults.SPEED_MIN, defaults.SPEED_MAX))
    assert out["flutter_speed"] == pytest.approx(ref.flutter_speed, rel=1e-9)
    assert out["flutter_speed"] is not None


def _vg_speeds(argv, tmp_path, capsys):
    csv = tmp_path / "vg.csv"
    assert main(["vg", *argv, "--csv", str(csv)]) == 0
    capsys.readouterr()
    return np.loadtxt(csv, delimiter=",", skiprows=1)[:, 0]


def test_vg_default_speeds_come_from_the_table_and_the_axes_show_the_crossing(tmp_path, capsys):
    """HA145B: the default speeds run from b·ω_min/k_max to b·ω_max/k_max (the lowest and the
    highest in-vacuo mode at the table's highest k), the flutter crossing lies inside, and the
    damping axis is a band around zero, not the g ≈ −48 of a root whose frequency falls to 0."""
    OP4 = require(HA145B_OP4)
    npz = tmp_path / "ha145b.npz"
    assert main(["import-nastran", str(OP4), "--k", "0.000001", "0.001", "0.05", "0.1", "0.2", "0.5", "1.0",
                 "--refc", "131.232", "-o", str(npz)]) == 0
    from solver_core.tables import load_table
    table = load_table(npz)
    omega = 2 * np.pi * table.natural_frequencies_hz       # KHH, MHH diagonal: the in-vacuo modes
    b, k_max = table.semichord_ref, table.reduced_frequency.max()
    speeds = _vg_speeds([str(npz), "--mach", "0", "--density", "1.2256"], tmp_path, capsys)
    assert speeds[0] == pytest.approx(b * omega.min() / k_max, rel=1e-9)
    assert speeds[-1] == pytest.approx(b * omega.max() / k_max, rel=1e-9)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from solver_core.cli.commands.vg import draw_vg
    from solver_core.flutter.vg_diagram import DAMPING_BAND, vg_diagram
    diagram = vg_diagram(table, 0.0, 1.2256)
    fig = draw_vg(diagram, table.natural_frequencies_hz, 0.0, 1.2256)
    ax_g, ax_f = fig.axes[:2]
    (v_lo, v_hi), (g_lo, g_hi), (f_lo, f_hi) = ax_g.get_xlim(), ax_g.get_ylim(), ax_f.get_ylim()
    plt.close(fig)
    res = diagram.flutter
    assert res.converged and v_lo < res.flutter_speed < v_hi
    assert g_lo < 0 < g_hi and g_hi - g_lo <= 1.1 * (DAMPING_BAND[1] - DAMPING_BAND[0])
    assert f_lo <= res.flutter_frequency <= f_hi
    # the crossing root itself is drawn inside the axes on both sides of V_f
    step = diagram.speeds[1] - diagram.speeds[0]
    near = np.abs(diagram.speeds - res.flutter_speed) <= 2 * step
    g_root = diagram.damping[near, res.critical_mode]
    assert np.any(g_root < 0) and np.any(g_root > 0)
    assert np.all((g_lo < g_root) & (g_root < g_hi))


def test_vg_default_speeds_reach_past_a_flutter_point_above_the_table_span(table_path, tmp_path, capsys):
    """Two-mode piston section: b·ω_max/k_max (k_max = 2) is far below its flutter speed,
    211.07 m/s in closed form (test_flutter_typical_section.py), so the speeds run from
    b·ω_min/k_max to 1.2 × V_f."""
    import scipy.linalg
    from test_flutter_typical_section import closed_form_flutter
    table = two_mode_table()
    omega = np.sqrt(scipy.linalg.eigh(table.modal_stiffness, table.modal_mass, eigvals_only=True))
    k_max = table.reduced_frequency.max()
    assert table.semichord_ref * omega.max() / k_max < closed_form_flutter(3.0, 0.4)[0]
    # the closed form is undamped: g = 0 instead of the default structural damping
    speeds = _vg_speeds([table_path, "--mach", "3", "--density", "0.4", "--damping", "0"], tmp_path,
                        capsys)
    assert speeds[0] == pytest.approx(table.semichord_ref * omega.min() / k_max, rel=1e-9)
    assert speeds[-1] == pytest.approx(1.2 * closed_form_flutter(3.0, 0.4)[0], rel=1e-6)


def test_vg_damping_axis_is_clipped_to_its_band():
    """g down to −47 (HA145B's root 3 near 1900 m/s) and up to 0.02: the axis is the band's
    floor to the data's top, padded by 5 % of that span; all-neutral roots show the band."""
    from solver_core.flutter.vg_diagram import damping_limits
    lo, hi = damping_limits(np.array([[-47.0, 0.02], [np.nan, -0.01]]))
    span = 0.02 + 0.5
    assert (lo, hi) == (pytest.approx(-0.5 - 0.05 * span), pytest.approx(0.02 + 0.05 * span))
    assert damping_limits(np.zeros((4, 2))) == (pytest.approx(-0.5 - 0.04), pytest.approx(0.3 + 0.04))
