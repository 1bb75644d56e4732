"""Building Q tables: piston-theory tables on analytic plate modes against the closed
form (see test_generalized_forces), the exact Q0 + ik·Q1 structure of piston theory,
a round trip through solver_core.tables, the CLI, and bad input."""
import math

import numpy as np
import pytest

from solver_core.validation.exact.piston_sine_modes import piston_q_sine_modes, sin_modes
from solver_core.aero.piston import PistonAeroModel, piston_Q0_Q1, structured_quads
from solver_core.coupling.shape_transfer import modes_at_points
from solver_core.coupling.table_builder import build_qtable
from solver_core.errors import InputError
from solver_core.wing import load_wing_dict

A, B = 0.5, 0.4          # m: chord (x) and span (y) of the rectangular plate
MODES = [(1, 1), (2, 1), (3, 1), (1, 2)]


def flat_plate_wing(n_chord=40, n_span=32):
    return load_wing_dict({
        "name": "flat_plate", "units": {"length": "m", "stress": "Pa", "density": "kg/m^3"},
        "planform": {"root_chord": A, "tip_chord": A, "semispan": B,
                     "leading_edge_sweep_deg": 0.0},
        "thickness": {"kind": "plate", "max_thickness": 0.002},
        "material": {"youngs_modulus": 7.0e10, "poisson_ratio": 0.3, "density": 2700.0},
        "structural_mesh": {"n_chord": 8, "n_span": 8},
        "aero_mesh": {"n_chord": n_chord, "n_span": n_span},
    })


def sin_modal_model(n_x=16, n_y=12):
    """A ModalModel whose nodal data are simply supported plate modes on [0,A]×[0,B]."""
    from solver_core.structure.modal import ModalModel

    x, y = np.meshgrid(np.linspace(0, A, n_x + 1), np.linspace(0, B, n_y + 1), indexing="ij")
    xy = np.column_stack([x.ravel(), y.ravel()])
    w, s = sin_modes(xy, MODES, A, B)
    nm = len(MODES)
    freqs = np.array([10.0, 25.0, 50.0, 40.0])
    return ModalModel(frequencies_hz=freqs, modal_mass=np.eye(nm) * 0.1,
                      modal_stiffness=np.diag(0.1 * (2 * np.pi * freqs) ** 2),
                      node_xyz=np.column_stack([xy, np.zeros(len(xy))]), displacement=w,
                      slope_x=s, slope_y=np.zeros_like(s), elements=structured_quads(n_x, n_y),
                      source="analytic sin modes")


def closed_form(mach, k, b_ref):
    """Q_ij of first-order piston theory on the sin modes (solver_core/validation/exact/piston_sine_modes)."""
    return piston_q_sine_modes(mach, k, b_ref, MODES, A, B)


def test_piston_table_against_closed_form():
    wing = flat_plate_wing()
    machs, ks = [1.5, 2.0, 3.0], [0.0, 0.2, 0.6]
    calls = []
    table = build_qtable(wing, sin_modal_model(), machs, ks, method="piston", thickness=False,
                         progress=lambda *a: calls.append(a))
    assert table.Q.shape == (3, 3, 4, 4)
    assert table.semichord_ref == pytest.approx(A / 2)
    assert table.method == "piston" and table.thickness is False
    assert table.wing_hash == wing.content_hash
    assert [c[:2] for c in calls] == [(i, 9) for i in range(1, 10)]
    worst = 0.0
    for i, m in enumerate(machs):
        for j, k in enumerate(ks):
            ref = closed_form(m, k, A / 2)
            worst = max(worst, np.abs(table.Q[i, j] - ref).max() / np.abs(ref).max())
    print(f"piston table vs closed form: worst max-norm error {worst:.2e}")
    assert worst < 0.02
    np.testing.assert_allclose(table.natural_frequencies_hz, [10.0, 25.0, 50.0, 40.0])


def test_piston_table_is_exactly_q0_plus_ik_q1():
    wing = flat_plate_wing(12, 10)
    modal = sin_modal_model()
    ks = [0.0, 0.1, 0.5, 1.3]
    table = build_qtable(wing, modal, [2.5], ks, method="piston", thickness=True,
                         aero_options={"order": 3, "van_dyke": True})
    model = PistonAeroModel(wing, thickness=True, order=3, van_dyke=True)
    modes = modes_at_points(modal, model.points)
    q0, q1 = piston_Q0_Q1(model, 2.5, A / 2, modes.deflection, modes.slope_x)
    for j, k in enumerate(ks):
        np.testing.assert_allclose(table.Q[0, j], q0 + 1j * k * q1, rtol=1e-12, atol=1e-14)
    from solver_core.coupling.table_builder import piston_modal_Q0_Q1
    m0, m1 = piston_modal_Q0_Q1(wing, modal, 2.5, order=3, van_dyke=True)
    np.testing.assert_allclose(m0, q0, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(m1, q1, rtol=1e-12, atol=1e-14)
    # and linear in k, whatever the split says: second differences vanish
    dq = (table.Q[0, 2] - table.Q[0, 1]) / 0.4 - (table.Q[0, 1] - table.Q[0, 0]) / 0.1
    assert np.abs(dq).max() < 1e-12 * np.abs(table.Q).max()


def test_table_round_trip_through_the_tables_package(tmp_path):
    from solver_core.tables import load_table, save_table

    wing = flat_plate_wing(8, 6)
    table = build_qtable(wing, sin_modal_model(), [2.0, 2.5], [0.0, 0.3], method="piston",
                         n_modes=3)
    path = save_table(table, tmp_path / "plate.npz")
    back = load_table(path, expected_wing_hash=wing.content_hash)
    assert back.Q.shape == (2, 2, 3, 3)
    np.testing.assert_array_equal(back.Q, table.Q)
    assert back.metadata["transfer"] == "spline"


@pytest.mark.parametrize("kwargs,match", [
    (dict(machs=[0.8, 2.0]), r"mach\[0\] = 0.8"),
    (dict(machs=[2.0, 1.5]), r"mach\[1\] = 1.5 after 2.0"),
    (dict(ks=[0.1]), "reduced_frequency has 1 value"),
    (dict(ks=[0.0, float("nan")]), r"reduced_frequency\[1\] = nan"),
    (dict(method="vlm"), "method = 'vlm'"),
    (dict(n_modes=7), "n_modes = 7"),
    (dict(transfer="nearest"), "transfer = 'nearest'"),
])
def test_bad_build_input(kwargs, match):
    args = dict(machs=[2.0], ks=[0.0, 0.1], method="piston") | kwargs
    with pytest.raises(InputError, match=match):
        build_qtable(flat_plate_wing(4, 4), sin_modal_model(4, 4), args.pop("machs"),
                     args.pop("ks"), **args)


def test_cli_writes_a_table_load_table_accepts(tmp_path, capsys):
    """End to end on a bundled wing: plate model, modes, spline, piston theory."""
    from pathlib import Path

    from solver_core import cli
    from solver_core.tables import load_table
    from solver_core.wing import load_wing

    wing_file = Path(__file__).parents[1] / "config" / "wings" / "ha145_aluminium.yaml"
    out = tmp_path / "ha145.npz"
    status = cli.main(["qtable", str(wing_file), "--mach", "2", "3", "--k", "0", "0.2", "0.5",
                       "--method", "piston", "--modes", "3", "-o", str(out)])
    assert status == 0
    assert "qtable: wrote" in capsys.readouterr().err
    table = load_table(out, expected_wing_hash=load_wing(wing_file).content_hash)
    assert table.Q.shape == (2, 3, 3, 3) and table.method == "piston" and table.thickness
    # first bending mode in plunge-like motion: aerodynamic damping, Im Q_11 < 0 at k > 0
    assert table.Q[0, 1, 0, 0].imag < 0


def test_cli_bad_input_is_one_line_status_2(tmp_path, capsys):
    from pathlib import Path

    from solver_core import cli

    wing_file = Path(__file__).parents[1] / "config" / "wings" / "ha145_aluminium.yaml"
    status = cli.main(["qtable", str(wing_file), "--mach", "0.9", "--k", "0", "0.2",
                       "--method", "piston", "--modes", "2", "-o", str(tmp_path / "t.npz"),
                       "--quiet"])
    err = capsys.readouterr().err
    assert status == 2 and "mach[0] = 0.9" in err and "Traceback" not in err
    assert not (tmp_path / "t.npz").exists()


def test_spline_and_shape_function_transfer_agree_on_the_swept_wing_modes():
    """Real plate modes (15° wing, 16 × 24 shell elements, 4 modes) to the wing file's aero grid (18 × 24):
    the deflections of the two routes agree to 1.5 % of each mode's peak, and the piston
    Q tables to 2.5 % (max norm); the slopes differ most at the leading and trailing edges,
    where the spline, fed only with w, has its boundary layer."""
    from pathlib import Path

    from solver_core.structure import build_plate_model, solve_modes
    from solver_core.wing import load_wing

    wing = load_wing(Path(__file__).parents[1] / "config" / "wings" / "ha145_aluminium.yaml")
    modal = solve_modes(build_plate_model(wing), 4)
    model = PistonAeroModel(wing, order=3)
    by_spline = modes_at_points(modal, model.points, transfer="spline")
    by_shape = modes_at_points(modal, model.points, transfer="direct")
    peak = np.abs(by_shape.deflection).max(axis=0)
    w_diff = (np.abs(by_spline.deflection - by_shape.deflection).max(axis=0) / peak).max()
    tables = [build_qtable(wing, modal, [1.3, 2.0], [0.0, 0.3], method="piston",
                           aero_model=model, transfer=t) for t in ("spline", "direct")]
    q_diff = np.abs(tables[0].Q - tables[1].Q).max() / np.abs(tables[1].Q).max()
    print(f"swept wing modes: spline vs shape functions w {w_diff:.2e}, Q {q_diff:.2e}")
    assert w_diff < 0.015
    assert q_diff < 0.025


def rigid_modal_model(chord, semispan, pivot):
    """Plunge (w = 1 m) and pitch (w = −(x − pivot), 1 rad nose up) as 'modes' on a grid."""
    from solver_core.structure.modal import ModalModel

    n_x, n_y = 6, 6
    x, y = np.meshgrid(np.linspace(0, chord, n_x + 1), np.linspace(0, semispan, n_y + 1),
                       indexing="ij")
    xy = np.column_stack([x.ravel(), y.ravel()])
    w = np.column_stack([np.ones(len(xy)), -(xy[:, 0] - pivot)])
    s = np.column_stack([np.zeros(len(xy)), -np.ones(len(xy))])
    return ModalModel(frequencies_hz=np.array([5.0, 10.0]), modal_mass=np.eye(2),
                      modal_stiffness=np.diag([(2 * np.pi * 5) ** 2, (2 * np.pi * 10) ** 2]),
                      node_xyz=np.column_stack([xy, np.zeros(len(xy))]), displacement=w,
                      slope_x=s, slope_y=np.zeros_like(s), elements=structured_quads(n_x, n_y),
                      source="rigid plunge and pitch")


def rectangular_wing(chord, semispan, n_chord, n_span):
    return load_wing_dict({
        "name": "rectangle", "units": {"length": "m", "stress": "Pa", "density": "kg/m^3"},
        "planform": {"root_chord": chord, "tip_chord": chord, "semispan": semispan,
                     "leading_edge_sweep_deg": 0.0},
        "thickness": {"kind": "plate", "max_thickness": 0.002},
        "material": {"youngs_modulus": 7.0e10, "poisson_ratio": 0.3, "density": 2700.0},
        "structural_mesh": {"n_chord": 4, "n_span": 4},
        "aero_mesh": {"n_chord": n_chord, "n_span": n_span},
    })


@pytest.mark.parametrize("method", ["piston", "bem"])
def test_rigid_pitch_lift_through_the_builder(method):
    """Q[plunge, pitch] at k = 0 is the lift per q of 1 rad of pitch: with piston theory
    (4/M)·S exactly; with the BEM the rectangular-wing linear theory
    C_Lα = (4/β)(1 − 1/(2βA)), A = 2s/c the full-span aspect ratio (βA ≥ 1), times S.
    Both rigid modes are linear, which the spline reproduces exactly."""
    chord, semispan, mach = 1.0, 1.0, 2.0
    wing = rectangular_wing(chord, semispan, 16, 16)
    table = build_qtable(wing, rigid_modal_model(chord, semispan, 0.5 * chord), [mach],
                         [0.0, 0.1], method=method, thickness=False)
    area, beta = chord * semispan, math.sqrt(mach**2 - 1)
    if method == "piston":
        expected, tol = (4 / mach) * area, 1e-10
    else:
        expected, tol = (4 / beta) * (1 - 1 / (2 * beta * 2 * semispan / chord)) * area, 0.015
    lift = table.Q[0, 0, 0, 1].real
    print(f"{method}: pitch lift/q {lift:.5f} m² vs closed form {expected:.5f} "
          f"({lift / expected - 1:+.2%})")
    assert lift == pytest.approx(expected, rel=tol)


def test_progress_display_lines_and_terminal_updates():
    import io

    from solver_core.cli.commands.qtable import _ProgressDisplay

    log = io.StringIO()
    show = _ProgressDisplay(log)
    for done in range(1, 21):
        show(done, 20, 2.0, 0.1 * done, elapsed=3.0 * done)
    lines = log.getvalue().splitlines()
    assert len(lines) == 10 and lines[-1].startswith("qtable: 20/20")

    class Tty(io.StringIO):
        def isatty(self):
            return True

    tty = Tty()
    show = _ProgressDisplay(tty)
    for done in (1, 2):
        show(done, 2, 2.0, 0.0, elapsed=0.1)
    assert tty.getvalue().count("\r") == 2 and tty.getvalue().endswith("\n")


def test_direct_bem_formulation_through_the_builder():
    """``aero_options={"formulation": "direct"}`` builds the table on the paper's
    closed-surface direct BEM: the rigid-pitch lift of a 5 %-thick double-wedge rectangle
    at M = 2 against linear theory C_Lα = (4/β)(1 − 1/(2βA))·S (thickness changes lift
    only at second order). The table records the formulation it came from; "direct" is
    also what a build without options uses (the paper's method is the product)."""
    chord, semispan, mach = 1.0, 1.0, 2.0
    wing = load_wing_dict({
        "name": "thick rectangle", "units": "SI",
        "planform": {"root_chord": chord, "tip_chord": chord, "semispan": semispan,
                     "leading_edge_sweep_deg": 0.0},
        "thickness": {"kind": "double_wedge", "thickness_ratio": 0.05},
        "material": {"youngs_modulus": 7.0e10, "poisson_ratio": 0.3, "density": 2700.0},
        "structural_mesh": {"n_chord": 4, "n_span": 4},
        "aero_mesh": {"n_chord": 12, "n_span": 12},
    })
    table = build_qtable(wing, rigid_modal_model(chord, semispan, 0.5 * chord), [mach],
                         [0.0, 0.1], method="bem", thickness=False,
                         aero_options={"formulation": "direct"})
    beta = math.sqrt(mach**2 - 1)
    expected = (4 / beta) * (1 - 1 / (2 * beta * 2 * semispan / chord)) * chord * semispan
    assert table.metadata["aero_options"] == {"formulation": "direct"}
    assert table.metadata["bem_formulation"] == "direct"
    assert table.Q[0, 0, 0, 1].real == pytest.approx(expected, rel=0.01)
    default = build_qtable(wing, rigid_modal_model(chord, semispan, 0.5 * chord), [mach],
                           [0.0, 0.1], method="bem", thickness=False)
    assert default.metadata["bem_formulation"] == "direct"
    assert default.Q[0, 0, 0, 1] == table.Q[0, 0, 0, 1]
    mean_plane = build_qtable(wing, rigid_modal_model(chord, semispan, 0.5 * chord), [mach],
                              [0.0, 0.1], method="bem", thickness=False,
                              aero_options={"formulation": "mean-plane"})
    assert mean_plane.metadata["bem_formulation"] == "mean-plane"
    with pytest.raises(InputError, match="formulation = 'planar'"):
        build_qtable(wing, rigid_modal_model(chord, semispan, 0.5 * chord), [mach], [0.0, 0.1],
                     aero_options={"formulation": "planar"})
