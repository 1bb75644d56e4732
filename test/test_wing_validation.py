"""Every validation rule: one WingError naming the file, the field path and the value."""
import copy
import re

import pytest

from solver_core.errors import InputError
from solver_core.wing import WingError, load_wing, load_wing_dict

GOOD = {
    "name": "good",
    "units": {"length": "in", "stress": "psi", "density": "lb/in^3"},
    "planform": {"root_chord": 2.0, "tip_chord": 2.0, "semispan": 5.5,
                 "leading_edge_sweep_deg": 15.0},
    "thickness": {"kind": "plate", "max_thickness": 0.041, "leading_edge_bevel": 0.125,
                  "trailing_edge_bevel": 0.125},
    "material": {"youngs_modulus": 9.2e6, "poisson_ratio": 0.32, "density": 0.0975},
    "root_condition": "clamped",
    "structural_mesh": {"n_chord": 16, "n_span": 24},
    "aero_mesh": {"n_chord": 12, "n_span": 16, "clustering": "uniform"},
}


def edited(path, value):
    """GOOD with the field at dotted ``path`` set to ``value`` (``...`` deletes it)."""
    data = copy.deepcopy(GOOD)
    *parents, last = path.split(".")
    node = data
    for key in parents:
        node = node[key]
    if value is ...:
        del node[last]
    else:
        node[last] = value
    return data


def test_good_definition_loads():
    assert load_wing_dict(GOOD).name == "good"


def test_wing_error_is_an_input_error():
    assert issubclass(WingError, InputError) and issubclass(WingError, ValueError)


CASES = [
    # (field path, new value, expected message after "<dict>: ")
    ("name", ..., "name: required field is missing"),
    ("name", "  ", "name = '  ': must be a non-empty string"),
    ("name", 12, "name = 12: must be a non-empty string"),
    ("planfrom", {}, "planfrom: unknown field; did you mean 'planform'?"),
    ("units", ..., "units: required field is missing"),
    ("units", "imperial", "units = 'imperial': unknown unit system"),
    ("units.length", "furlong", "units.length = 'furlong': unknown unit; expected one of m, mm, in, ft"),
    ("units.length", ..., "units.length: required field is missing"),
    ("units.stress", "bar", "units.stress = 'bar': unknown unit"),
    ("units.density", "kg/l", "units.density = 'kg/l': unknown unit"),
    ("units.mass", "kg", "units.mass: unknown field"),
    ("planform", ..., "planform: required field is missing"),
    ("planform", [1, 2], "planform = [1, 2]: must be a mapping of fields"),
    ("planform.root_chord", 0, "planform.root_chord = 0: must be > 0"),
    ("planform.root_chord", -2.0, "planform.root_chord = -2: must be > 0"),
    ("planform.root_chord", "abc", "planform.root_chord = 'abc': must be a number"),
    ("planform.root_chord", "2 in", "planform.root_chord = '2 in': must be a number (units go in the units section)"),
    ("planform.root_chord", True, "planform.root_chord = True: must be a number"),
    ("planform.root_chord", float("nan"), "planform.root_chord = nan: must be finite"),
    ("planform.root_chord", ..., "planform.root_chord: required field is missing"),
    ("planform.tip_chord", -0.5, "planform.tip_chord = -0.5: must be >= 0"),
    ("planform.semispan", 0.0, "planform.semispan = 0: must be > 0"),
    ("planform.semispam", 5.5, "planform.semispam: unknown field; did you mean 'semispan'?"),
    ("planform.leading_edge_sweep_deg", 95, "planform.leading_edge_sweep_deg = 95: must be in [0, 80] deg"),
    ("planform.leading_edge_sweep_deg", 90.0, "planform.leading_edge_sweep_deg = 90: must be in [0, 80] deg"),
    ("planform.leading_edge_sweep_deg", -5, "planform.leading_edge_sweep_deg = -5: must be in [0, 80] deg"),
    ("thickness", ..., "thickness: required field is missing"),
    ("thickness.kind", ..., "thickness.kind: required field is missing"),
    ("thickness.kind", "wedge", "thickness.kind = 'wedge': must be one of plate, double_wedge, hexagonal, biconvex"),
    ("thickness.max_thickness", -0.001, "thickness.max_thickness = -0.001: must be > 0"),
    ("thickness.max_thickness", 0, "thickness.max_thickness = 0: must be > 0"),
    ("thickness.max_thickness", 3.0, "thickness.max_thickness = 3: max_thickness / planform.root_chord = 1.5: must be in [0.0001, 0.5)"),
    ("thickness.leading_edge_bevel", 1.2, "thickness.leading_edge_bevel = 1.2: must be in [0, 1)"),
    ("thickness.trailing_edge_bevel", 0.9, "thickness.trailing_edge_bevel = 0.9: leading_edge_bevel + trailing_edge_bevel must be <= 1"),
    ("thickness.leading_edge_bevel_width", 0.25, "thickness.leading_edge_bevel_width = 0.25: give leading_edge_bevel (chord fraction) or leading_edge_bevel_width (length), not both"),
    ("thickness.bevel_width_measured", "diagonal", "thickness.bevel_width_measured = 'diagonal': must be one of normal_to_edge, streamwise"),
    ("thickness.thickness_ratio", 0.05, "thickness.thickness_ratio: unknown field"),
    ("material", ..., "material: required field is missing"),
    ("material.youngs_modulus", -1.0, "material.youngs_modulus = -1: must be > 0"),
    ("material.youngs_modulus", "stiff", "material.youngs_modulus = 'stiff': must be a number"),
    ("material.poisson_ratio", 0.5, "material.poisson_ratio = 0.5: must be in (-1, 0.5)"),
    ("material.poisson_ratio", -1.0, "material.poisson_ratio = -1: must be in (-1, 0.5)"),
    ("material.poisson_ratio", ..., "material.poisson_ratio: give exactly one of poisson_ratio and shear_modulus"),
    ("material.shear_modulus", 3.5e6, "material.poisson_ratio = 0.32: give exactly one of poisson_ratio and shear_modulus"),
    ("material.density", 0.0, "material.density = 0: must be > 0"),
    ("material.density", ..., "material.density: required field is missing"),
    ("material.youngs_modulous", 1.0, "material.youngs_modulous: unknown field; did you mean 'youngs_modulus'?"),
    ("root_condition", "pinned", "root_condition = 'pinned': must be clamped or a mapping {kind: clamped_patches, patches: [[start, end], ...]}"),
    ("root_condition", "clamped_patches", "root_condition = 'clamped_patches': must be clamped or a mapping"),
    ("root_condition", {"kind": "pinned"}, "root_condition.kind = 'pinned': must be one of clamped, clamped_patches"),
    ("root_condition", {"patches": [[0.1, 0.2]]}, "root_condition.kind: required field is missing"),
    ("root_condition", {"kind": "clamped_patches"}, "root_condition.patches: required for kind: clamped_patches"),
    ("root_condition", {"kind": "clamped_patches", "patches": []}, "root_condition.patches = []: must list at least one [start, end] interval"),
    ("root_condition", {"kind": "clamped_patches", "patches": 0.1}, "root_condition.patches = 0.1: must be a list of [start, end] chord-fraction intervals"),
    ("root_condition", {"kind": "clamped_patches", "patches": [0.1, 0.2]}, "root_condition.patches[0] = 0.1: must be a pair [start, end] of chord fractions"),
    ("root_condition", {"kind": "clamped_patches", "patches": [[0.1, 0.2, 0.3]]}, "root_condition.patches[0] = [0.1, 0.2, 0.3]: must be a pair [start, end]"),
    ("root_condition", {"kind": "clamped_patches", "patches": [[0.1, "x"]]}, "root_condition.patches[0] = 'x': must be a number"),
    ("root_condition", {"kind": "clamped_patches", "patches": [[0.1, 1.2]]}, "root_condition.patches[0] = [0.1, 1.2]: both ends must be chord fractions in [0, 1]"),
    ("root_condition", {"kind": "clamped_patches", "patches": [[-0.1, 0.2]]}, "root_condition.patches[0] = [-0.1, 0.2]: both ends must be chord fractions in [0, 1]"),
    ("root_condition", {"kind": "clamped_patches", "patches": [[0.3, 0.3]]}, "root_condition.patches[0] = [0.3, 0.3]: empty interval: start must be < end"),
    ("root_condition", {"kind": "clamped_patches", "patches": [[0.4, 0.2]]}, "root_condition.patches[0] = [0.4, 0.2]: empty interval: start must be < end"),
    ("root_condition", {"kind": "clamped_patches", "patches": [[0.5, 0.9], [0.1, 0.6]]}, "root_condition.patches[1] = [0.1, 0.6]: overlaps or touches root_condition.patches[0] = [0.5, 0.9]"),
    ("root_condition", {"kind": "clamped_patches", "patches": [[0.1, 0.3], [0.3, 0.4]]}, "root_condition.patches[1] = [0.3, 0.4]: overlaps or touches root_condition.patches[0] = [0.1, 0.3]"),
    ("root_condition", {"kind": "clamped", "patches": [[0.1, 0.3]]}, "root_condition.patches = [[0.1, 0.3]]: only for kind: clamped_patches"),
    ("root_condition", {"kind": "clamped_patches", "patches": [[0.1, 0.3]], "width": 0.1}, "root_condition.width: unknown field"),
    ("root_condition", {"kind": "clamped_patches", "patches": [[0.01, 0.02], [0.03, 0.04], [0.05, 0.06], [0.07, 0.08], [0.09, 0.1], [0.11, 0.12], [0.13, 0.14], [0.15, 0.16]]},
     "structural_mesh.n_chord = 16: must be >= 19, the number of chord segments between the thickness kinks and root patch ends"),
    ("structural_mesh", ..., "structural_mesh: required field is missing"),
    ("structural_mesh.n_chord", 0, "structural_mesh.n_chord = 0: must be in [1, 1000]"),
    ("structural_mesh.n_chord", 2.5, "structural_mesh.n_chord = 2.5: must be an integer"),
    ("structural_mesh.n_span", True, "structural_mesh.n_span = True: must be an integer"),
    ("structural_mesh.n_span", 5000, "structural_mesh.n_span = 5000: must be in [1, 1000]"),
    ("aero_mesh.n_span", ..., "aero_mesh.n_span: required field is missing"),
    ("aero_mesh.clustering", "log", "aero_mesh.clustering = 'log': must be one of uniform, cosine"),
    ("aero_mesh.span_clustering", 3, "aero_mesh.span_clustering = 3: must be one of uniform, cosine"),
    ("reference_chord", -1.0, "reference_chord = -1: must be > 0"),
    ("reference_chord", "root", "reference_chord = 'root': must be a number"),
]


@pytest.mark.parametrize("path, value, message", CASES, ids=[f"{c[0]}={c[1]!r}" for c in CASES])
def test_bad_field(path, value, message):
    with pytest.raises(WingError, match="^" + re.escape("<dict>: " + message)) as info:
        load_wing_dict(edited(path, value))
    assert "\n" not in str(info.value)


def test_error_attributes_name_field_and_value():
    with pytest.raises(WingError) as info:
        load_wing_dict(edited("planform.leading_edge_sweep_deg", 95), source="wings/x.yaml")
    assert str(info.value).startswith("wings/x.yaml: planform.leading_edge_sweep_deg = 95: must "
                                      "be in [0, 80] deg")
    assert info.value.field == "planform.leading_edge_sweep_deg"
    assert info.value.value == 95
    assert info.value.source == "wings/x.yaml"


THICKNESS_CASES = [
    ({"kind": "plate"}, "thickness.max_thickness: required field is missing"),
    ({"kind": "plate", "max_thickness": 0.04, "leading_edge_bevel_width": -0.1},
     "thickness.leading_edge_bevel_width = -0.1: must be >= 0"),
    ({"kind": "plate", "max_thickness": 0.04, "leading_edge_bevel_width": 1.5,
      "trailing_edge_bevel_width": 1.0, "bevel_width_measured": "streamwise"},
     "thickness.trailing_edge_bevel_width = 1: the two bevels (streamwise, at the root) together"),
    ({"kind": "plate", "max_thickness": 0.04, "leading_edge_bevel": 0.6,
      "trailing_edge_bevel_width": 1.0, "bevel_width_measured": "streamwise"},
     "thickness.trailing_edge_bevel_width = 1: the two bevels (streamwise, at the root) together"),
    ({"kind": "biconvex"}, "thickness.thickness_ratio: give exactly one of thickness_ratio"),
    ({"kind": "biconvex", "thickness_ratio": 0.03, "max_thickness": 0.06},
     "thickness.thickness_ratio = 0.03: give exactly one of thickness_ratio"),
    ({"kind": "biconvex", "thickness_ratio": 0.6}, "thickness.thickness_ratio = 0.6: must be in [0.0001, 0.5)"),
    ({"kind": "biconvex", "thickness_ratio": -0.02}, "thickness.thickness_ratio = -0.02: must be > 0"),
    ({"kind": "biconvex", "max_thickness": -0.06}, "thickness.max_thickness = -0.06: must be > 0"),
    ({"kind": "double_wedge", "thickness_ratio": 0.03, "max_thickness_position": 1.0},
     "thickness.max_thickness_position = 1: must be in [0.01, 0.99]"),
    # docs/WING_SCHEMA.md "Ranges": a crest at 4.9e-324 chord overflowed the slope (fuzz find)
    ({"kind": "biconvex", "thickness_ratio": 0.03, "max_thickness_position": 1e-300},
     "thickness.max_thickness_position = 1e-300: must be in [0.01, 0.99]"),
    ({"kind": "hexagonal", "thickness_ratio": 0.03, "flat_start": 0.6, "flat_end": 0.4},
     "thickness.flat_end = 0.4: must be in [flat_start, 1)"),
    ({"kind": "hexagonal", "thickness_ratio": 0.03, "flat_start": 0.0, "flat_end": 0.4},
     "thickness.flat_start = 0: must be in (0, 1)"),
    ({"kind": "hexagonal", "thickness_ratio": 0.03, "flat_start": 0.2},
     "thickness.flat_end: required field is missing"),
    # the ramps are chord segments: 5e-324 rounded onto the edge and overflowed the slope
    ({"kind": "hexagonal", "thickness_ratio": 0.03, "flat_start": 5e-324, "flat_end": 0.4},
     "thickness.flat_start = 5e-324: must be at least 0.001 (the front ramp"),
    ({"kind": "hexagonal", "thickness_ratio": 0.03, "flat_start": 0.2, "flat_end": 0.9995},
     "thickness.flat_end = 0.9995: must be at most 1 - 0.001 (the rear ramp"),
    ({"kind": "biconvex", "thickness_ratio": 0.03, "flat_start": 0.2},
     "thickness.flat_start: unknown field"),
    ({"kind": "plate", "max_thickness": 0.04, "thickness_ratio": 0.02},
     "thickness.thickness_ratio: unknown field"),
]


@pytest.mark.parametrize("thickness, message", THICKNESS_CASES)
def test_bad_thickness(thickness, message):
    data = copy.deepcopy(GOOD)
    data["thickness"] = thickness
    with pytest.raises(WingError, match="^" + re.escape("<dict>: " + message)):
        load_wing_dict(data)


def test_shear_modulus_outside_poisson_range():
    data = edited("material.poisson_ratio", ...)
    data["material"]["shear_modulus"] = 2.0e6      # nu = 9.2/4 - 1 = 1.3
    with pytest.raises(WingError, match=re.escape(
            "material.shear_modulus = 2000000: gives poisson_ratio = E/(2G) - 1 = 1.3")):
        load_wing_dict(data)


def test_top_level_not_a_mapping():
    with pytest.raises(WingError, match=r"^<dict>: must be a mapping"):
        load_wing_dict([GOOD])


# --- files -------------------------------------------------------------------------------

def write(tmp_path, text, name="x.yaml", binary=False):
    path = tmp_path / name
    if binary:
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


def test_file_that_is_not_yaml(tmp_path):
    path = write(tmp_path, "name: [unclosed\nunits: in\n")
    with pytest.raises(WingError, match=re.escape(f"{path}: not valid YAML at line")):
        load_wing(path)


def test_tab_indented_file(tmp_path):
    path = write(tmp_path, "planform:\n\troot_chord: 2\n")
    with pytest.raises(WingError, match=re.escape(f"{path}: not valid YAML at line 2")):
        load_wing(path)


def test_empty_file(tmp_path):
    path = write(tmp_path, "")
    with pytest.raises(WingError, match=re.escape(f"{path}: the file is empty")):
        load_wing(path)
    comments_only = write(tmp_path, "# nothing here\n", name="c.yaml")
    with pytest.raises(WingError, match="the file is empty"):
        load_wing(comments_only)


def test_yaml_tag_refused_by_safe_load(tmp_path, monkeypatch):
    path = write(tmp_path, "name: !!python/object/apply:os.system ['echo pwned']\n")
    with pytest.raises(WingError, match=re.escape(f"{path}: line 1: YAML tag refused")):
        load_wing(path)


def test_scalar_file(tmp_path):
    path = write(tmp_path, "just a sentence\n")
    with pytest.raises(WingError, match=re.escape(f"{path}: must be a mapping")):
        load_wing(path)


def test_duplicate_key(tmp_path):
    path = write(tmp_path, "name: a\nplanform: {root_chord: 1}\nname: b\n")
    with pytest.raises(WingError, match=re.escape(f"{path}: line 3: field 'name' appears twice")):
        load_wing(path)


def test_missing_file(tmp_path):
    path = tmp_path / "nope.yaml"
    with pytest.raises(WingError, match=re.escape(f"wing file {str(path)!r}: not found")):
        load_wing(path)


def test_binary_file(tmp_path):
    path = write(tmp_path, b"\xff\xfe\x00garbage", binary=True)
    with pytest.raises(WingError, match=re.escape(f"{path}: not a UTF-8 text file")):
        load_wing(path)


def test_file_field_error_names_the_file(tmp_path):
    import yaml
    data = edited("thickness.max_thickness", -0.001)
    path = write(tmp_path, yaml.safe_dump(data), name="neg.yaml")
    with pytest.raises(WingError, match=re.escape(
            f"{path}: thickness.max_thickness = -0.001: must be > 0")):
        load_wing(path)


def test_recursive_alias_does_not_hang(tmp_path):
    path = write(tmp_path, "name: &a [*a]\n")
    with pytest.raises(WingError, match=re.escape(f"{path}: name = a list of 1 item: must be a non-empty string")):
        load_wing(path)


@pytest.mark.parametrize("section", ["structural_mesh", "aero_mesh"])
def test_mesh_too_coarse_for_the_chord_breaks(section):
    # bevels at 1/8 and 7/8 chord make three segments
    with pytest.raises(WingError, match=re.escape(
            f"<dict>: {section}.n_chord = 2: must be >= 3, the number of chord segments")):
        load_wing_dict(edited(f"{section}.n_chord", 2))


def test_schema_document_names_every_field():
    """docs/WING_SCHEMA.md documents each field the loader accepts."""
    import pathlib
    from solver_core.wing import loader
    doc = (pathlib.Path(__file__).resolve().parents[1] / "docs" / "WING_SCHEMA.md").read_text()
    fields = set(loader.TOP_FIELDS) | set(loader.PLANFORM_FIELDS) | {"kind"}
    fields |= {f for fs in loader.THICKNESS_FIELDS.values() for f in fs}
    fields |= {"youngs_modulus", "poisson_ratio", "shear_modulus", "density", "n_chord",
               "n_span", "clustering", "span_clustering", "length", "stress"}
    missing = sorted(f for f in fields if f"`{f}`" not in doc)
    assert missing == []
