"""Bad input to the BEM, its CLI and the thickness factor: clear errors naming the value."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from solver_core.aero.bem.mean_plane.model import MIN_MACH, MeanPlaneBemAeroModel, MeanPlaneBemInputError
from solver_core.aero.bem.common.planform import BemMeshError
from solver_core.aero.coefficients import CoefficientInputError, oscillatory_coefficients
from solver_core.cli import main
from solver_core.errors import InputError
from test_bem_steady import make_wing  # noqa: E402 (test dir is on sys.path)

WING = "config/wings/ha145_aluminium.yaml"


@pytest.fixture(scope="module")
def model():
    wing = make_wing(1.0, 1.0, 1.0, n_chord=4, n_span=4)
    return wing, MeanPlaneBemAeroModel(wing, thickness=False)


def _call(model, mach=2.0, k=0.1, b=0.5):
    n = model.points.shape[0]
    return model.force_per_dynamic_pressure(mach, k, b, np.zeros(n), -np.ones(n))


@pytest.mark.parametrize("mach, match", [(0.8, "mach = 0.8: the supersonic BEM needs M > 1"),
                                         (1.0, "mach = 1.0: the supersonic"),
                                         (1.02, f"mach = 1.02: too close to 1.*>= {MIN_MACH}"),
                                         (float("nan"), "mach = nan"),
                                         (float("inf"), "mach = inf")])
def test_bad_mach(model, mach, match):
    with pytest.raises(MeanPlaneBemInputError, match=match):
        _call(model[1], mach=mach)


@pytest.mark.parametrize("k, match", [(-0.1, "reduced_frequency = -0.1: must be >= 0"),
                                      (float("nan"), "reduced_frequency = nan"),
                                      (float("inf"), "reduced_frequency = inf")])
def test_bad_reduced_frequency(model, k, match):
    with pytest.raises(MeanPlaneBemInputError, match=match):
        _call(model[1], k=k)


def test_bad_semichord_and_motion_shapes(model):
    with pytest.raises(MeanPlaneBemInputError, match="semichord_ref = 0"):
        _call(model[1], b=0.0)
    m = model[1]
    with pytest.raises(MeanPlaneBemInputError, match="shapes"):
        m.force_per_dynamic_pressure(2.0, 0.1, 0.5, np.zeros(3), np.zeros(3))
    n = m.points.shape[0]
    with pytest.raises(MeanPlaneBemInputError, match="non-finite"):
        m.force_per_dynamic_pressure(2.0, 0.1, 0.5, np.full(n, np.nan), np.zeros(n))


def test_bad_options():
    wing = make_wing(1.0, 1.0, 1.0)
    with pytest.raises(MeanPlaneBemInputError, match="kernel = 'linear'"):
        MeanPlaneBemAeroModel(wing, kernel="linear")
    with pytest.raises(BemMeshError, match="n_chord = 0"):
        MeanPlaneBemAeroModel(wing, n_chord=0)
    with pytest.raises(BemMeshError, match="clustering = 'tanh'"):
        MeanPlaneBemAeroModel(wing, clustering="tanh")
    with pytest.raises(CoefficientInputError, match="motion = 'roll'"):
        oscillatory_coefficients(MeanPlaneBemAeroModel(wing, n_chord=2, n_span=2), wing, 2.0, 0.1, "roll")


def test_thickness_correction_refused_for_subsonic_leading_edge():
    """45° delta at M = 1.3: M cos Λ = 0.92, the eq. 23 bracket has no meaning."""
    wing = make_wing(1.0, 0.0, 1.0, 45.0, n_chord=4, n_span=4)
    model = MeanPlaneBemAeroModel(wing, thickness=True)
    with pytest.raises(InputError, match="0.9192"):
        _call(model, mach=1.3)


def test_every_error_is_an_input_error():
    for cls in (MeanPlaneBemInputError, BemMeshError, CoefficientInputError):
        assert issubclass(cls, InputError)


@pytest.mark.parametrize("argv, match", [
    (["steady", WING, "--mach", "0.9"], "mach = 0.9"),
    (["steady", WING, "--mach", "1.01"], "too close to 1"),
    (["aero", WING, "--mach", "1.3", "--k", "-0.2", "--motion", "pitch"],
     "reduced_frequency = -0.2"),
])
def test_cli_errors_are_one_line(argv, match, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert match in err


@pytest.mark.parametrize("argv, text", [
    (["aero", WING, "--mach", "1.3", "--k", "nan", "--motion", "plunge"], "--k: 'nan'"),
    (["aero", WING, "--mach", "1.3", "--k", "0.1", "--motion", "pitch", "--pivot", "inf"],
     "--pivot: 'inf'"),
])
def test_cli_non_numbers_are_refused_by_the_parser_with_their_text(argv, text, capsys):
    """nan and inf are no numbers a user means: the option's parser refuses them (argparse's
    usage line and one error line, exit status 2), quoting the text typed."""
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and text in err.splitlines()[-1]


def test_cli_contract_fields(capsys):
    assert main(["steady", WING, "--mach", "1.3", "--n-chord", "6", "--n-span", "6",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("CL_alpha", "CM_alpha", "CD_thickness"):
        assert isinstance(out[key], float) and math.isfinite(out[key])
    assert main(["aero", WING, "--mach", "1.3", "--k", "0.2", "--motion", "pitch", "--pivot",
                 "0.5", "--n-chord", "6", "--n-span", "6", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["CL"]) == 2 and len(out["CM"]) == 2
    assert out["sections"] and set(out["sections"][0]) == {"eta", "cl", "cm"}
    assert main(["aero", WING, "--mach", "3.0", "--k", "0.2", "--motion", "plunge",
                 "--method", "piston", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["method"] == "piston"


def test_subsonic_trailing_edge_is_refused():
    """A trailing edge swept behind the Mach line (here 60° at M = 1.5) would feel its wake."""
    wing = make_wing(1.0, 1.0, 1.0, 60.0, n_chord=4, n_span=4)
    with pytest.raises(MeanPlaneBemInputError, match="subsonic trailing edge"):
        _call(MeanPlaneBemAeroModel(wing, thickness=False), mach=1.5)
