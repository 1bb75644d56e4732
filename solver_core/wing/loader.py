"""Load and validate a wing definition from YAML (schema: docs/WING_SCHEMA.md).

Parsing uses :mod:`solver_core.strict_yaml` (safe loading, YAML 1.2 core scalars, plain
decimal numbers only, bounded size and nesting); every problem becomes one
:class:`WingError` naming the file, the field path and the value as written, e.g.
``wings/x.yaml: planform.leading_edge_sweep_deg = 95: must be in [0, 80] deg (...)``.
Values are converted to SI here, at the edge, with the units the file declares.
"""
from __future__ import annotations

import math
import os
from typing import Any, Mapping

from solver_core import strict_yaml
from solver_core.input_file import InputFileError, read_input_text
from solver_core.wing.definition import (CLUSTERINGS, MAX_AERO_DIVISIONS, MAX_DIVISIONS,
                                         ROOT_CONDITIONS,
                                         AeroMeshDensity, Material, StructuralMeshDensity,
                                         WingDefinition)
from solver_core.wing.errors import WingError, field_message
from solver_core.wing.fields import Section
from solver_core.wing.planform import Planform
from solver_core.wing.ranges import MIN_CHORD_SEGMENT, RANGES
from solver_core.wing.root_support import RootSupport, validated_patches
from solver_core.wing.thickness import THICKNESS_PARAMETERS, ThicknessDistribution
from solver_core.wing.units import DENSITY_UNITS, LENGTH_UNITS, STRESS_UNITS, UNIT_SYSTEMS

__all__ = ["load_wing", "load_wing_dict", "parse_yaml"]

TOP_FIELDS = ("name", "units", "planform", "thickness", "material", "root_condition",
              "structural_mesh", "aero_mesh", "reference_chord")
BEVEL_MEASURES = ("normal_to_edge", "streamwise")


#: Largest wing file read (bytes): a wing file is a few kB (the bundled ones 1.2-2.6 kB);
#: anything near this is not a wing file, and parsing it costs seconds and memory.
MAX_FILE_BYTES = 1 << 20
#: Deepest nesting of collections in a wing file (it has 3: root_condition.patches[i]).
MAX_DEPTH = 8
#: Most YAML nodes in a wing file (a complete one has about 60).
MAX_NODES = 2000


def _file_error(source: str, reason: str) -> WingError:
    return WingError(f"{source}: {reason}", source=source)


def parse_yaml(text: str, source: str) -> Any:
    """The wing document in ``text``, read by :func:`solver_core.strict_yaml.parse_yaml`
    (plain decimal numbers that keep their text, bounded nesting and size); its errors
    become :class:`WingError`."""
    try:
        return strict_yaml.parse_yaml(text, source, max_depth=MAX_DEPTH, max_nodes=MAX_NODES)
    except strict_yaml.YamlInputError as exc:
        raise WingError(str(exc), source=source) from None


def load_wing(path: str | os.PathLike) -> WingDefinition:
    """Read, validate and convert to SI the wing definition in the YAML file ``path``.

    The file must be a regular file of at most :data:`MAX_FILE_BYTES`, UTF-8, YAML with
    plain decimal numbers (docs/WING_SCHEMA.md); every problem is one :class:`WingError`."""
    source = os.fspath(path)
    try:
        text = read_input_text(source, max_bytes=MAX_FILE_BYTES, what="wing file")
    except InputFileError as exc:
        raise WingError(str(exc), source=source) from None
    data = parse_yaml(text, source)
    if data is None:
        raise _file_error(source, "the file is empty; expected a wing definition mapping "
                                  f"with {', '.join(TOP_FIELDS)}")
    return load_wing_dict(data, source=source)


def load_wing_dict(mapping: Mapping[str, Any], source: str = "<dict>") -> WingDefinition:
    """Validate a wing definition given as a mapping (the parsed YAML) and convert it to SI."""
    try:
        return _load(mapping, source)
    except WingError as exc:
        if exc.source:
            raise
        # a record's own check (SI values) caught what the field checks above did not
        raise WingError(f"{source}: {exc}", source=source, field=exc.field,
                        value=exc.value) from None


def _load(mapping: Mapping[str, Any], source: str) -> WingDefinition:
    if not isinstance(mapping, Mapping):
        raise _file_error(source, f"must be a mapping of {', '.join(TOP_FIELDS)} "
                                  f"(got {type(mapping).__name__})")
    top = Section(mapping, "", source, TOP_FIELDS)
    name = top.text("name")
    length, stress, density = _units(top)
    planform = _planform(top.section("planform", PLANFORM_FIELDS), length)
    thickness = _thickness(top, planform, length)
    material = _material(top, stress, density)
    root, patches = _root_condition(top)
    smesh = top.section("structural_mesh", ("n_chord", "n_span"))
    structural = StructuralMeshDensity(smesh.integer("n_chord", 1, MAX_DIVISIONS),
                                       smesh.integer("n_span", 1, MAX_DIVISIONS))
    amesh = top.section("aero_mesh", ("n_chord", "n_span", "clustering", "span_clustering"))
    aero = AeroMeshDensity(amesh.integer("n_chord", 1, MAX_AERO_DIVISIONS),
                           amesh.integer("n_span", 1, MAX_AERO_DIVISIONS),
                           amesh.choice("clustering", CLUSTERINGS, default="uniform"),
                           amesh.choice("span_clustering", CLUSTERINGS, default="uniform"))
    kinks = set(thickness.chord_breaks(planform.root_chord))
    patch_ends = set(RootSupport(root, patches).patch_ends)
    _check_chord_segments(top.source, kinks, patch_ends)
    segments = len(kinks) + 1
    structural_segments = len(kinks | patch_ends) + 1
    smesh.check("n_chord", structural.n_chord >= structural_segments,
                f"must be >= {structural_segments}, the number of chord segments between "
                "the thickness kinks and root patch ends (chord breaks)")
    amesh.check("n_chord", aero.n_chord >= segments,
                f"must be >= {segments}, the number of chord segments between the "
                "thickness kinks (chord breaks)")
    if top.has("reference_chord"):
        ref = top.number("reference_chord")
        top.check("reference_chord", ref > 0.0, "must be > 0")
        top.in_range("reference_chord", ref * length, converted=length != 1.0)
        reference_chord = ref * length
    else:
        reference_chord = planform.root_chord
    return WingDefinition(name=name, planform=planform, thickness=thickness, material=material,
                          root_condition=root, structural_mesh=structural, aero_mesh=aero,
                          reference_chord=reference_chord, source_path=source,
                          root_patches=patches)


def _check_chord_segments(source: str, kinks: set, patch_ends: set) -> None:
    """Refuse chord breaks (thickness kinks, root patch ends, the edges) closer together
    than :data:`~solver_core.wing.ranges.MIN_CHORD_SEGMENT` of the chord: each segment gets
    at least one element column, so a narrower one is a sliver."""
    breaks = sorted({0.0, 1.0} | kinks | patch_ends)
    for a, b in zip(breaks[:-1], breaks[1:]):
        if b - a < MIN_CHORD_SEGMENT:
            field = "root_condition.patches" if {a, b} & (patch_ends - kinks) else "thickness"
            reason = (f"chord breaks at {a:.6g} and {b:.6g} (thickness kinks, root patch ends, "
                      f"the edges) are {b - a:.3g} of the chord apart: must be at least "
                      f"{MIN_CHORD_SEGMENT:g} (or coincide), or the elements between are slivers")
            raise WingError(field_message(source, field, None, reason, missing=True),
                            source=source, field=field)


def _root_condition(top: Section) -> tuple[str, tuple[tuple[float, float], ...]]:
    """(kind, clamped patches) from ``root_condition``: the string ``clamped`` or a mapping
    ``{kind: clamped | clamped_patches, patches: [[start, end], ...]}``."""
    value = top.raw("root_condition", "clamped")
    if isinstance(value, str):
        if value != "clamped":
            top.fail_value("root_condition", value,
                           "must be clamped or a mapping {kind: clamped_patches, patches: "
                           "[[start, end], ...]} (kinds: " + ", ".join(ROOT_CONDITIONS) + ")")
        return "clamped", ()
    sec = Section(value, "root_condition", top.source, ("kind", "patches"))
    kind = sec.choice("kind", ROOT_CONDITIONS)
    if kind == "clamped":
        if sec.has("patches"):
            sec.fail("patches", "only for kind: clamped_patches (kind clamped fixes the "
                                "whole root chord)")
        return kind, ()
    patches = sec.raw("patches", required_reason="required for kind: clamped_patches "
                                                 "(a list of [start, end] chord fractions)")
    try:
        return kind, validated_patches(patches)
    except WingError as exc:
        raise WingError(f"{top.source}: {exc}", source=top.source, field=exc.field,
                        value=exc.value) from None


def _units(top: Section) -> tuple[float, float, float]:
    """(m per length unit, Pa per stress unit, kg/m³ per density unit)."""
    value = top.raw("units", required_reason="required field is missing (e.g. units: "
                                             "{length: in, stress: psi, density: lb/in^3})")
    if isinstance(value, str):
        if value not in UNIT_SYSTEMS:
            top.fail_value("units", value, f"unknown unit system; give one of "
                           f"{', '.join(UNIT_SYSTEMS)} or a mapping of length, stress, density")
        value = UNIT_SYSTEMS[value]
    units = Section(value, "units", top.source, ("length", "stress", "density"))
    tables = (("length", LENGTH_UNITS), ("stress", STRESS_UNITS), ("density", DENSITY_UNITS))
    factors = []
    for key, table in tables:
        unit = units.raw(key)
        if not isinstance(unit, str) or unit not in table:
            units.fail_value(key, unit, f"unknown unit; expected one of {', '.join(table)}")
        factors.append(table[unit])
    return factors[0], factors[1], factors[2]


PLANFORM_FIELDS = ("root_chord", "tip_chord", "semispan", "leading_edge_sweep_deg")


def _planform(sec: Section, length: float) -> Planform:
    converted = length != 1.0
    root = sec.number("root_chord")
    sec.check("root_chord", root > 0.0, "must be > 0")
    sec.in_range("root_chord", root * length, converted=converted)
    tip = sec.number("tip_chord")
    sec.check("tip_chord", tip >= 0.0, "must be >= 0 (0 for a pointed delta tip)")
    sec.in_range("tip_chord", tip * length, converted=converted)
    if tip > 0.0:
        taper = RANGES["planform.taper_ratio"]
        sec.check("tip_chord", taper.contains(tip / root),
                  f"tip_chord / root_chord = {tip / root:.4g}: must be 0 (a pointed tip) or in "
                  f"{taper.text()} ({taper.why})")
    semispan = sec.number("semispan")
    sec.check("semispan", semispan > 0.0, "must be > 0")
    sec.in_range("semispan", semispan * length, converted=converted)
    slender = RANGES["planform.slenderness"]
    sec.check("semispan", slender.contains(semispan / root),
              f"semispan / root_chord = {semispan / root:.4g}: must be in {slender.text()} "
              f"({slender.why})")
    sweep = sec.number("leading_edge_sweep_deg")
    sec.in_range("leading_edge_sweep_deg", sweep)
    te_sweep = math.degrees(math.atan(math.tan(math.radians(sweep)) + (tip - root) / semispan))
    te_rule = RANGES["planform.trailing_edge_sweep_deg"]
    sec.check("tip_chord", te_rule.contains(te_sweep),
              f"gives a trailing-edge sweep of {te_sweep:.4g} deg (from the leading-edge sweep, "
              f"chords and semispan): must be in {te_rule.text()} ({te_rule.why})")
    return Planform(root * length, tip * length, semispan * length, math.radians(sweep))


def _thickness(top: Section, planform: Planform, length: float) -> ThicknessDistribution:
    value = top.raw("thickness")
    probe = Section(value, "thickness", top.source, ("kind",) + _ALL_THICKNESS_FIELDS)
    kind = probe.choice("kind", THICKNESS_PARAMETERS)
    sec = Section(value, "thickness", top.source, ("kind",) + THICKNESS_FIELDS[kind])
    root = planform.root_chord
    if kind == "plate":
        t_max = sec.number("max_thickness")
        sec.check("max_thickness", t_max > 0.0, "must be > 0")
        _thickness_ratio_in_range(sec, "max_thickness", t_max * length / root,
                                  "max_thickness / planform.root_chord")
        measure = sec.choice("bevel_width_measured", BEVEL_MEASURES, default="normal_to_edge")
        params = {}
        for edge, sweep in (("leading_edge", planform.leading_edge_sweep),
                            ("trailing_edge", planform.trailing_edge_sweep)):
            frac_key, width_key = f"{edge}_bevel", f"{edge}_bevel_width"
            if sec.has(frac_key) and sec.has(width_key):
                sec.fail(width_key, f"give {frac_key} (chord fraction) or {width_key} "
                                    "(length), not both")
            fraction = sec.number(frac_key, 0.0)
            sec.check(frac_key, 0.0 <= fraction < 1.0, "must be in [0, 1) (a chord fraction)")
            width = sec.number(width_key, 0.0)
            sec.check(width_key, width >= 0.0, "must be >= 0")
            streamwise = width * length
            if measure == "normal_to_edge":
                streamwise /= math.cos(sweep)
            # A bevel is a chord segment of its own: 5e-324 of the chord passed every other
            # check (its end rounds onto the edge) and its slope t / bevel overflowed.
            extent = fraction + streamwise / root
            sec.check(width_key if sec.has(width_key) else frac_key,
                      extent == 0.0 or extent >= MIN_CHORD_SEGMENT,
                      f"the {edge.replace('_', ' ')} bevel is {extent:.3g} of the root chord: "
                      f"must be 0 (no bevel) or at least {MIN_CHORD_SEGMENT:g}, or the "
                      "elements on it are slivers")
            params[frac_key], params[width_key] = fraction, streamwise
        if params["leading_edge_bevel"] + params["trailing_edge_bevel"] > 1.0:
            sec.fail("trailing_edge_bevel", "leading_edge_bevel + trailing_edge_bevel must "
                                            "be <= 1")
        at_root = sum(params[f"{edge}_bevel"] * root + params[f"{edge}_bevel_width"]
                      for edge in ("leading_edge", "trailing_edge"))
        if at_root > root * (1.0 + 1e-12):
            last = ("trailing_edge_bevel_width" if sec.has("trailing_edge_bevel_width")
                    else "leading_edge_bevel_width")
            sec.fail(last, "the two bevels (streamwise, at the root) together must not "
                           "exceed planform.root_chord")
        return ThicknessDistribution("plate", t_max * length, params)
    if sec.has("thickness_ratio") == sec.has("max_thickness"):
        sec.fail("thickness_ratio", "give exactly one of thickness_ratio (t/c) and "
                                    "max_thickness (at the root chord)")
    if sec.has("thickness_ratio"):
        ratio = sec.number("thickness_ratio")
        sec.check("thickness_ratio", ratio > 0.0, "must be > 0")
        sec.in_range("thickness_ratio", ratio)
    else:
        t_root = sec.number("max_thickness")
        sec.check("max_thickness", t_root > 0.0, "must be > 0")
        ratio = t_root * length / root
        _thickness_ratio_in_range(sec, "max_thickness", ratio,
                                  "max_thickness / planform.root_chord")
    params = {"thickness_ratio": ratio}
    if kind == "hexagonal":
        start = sec.number("flat_start")
        sec.check("flat_start", 0.0 < start < 1.0, "must be in (0, 1) (a chord fraction)")
        end = sec.number("flat_end")
        sec.check("flat_end", start <= end < 1.0, "must be in [flat_start, 1)")
        # the ramps before and after the flat top are chord segments (see the bevels)
        sec.check("flat_start", start >= MIN_CHORD_SEGMENT,
                  f"must be at least {MIN_CHORD_SEGMENT:g} (the front ramp is a chord segment; "
                  "a narrower one is a sliver)")
        sec.check("flat_end", 1.0 - end >= MIN_CHORD_SEGMENT,
                  f"must be at most 1 - {MIN_CHORD_SEGMENT:g} (the rear ramp is a chord "
                  "segment; a narrower one is a sliver)")
        params.update(flat_start=start, flat_end=end)
    else:
        position = sec.number("max_thickness_position", 0.5)
        params["max_thickness_position"] = sec.in_range("max_thickness_position", position)
    return ThicknessDistribution(kind, ratio * root, params)


def _thickness_ratio_in_range(sec: Section, key: str, ratio: float, what: str) -> None:
    rule = RANGES["thickness.thickness_ratio"]
    sec.check(key, rule.contains(ratio), f"{what} = {ratio:.4g}: must be in {rule.text()} "
                                         f"({rule.why})")


THICKNESS_FIELDS = {
    "plate": ("max_thickness", "leading_edge_bevel", "trailing_edge_bevel",
              "leading_edge_bevel_width", "trailing_edge_bevel_width", "bevel_width_measured"),
    "double_wedge": ("thickness_ratio", "max_thickness", "max_thickness_position"),
    "hexagonal": ("thickness_ratio", "max_thickness", "flat_start", "flat_end"),
    "biconvex": ("thickness_ratio", "max_thickness", "max_thickness_position"),
}
_ALL_THICKNESS_FIELDS = tuple(dict.fromkeys(f for fs in THICKNESS_FIELDS.values() for f in fs))


def _material(top: Section, stress: float, density: float) -> Material:
    sec = top.section("material", ("youngs_modulus", "poisson_ratio", "shear_modulus",
                                   "density"))
    e = sec.number("youngs_modulus")
    sec.check("youngs_modulus", e > 0.0, "must be > 0")
    sec.in_range("youngs_modulus", e * stress, converted=stress != 1.0)
    if sec.has("poisson_ratio") == sec.has("shear_modulus"):
        sec.fail("poisson_ratio", "give exactly one of poisson_ratio and shear_modulus "
                                  "(nu = E/(2G) - 1)")
    if sec.has("poisson_ratio"):
        nu = sec.number("poisson_ratio")
        sec.check("poisson_ratio", -1.0 < nu < 0.5, "must be in (-1, 0.5)")
    else:
        g = sec.number("shear_modulus")
        sec.check("shear_modulus", g > 0.0, "must be > 0")
        sec.in_range("shear_modulus", g * stress, converted=stress != 1.0)
        nu = e / (2.0 * g) - 1.0
        sec.check("shear_modulus", -1.0 < nu < 0.5,
                  f"gives poisson_ratio = E/(2G) - 1 = {nu:.6g}, outside (-1, 0.5)")
    rho = sec.number("density")
    sec.check("density", rho > 0.0, "must be > 0")
    sec.in_range("density", rho * density, converted=density != 1.0)
    return Material(e * stress, nu, rho * density)
