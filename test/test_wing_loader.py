"""Loading: bundled files, unit conversion to SI, content hash."""
import copy
import math
import pathlib

import pytest

from solver_core.wing import WingDefinition, load_wing, load_wing_dict

CONFIG = pathlib.Path(__file__).resolve().parents[1] / "config" / "wings"
# Unit definitions written out here, independent of solver_core.units:
INCH = 0.0254                          # m, exact (1959 international inch)
LBF = 0.45359237 * 9.80665             # N, avoirdupois pound times standard gravity
PSI = LBF / INCH**2                    # Pa
LBF_S2_IN4 = LBF / INCH**4             # kg/m^3

SWEPT_IN = {
    "name": "swept",
    "units": {"length": "in", "stress": "psi", "density": "lbf-s^2/in^4"},
    "planform": {"root_chord": 2.0, "tip_chord": 1.5, "semispan": 5.0,
                 "leading_edge_sweep_deg": 15.0},
    "thickness": {"kind": "plate", "max_thickness": 0.04, "leading_edge_bevel_width": 0.25,
                  "bevel_width_measured": "streamwise", "trailing_edge_bevel": 0.125},
    "material": {"youngs_modulus": 1.0e7, "poisson_ratio": 0.33, "density": 2.5e-4},
    "root_condition": "clamped",
    "structural_mesh": {"n_chord": 8, "n_span": 10},
    "aero_mesh": {"n_chord": 6, "n_span": 8, "clustering": "cosine"},
    "reference_chord": 1.75,
}


def as_mm_and_si(data):
    """The same wing with lengths in mm and material in SI (converted by hand here)."""
    out = copy.deepcopy(data)
    out["units"] = {"length": "mm", "stress": "MPa", "density": "kg/m^3"}
    for key in ("root_chord", "tip_chord", "semispan"):
        out["planform"][key] = data["planform"][key] * 25.4
    out["thickness"]["max_thickness"] = 0.04 * 25.4
    out["thickness"]["leading_edge_bevel_width"] = 0.25 * 25.4
    out["material"]["youngs_modulus"] = 1.0e7 * PSI / 1e6
    out["material"]["density"] = 2.5e-4 * LBF_S2_IN4
    out["reference_chord"] = 1.75 * 25.4
    return out


def test_inches_convert_exactly_to_metres():
    wing = load_wing_dict(SWEPT_IN)
    assert isinstance(wing, WingDefinition)
    assert wing.planform.root_chord == pytest.approx(0.0508, rel=1e-15)
    assert wing.planform.semispan == pytest.approx(0.127, rel=1e-15)
    assert wing.thickness.max_thickness == pytest.approx(0.001016, rel=1e-15)
    assert wing.thickness.parameters["leading_edge_bevel_width"] == pytest.approx(0.00635)
    assert wing.reference_chord == pytest.approx(0.04445, rel=1e-15)
    assert wing.planform.leading_edge_sweep == pytest.approx(math.pi / 12)
    assert wing.material.youngs_modulus == pytest.approx(1.0e7 * 6894.757293168, rel=1e-12)
    assert wing.material.density == pytest.approx(2.5e-4 * LBF_S2_IN4, rel=1e-12)
    assert wing.aero_mesh.clustering == "cosine"
    assert wing.source_path == "<dict>"


def test_bundled_ha145_materials_are_the_decks():
    al = load_wing(CONFIG / "ha145_aluminium.yaml")
    mg = load_wing(CONFIG / "ha145_magnesium.yaml")
    # deck MAT1 values and PARAM WTMASS .0025901 (benchmarks README)
    assert al.material.youngs_modulus == pytest.approx(9.2418e6 * PSI, rel=1e-12)
    assert al.material.shear_modulus == pytest.approx(3.4993e6 * PSI, rel=1e-12)
    assert al.material.density == pytest.approx(0.097464 * 0.0025901 * LBF_S2_IN4, rel=1e-12)
    assert mg.material.youngs_modulus == pytest.approx(6.3604e6 * PSI, rel=1e-12)
    assert mg.material.poisson_ratio == pytest.approx(6.3604 / (2 * 2.5442) - 1, rel=1e-12)
    assert mg.material.density == pytest.approx(0.0626202 * 0.0025901 * LBF_S2_IN4, rel=1e-12)
    assert al.thickness.max_thickness == pytest.approx(0.041 * INCH, rel=1e-15)
    # root support: the deck's SPC1 grids 9 and 25 (1/8, 7/8 chord) as clamped patches
    # 1/8 +- 1/16 and 7/8 +- 1/16 (the rule in docs/WING_SCHEMA.md)
    for w in (al, mg):
        assert w.root_condition == "clamped_patches"
        assert w.root_patches == ((1 / 16, 3 / 16), (13 / 16, 15 / 16))
    assert al.reference_chord == al.planform.root_chord   # default: root chord
    assert al.source_path.endswith("ha145_aluminium.yaml")
    # same geometry, different material
    assert al.planform == mg.planform and al.thickness == mg.thickness
    assert al.content_hash != mg.content_hash


def test_weight_density_unit_is_mass_per_volume_over_g():
    data = copy.deepcopy(SWEPT_IN)
    data["units"]["density"] = "lbf/in^3"
    data["material"]["density"] = 0.1
    wing = load_wing_dict(data)
    # 0.1 lbf/in^3 weight density / g = 0.1 lb/in^3 of mass
    assert wing.material.density == pytest.approx(0.1 * 0.45359237 / INCH**3, rel=1e-12)


def test_shear_modulus_gives_poisson_ratio():
    data = copy.deepcopy(SWEPT_IN)
    del data["material"]["poisson_ratio"]
    data["material"]["shear_modulus"] = 4.0e6
    assert load_wing_dict(data).material.poisson_ratio == pytest.approx(0.25)


def test_yaml11_exponent_strings_are_numbers(tmp_path):
    path = tmp_path / "w.yaml"
    path.write_text((CONFIG / "ha145_aluminium.yaml").read_text()
                    .replace("youngs_modulus: 9.2418e6", "youngs_modulus: 92418e2"))
    assert load_wing(path).material.youngs_modulus == pytest.approx(9.2418e6 * PSI)


def test_content_hash_stable_under_key_order_and_units():
    reference = load_wing_dict(SWEPT_IN).content_hash
    reordered = {k: SWEPT_IN[k] for k in reversed(list(SWEPT_IN))}
    reordered["planform"] = dict(reversed(list(SWEPT_IN["planform"].items())))
    assert load_wing_dict(reordered).content_hash == reference
    assert load_wing_dict(as_mm_and_si(SWEPT_IN)).content_hash == reference
    renamed = copy.deepcopy(SWEPT_IN)
    renamed["name"] = "another label"
    assert load_wing_dict(renamed).content_hash == reference
    changed = copy.deepcopy(SWEPT_IN)
    changed["planform"]["semispan"] = 5.001
    assert load_wing_dict(changed).content_hash != reference
    remeshed = copy.deepcopy(SWEPT_IN)
    remeshed["aero_mesh"]["n_span"] = 9
    assert load_wing_dict(remeshed).content_hash != reference
    assert len(reference) == 64 and int(reference, 16) >= 0


def test_same_file_same_hash_from_disk(tmp_path):
    text = (CONFIG / "delta45_magnesium.yaml").read_text()
    a = tmp_path / "a.yaml"
    a.write_text(text)
    assert load_wing(a).content_hash == load_wing(CONFIG / "delta45_magnesium.yaml").content_hash


def test_defaults():
    data = copy.deepcopy(SWEPT_IN)
    del data["root_condition"], data["reference_chord"], data["aero_mesh"]["clustering"]
    wing = load_wing_dict(data)
    assert wing.root_condition == "clamped"
    assert wing.reference_chord == wing.planform.root_chord
    assert wing.aero_mesh.clustering == "uniform"
    assert wing.aero_mesh.span_clustering == "uniform"


def test_feet_and_metres_hash_alike():
    base = {
        "name": "ft", "units": {"length": "ft", "stress": "ksi", "density": "slug/ft^3"},
        "planform": {"root_chord": 1.5, "tip_chord": 0.75, "semispan": 2.25,
                     "leading_edge_sweep_deg": 45.0},
        "thickness": {"kind": "double_wedge", "max_thickness": 0.045},
        "material": {"youngs_modulus": 10000.0, "poisson_ratio": 0.3, "density": 5.0},
        "structural_mesh": {"n_chord": 8, "n_span": 8},
        "aero_mesh": {"n_chord": 8, "n_span": 8},
    }
    metres = copy.deepcopy(base)
    metres["units"] = "SI"
    metres["planform"].update(root_chord=0.4572, tip_chord=0.2286, semispan=0.6858)
    metres["thickness"] = {"kind": "double_wedge", "thickness_ratio": 0.03}   # 0.045 / 1.5
    metres["material"].update(youngs_modulus=1.0e7 * PSI,
                              density=5.0 * (LBF / 0.3048) / 0.3048**3)
    assert load_wing_dict(base).content_hash == load_wing_dict(metres).content_hash


def test_schema_document_example_is_the_bundled_wing():
    import re as _re

    from solver_core.strict_yaml import parse_yaml
    doc = (CONFIG.parents[1] / "docs" / "WING_SCHEMA.md").read_text()
    example = _re.search(r"```yaml\n(.*?)```", doc, _re.S).group(1)
    wing = load_wing_dict(parse_yaml(example, "WING_SCHEMA.md"), source="WING_SCHEMA.md")
    assert wing.content_hash == load_wing(CONFIG / "ha145_aluminium.yaml").content_hash


def test_definition_is_immutable_and_hashable():
    import dataclasses
    wing = load_wing(CONFIG / "ha145_magnesium.yaml")
    with pytest.raises(dataclasses.FrozenInstanceError):
        wing.reference_chord = 1.0
    with pytest.raises(TypeError):
        wing.thickness.parameters["leading_edge_bevel"] = 0.2
    assert hash(wing) == hash(load_wing(CONFIG / "ha145_magnesium.yaml"))


def test_direct_construction_type_checked():
    from solver_core.wing import WingError
    wing = load_wing(CONFIG / "ha145_magnesium.yaml")
    with pytest.raises(WingError, match=r"^planform = 'dict': must be a Planform"):
        dataclasses_replace(wing, planform={"root_chord": 1.0})


def dataclasses_replace(obj, **changes):
    import dataclasses
    return dataclasses.replace(obj, **changes)


def test_every_bundled_wing_loads_and_meshes():
    from solver_core.wing import planform_grid
    files = sorted(CONFIG.glob("*.yaml"))
    assert {f.stem for f in files} >= {"ha145_aluminium", "ha145_magnesium", "delta45_magnesium"}
    hashes = set()
    for path in files:
        wing = load_wing(path)
        assert wing.name == path.stem
        hashes.add(wing.content_hash)
        for mesh in (wing.structural_mesh, wing.aero_mesh):
            x, y = planform_grid(wing.planform, mesh.n_chord, mesh.n_span,
                                 chord_breaks=wing.chord_breaks_at)
            assert x.shape == (mesh.n_span + 1, mesh.n_chord + 1)
            assert wing.planform.contains(x, y).all()
            assert (wing.thickness_at(x, y) >= 0).all()
    assert len(hashes) == len(files)


def test_numpy_scalars_accepted_in_code_built_definitions():
    import numpy as np
    data = copy.deepcopy(SWEPT_IN)
    data["planform"]["semispan"] = np.float32(5.0)
    data["structural_mesh"]["n_chord"] = np.int64(8)
    wing = load_wing_dict(data)
    assert wing.structural_mesh.n_chord == 8 and type(wing.structural_mesh.n_chord) is int
    assert wing.content_hash == load_wing_dict(SWEPT_IN).content_hash


def test_bevel_normal_or_streamwise_same_wing(tmp_path):
    text = (CONFIG / "delta45_magnesium.yaml").read_text()
    streamwise = text.replace("leading_edge_bevel_width: 0.125",
                              f"leading_edge_bevel_width: {0.125 * math.sqrt(2.0)!r}") \
                     .replace("bevel_width_measured: normal_to_edge",
                              "bevel_width_measured: streamwise")
    assert streamwise != text
    path = tmp_path / "delta_streamwise.yaml"
    path.write_text(streamwise)
    assert load_wing(path).content_hash == load_wing(CONFIG / "delta45_magnesium.yaml").content_hash


PATCHES = {"kind": "clamped_patches", "patches": [[0.0625, 0.1875], [0.8125, 0.9375]]}


def test_content_hash_follows_the_root_support():
    clamped = load_wing_dict(SWEPT_IN)
    patched = copy.deepcopy(SWEPT_IN)
    patched["root_condition"] = PATCHES
    h_patched = load_wing_dict(patched).content_hash
    assert h_patched != clamped.content_hash
    wider = copy.deepcopy(patched)
    wider["root_condition"] = {"kind": "clamped_patches",
                               "patches": [[0.0625, 0.1875], [0.8125, 0.95]]}
    assert load_wing_dict(wider).content_hash not in (h_patched, clamped.content_hash)
    # the order in which patches are listed is not part of the wing
    swapped = copy.deepcopy(patched)
    swapped["root_condition"] = {"kind": "clamped_patches",
                                 "patches": [[0.8125, 0.9375], [0.0625, 0.1875]]}
    assert load_wing_dict(swapped).content_hash == h_patched
    # the mapping form of "clamped" is the same wing as the plain string
    spelled_out = copy.deepcopy(SWEPT_IN)
    spelled_out["root_condition"] = {"kind": "clamped"}
    assert load_wing_dict(spelled_out).content_hash == clamped.content_hash
    # the bundled HA145 file with the whole root clamped is another wing
    al = load_wing(CONFIG / "ha145_aluminium.yaml")
    assert dataclasses_replace(al, root_condition="clamped", root_patches=()).content_hash \
        != al.content_hash


def test_root_patches_read_as_sorted_si_fractions():
    data = copy.deepcopy(SWEPT_IN)
    data["root_condition"] = {"kind": "clamped_patches", "patches": [[8.125e-1, 0.9375], [0, 0.25]]}
    wing = load_wing_dict(data)
    assert wing.root_patches == ((0.0, 0.25), (0.8125, 0.9375))
    assert wing.root_support.clamped_intervals == ((0.0, 0.25), (0.8125, 0.9375))
    assert load_wing_dict(SWEPT_IN).root_support.clamped_intervals == ((0.0, 1.0),)


def test_direct_construction_checks_the_root_support():
    from solver_core.wing import WingError
    wing = load_wing(CONFIG / "delta45_magnesium.yaml")
    with pytest.raises(WingError, match=r"^root_condition.patches = \[\]: must list at least one"):
        dataclasses_replace(wing, root_condition="clamped_patches")
    with pytest.raises(WingError, match=r"^root_condition.patches = \[\[0.1, 0.2\]\]: only for kind: clamped_patches"):
        dataclasses_replace(wing, root_patches=((0.1, 0.2),))
    with pytest.raises(WingError, match=r"^root_condition.patches\[1\] = \[0.15, 0.3\]: overlaps"):
        dataclasses_replace(wing, root_condition="clamped_patches",
                            root_patches=((0.1, 0.2), (0.15, 0.3)))
