"""Fuzz cases of wing definition files (docs/WING_SCHEMA.md): a small valid wing drawn at
random, then damaged field by field or byte by byte, run through ``modes WING --n 3`` or
``steady WING --method piston`` (cheap: no BEM).

A case whose damage breaks a rule the schema states (a required field missing, an unknown
field, a value outside its documented range, a value that is no finite number, a refused
YAML construct) carries that rule as ``expect_error``: accepting it is a wrong answer.
Damage the schema says nothing about (``1_000``, a truncated file that is still YAML, a
huge but in-range mesh) carries none: the run must only end well (a correct answer or a
one-line error within the time and memory limits).
"""
from __future__ import annotations

import math

from hypothesis import strategies as st

from fuzz_case import Case, Node
from fuzz_values import damaged, float_text, number_texts

__all__ = ["wing_cases", "valid_wing", "wing_yaml", "Raw", "TINY_WING_YAML"]

#: A fixed small valid wing (rectangular aluminium plate, 4 x 4 meshes), for the cases that
#: fuzz something else (paths, arguments) and need a wing that loads quickly.
TINY_WING_YAML = b"""name: tiny
units: SI
planform: {root_chord: 0.3, tip_chord: 0.2, semispan: 0.6, leading_edge_sweep_deg: 20.0}
thickness: {kind: plate, max_thickness: 0.003}
material: {youngs_modulus: 7.0e10, poisson_ratio: 0.3, density: 2700.0}
structural_mesh: {n_chord: 4, n_span: 4}
aero_mesh: {n_chord: 4, n_span: 4}
"""


class Raw(str):
    """A YAML token written verbatim (a hostile value, a tag, a flow collection)."""


#: rule of each numeric field, in the file's own units (docs/WING_SCHEMA.md)
RULES = {
    "planform.root_chord": ("> 0", lambda v: v > 0),
    "planform.tip_chord": (">= 0", lambda v: v >= 0),
    "planform.semispan": ("> 0", lambda v: v > 0),
    "planform.leading_edge_sweep_deg": ("in [0, 90)", lambda v: 0 <= v < 90),
    "thickness.max_thickness": ("> 0", lambda v: v > 0),
    "thickness.thickness_ratio": ("in (0, 0.5)", lambda v: 0 < v < 0.5),
    "thickness.leading_edge_bevel": ("in [0, 1)", lambda v: 0 <= v < 1),
    "thickness.trailing_edge_bevel": ("in [0, 1)", lambda v: 0 <= v < 1),
    "thickness.leading_edge_bevel_width": (">= 0", lambda v: v >= 0),
    "thickness.trailing_edge_bevel_width": (">= 0", lambda v: v >= 0),
    "thickness.max_thickness_position": ("in (0, 1)", lambda v: 0 < v < 1),
    "thickness.flat_start": ("in (0, 1)", lambda v: 0 < v < 1),
    "thickness.flat_end": ("in (0, 1)", lambda v: 0 < v < 1),
    "material.youngs_modulus": ("> 0", lambda v: v > 0),
    "material.shear_modulus": ("> 0", lambda v: v > 0),
    "material.poisson_ratio": ("in (-1, 0.5)", lambda v: -1 < v < 0.5),
    "material.density": ("> 0", lambda v: v > 0),
    "reference_chord": ("> 0", lambda v: v > 0),
}
MESH_FIELDS = ("structural_mesh.n_chord", "structural_mesh.n_span", "aero_mesh.n_chord",
               "aero_mesh.n_span")
#: values breaking each kind of rule, as written in a file
OUT_OF_RANGE = {
    "> 0": ("0", "0.0", "-0.0", "-1e-300", "-2.5", "-1e308"),
    ">= 0": ("-1e-300", "-0.1", "-1e308"),
    "in [0, 90)": ("90", "90.0", "90.000000001", "-1e-9", "180", "1e308", "-45"),
    "in (0, 0.5)": ("0", "0.5", "0.75", "-0.1", "1e308"),
    "in [0, 1)": ("1", "1.0", "-1e-9", "2", "1e308"),
    "in (0, 1)": ("0", "1", "1.5", "-0.5"),
    "in (-1, 0.5)": ("0.5", "-1", "-1.5", "0.5000001", "1e308"),
}
REQUIRED = ("name", "units", "planform", "planform.root_chord", "planform.tip_chord",
            "planform.semispan", "planform.leading_edge_sweep_deg", "thickness", "thickness.kind",
            "material", "material.youngs_modulus", "material.density", "structural_mesh",
            "structural_mesh.n_chord", "structural_mesh.n_span", "aero_mesh", "aero_mesh.n_chord",
            "aero_mesh.n_span")


def wing_yaml(tree: dict) -> bytes:
    """Block-style YAML of a nested dict; :class:`Raw` leaves verbatim, floats exact."""
    lines = []

    def scalar(value) -> str:
        if isinstance(value, Raw):
            return str(value)
        if isinstance(value, bool):
            return "true" if value else "false"
        if isinstance(value, float):
            return float_text(value)
        if isinstance(value, int):
            return str(value)
        if isinstance(value, (list, tuple)):
            return "[" + ", ".join(scalar(v) for v in value) + "]"
        return '"' + str(value).replace("\\", "\\\\").replace('"', '\\"') + '"'

    def emit(node: dict, indent: int) -> None:
        for key, value in node.items():
            if isinstance(value, dict):
                lines.append(" " * indent + f"{key}:")
                emit(value, indent + 2)
            else:
                lines.append(" " * indent + f"{key}: {scalar(value)}")

    emit(tree, 0)
    return ("\n".join(lines) + "\n").encode()


@st.composite
def valid_wing(draw) -> dict:
    """A small valid wing definition (SI or inch units), meshes at most 8 x 8."""
    inch = draw(st.booleans())
    scale = 1 / 0.0254 if inch else 1.0
    root = draw(st.floats(0.05, 3.0))
    semispan = root * draw(st.floats(0.8, 4.0))
    taper = draw(st.one_of(st.just(0.0), st.floats(0.2, 1.0)))
    plan = {"root_chord": root * scale, "tip_chord": root * taper * scale,
            "semispan": semispan * scale,
            "leading_edge_sweep_deg": draw(st.floats(0.0, 55.0))}
    kind = draw(st.sampled_from(("plate", "plate", "double_wedge", "hexagonal", "biconvex")))
    breaks = 0
    if kind == "plate":
        thick = {"kind": "plate", "max_thickness": root * draw(st.floats(0.005, 0.05)) * scale}
        for edge in ("leading_edge_bevel", "trailing_edge_bevel"):
            if draw(st.booleans()):
                thick[edge] = draw(st.floats(0.02, 0.3))
                breaks += 1
    else:
        thick = {"kind": kind, "thickness_ratio": draw(st.floats(0.01, 0.06))}
        if kind == "hexagonal":
            start = draw(st.floats(0.1, 0.45))
            thick |= {"flat_start": start, "flat_end": start + draw(st.floats(0.05, 0.45))}
            breaks = 2
        else:
            thick["max_thickness_position"] = draw(st.floats(0.2, 0.8))
            breaks = 1
    if draw(st.booleans()):
        material = {"youngs_modulus": draw(st.floats(1e9, 4e11)), "poisson_ratio": draw(st.floats(0.0, 0.45))}
    else:
        e = draw(st.floats(1e9, 4e11))
        material = {"youngs_modulus": e, "shear_modulus": e / (2 * (1 + draw(st.floats(0.0, 0.45))))}
    material["density"] = draw(st.floats(500.0, 20000.0))
    if inch:
        units = {"length": "in", "stress": "psi", "density": "lbf-s^2/in^4"}
        material["youngs_modulus"] /= 6894.757293168
        if "shear_modulus" in material:
            material["shear_modulus"] /= 6894.757293168
        material["density"] /= 1.0687e7
    else:
        units = Raw("SI")
    tree = {"name": Raw(draw(st.sampled_from(("w", "fuzz_wing", "wing-1")))), "units": units,
            "planform": plan, "thickness": thick, "material": material}
    patches = 0
    if draw(st.booleans()):
        tree["root_condition"] = Raw("clamped")
    elif draw(st.booleans()):
        a = draw(st.floats(0.0, 0.4))
        tree["root_condition"] = {"kind": Raw("clamped_patches"),
                                  "patches": [[a, a + draw(st.floats(0.05, 0.5))]]}
        patches = 2
    segments = 1 + breaks + patches
    tree["structural_mesh"] = {"n_chord": segments + draw(st.integers(0, 4)), "n_span": draw(st.integers(2, 8))}
    tree["aero_mesh"] = {"n_chord": 1 + breaks + draw(st.integers(0, 4)), "n_span": draw(st.integers(2, 8))}
    if draw(st.booleans()):
        tree["aero_mesh"]["clustering"] = Raw(draw(st.sampled_from(("uniform", "cosine"))))
    if draw(st.booleans()):
        tree["reference_chord"] = root * draw(st.floats(0.5, 1.5)) * scale
    return tree


def _leaves(tree: dict, prefix: str = "") -> list:
    out = []
    for key, value in tree.items():
        path = f"{prefix}{key}"
        if isinstance(value, dict):
            out += _leaves(value, path + ".")
        else:
            out.append(path)
    return out


def _sections(tree: dict, prefix: str = "") -> list:
    out = []
    for key, value in tree.items():
        if isinstance(value, dict):
            out.append(f"{prefix}{key}")
            out += _sections(value, f"{prefix}{key}.")
    return out


def _parent(tree: dict, path: str):
    *head, last = path.split(".")
    node = tree
    for key in head:
        node = node[key]
    return node, last


def _rule_broken(path: str, text: str, cls: str) -> str:
    """The documented rule ``text`` breaks at ``path`` ("" when none is certain)."""
    if cls == "bad":
        return f"{path} = {text!r}: not a finite number"
    if cls != "number":
        return ""
    try:
        value = float(text)
    except ValueError:
        return ""
    if not math.isfinite(value):
        return f"{path} = {text!r}: not a finite number"
    if path in MESH_FIELDS:
        if value != int(value) or not 1 <= value <= 1000:
            return f"{path} = {text}: must be an integer in [1, 1000]"
        return ""
    if path in RULES and not RULES[path][1](value):
        return f"{path} = {text}: must be {RULES[path][0]}"
    return ""


#: what :func:`_at` returns for a path that leads nowhere
MISSING = object()


def _at(tree: dict, path: str):
    """The value at the dotted ``path`` of ``tree``, or :data:`MISSING`."""
    node = tree
    for key in path.split("."):
        if not isinstance(node, dict) or key not in node:
            return MISSING
        node = node[key]
    return node


def _always() -> bool:
    return True


@st.composite
def _field_damage(draw, tree: dict) -> tuple[str, str, object]:
    """Damage one field of ``tree`` in place; returns (label, rule broken or "", holds):
    ``holds()`` says whether the damage is still there in the final tree (a second damage
    may overwrite or delete what the first one wrote)."""
    leaves = _leaves(tree)
    how = draw(st.sampled_from(("number", "number", "range", "delete", "unknown", "section",
                                "units", "patches", "kind", "material", "mesh_small", "mesh_huge")))
    needs = {"kind": ("thickness",), "material": ("material",), "mesh_small": ("structural_mesh", "aero_mesh"),
             "mesh_huge": ("structural_mesh", "aero_mesh")}.get(how, ())
    if any(not isinstance(tree.get(name), dict) for name in needs) or (
            how == "material" and not isinstance(tree["material"].get("youngs_modulus"), float)):
        return f"no {how} damage (an earlier one replaced what it changes)", "", _always
    if how in ("number", "range"):
        numeric = [p for p in leaves if p in RULES or p in MESH_FIELDS]
        path = draw(st.sampled_from(numeric))
        parent, key = _parent(tree, path)
        if how == "range" and path in RULES:
            text = draw(st.sampled_from(OUT_OF_RANGE[RULES[path][0]]))
            broken = f"{path} = {text}: must be {RULES[path][0]}"
        elif how == "range":
            text = draw(st.sampled_from(("0", "-1", "1001", "2.5", "1e9", "true", "[2]")))
            broken = f"{path} = {text}: must be an integer in [1, 1000]"
        else:
            text, cls = draw(number_texts())
            broken = _rule_broken(path, text, cls)
        raw = parent[key] = Raw(text if text.strip() and text != "#" else f'"{text}"')
        return f"{path} = {text[:40]!r}", broken, lambda: _at(tree, path) is raw
    if how == "delete":
        path = draw(st.sampled_from(leaves + _sections(tree)))
        parent, key = _parent(tree, path)
        del parent[key]
        return (f"{path} deleted", (f"{path}: required field missing" if path in REQUIRED else ""),
                lambda: _at(tree, path) is MISSING)
    if how == "unknown":
        sections = [""] + _sections(tree)
        where = draw(st.sampled_from(sections))
        node = _parent(tree, where + ".x")[0] if where else tree
        name = draw(st.sampled_from(("semispam", "extra", "Root_chord", "units2", "x" * 300)))
        node[name] = 1.0
        field = f"{where + '.' if where else ''}{name}"
        return f"unknown field {field[:40]}", f"{name[:20]}: unknown field", lambda: _at(tree, field) is not MISSING
    if how == "section":
        path = draw(st.sampled_from(_sections(tree) or ["planform"]))
        parent, key = _parent(tree, path)
        text = draw(st.sampled_from(("[]", "[1, 2]", "7", "null", "''", "{}", "[[[]]]")))
        raw = parent[key] = Raw(text)
        return f"section {path} replaced by {text}", f"{path} = {text}: must be a mapping", lambda: _at(tree, path) is raw
    if how == "units":
        text = draw(st.sampled_from(("si", "furlong", "{length: m, stress: Pa}",
                                     "{length: m, stress: Pa, density: kg/m^3, time: s}",
                                     "{length: parsec, stress: Pa, density: kg/m^3}",
                                     "{length: 1, stress: Pa, density: kg/m^3}", "[SI]", "null")))
        raw = tree["units"] = Raw(text)
        return f"units = {text}", f"units = {text}: unknown or incomplete units", lambda: tree.get("units") is raw
    if how == "patches":
        text = draw(st.sampled_from((
            "[[0.1, 0.3], [0.2, 0.4]]", "[[0.1, 0.3], [0.3, 0.5]]", "[[0.5, 0.2]]", "[[-0.1, 0.2]]",
            "[[0.8, 1.2]]", "[]", "[[0.1]]", "[[0.1, 0.2, 0.3]]", "[0.1, 0.2]", "[[.nan, 0.2]]",
            "[[0.1, .inf]]", "[[0.2, 0.2]]", "[[[0.1, 0.2]]]", "[" * 200 + "]" * 200)))
        raw = Raw(text)
        tree["root_condition"] = {"kind": Raw("clamped_patches"), "patches": raw}
        return (f"root_condition.patches = {text[:40]}", f"root_condition.patches = {text[:40]}: breaks the patch rules",
                lambda: _at(tree, "root_condition.patches") is raw)
    if how == "kind":
        text = draw(st.sampled_from(("wedge", "PLATE", "null", "1", "[plate]")))
        raw = tree["thickness"]["kind"] = Raw(text)
        return f"thickness.kind = {text}", f"thickness.kind = {text}: unknown kind", lambda: _at(tree, "thickness.kind") is raw
    if how == "material":
        m = tree["material"]
        e = m["youngs_modulus"]
        choice = draw(st.sampled_from(("both", "neither", "g_small")))
        rule = "give exactly one of poisson_ratio and shear_modulus"
        if choice == "both":
            m["poisson_ratio"], m["shear_modulus"] = 0.3, e / 2.6
            return ("material: both poisson_ratio and shear_modulus", rule,
                    lambda: tree.get("material") is m and "poisson_ratio" in m and "shear_modulus" in m)
        if choice == "neither":
            m.pop("poisson_ratio", None)
            m.pop("shear_modulus", None)
            return ("material: neither poisson_ratio nor shear_modulus", rule,
                    lambda: tree.get("material") is m and "poisson_ratio" not in m and "shear_modulus" not in m)
        m.pop("poisson_ratio", None)
        raw = m["shear_modulus"] = Raw(float_text(e / 3.2))
        return ("material.shear_modulus < E/3", "material.shear_modulus gives a poisson ratio >= 0.5",
                lambda: tree.get("material") is m and m.get("shear_modulus") is raw and m.get("youngs_modulus") is e
                and "poisson_ratio" not in m)
    if how == "mesh_small":
        tree["structural_mesh"]["n_chord"] = 1
        tree["aero_mesh"]["n_chord"] = 1
        return "n_chord = 1 on both meshes", "", _always
    which = draw(st.sampled_from(MESH_FIELDS[:2] + MESH_FIELDS[2:]))
    parent, key = _parent(tree, which)
    size = draw(st.sampled_from((200, 500, 1000)))
    parent[key] = size
    other = which.replace("n_chord", "n_span") if "n_chord" in which else which.replace("n_span", "n_chord")
    parent2, key2 = _parent(tree, other)
    parent2[key2] = draw(st.sampled_from((50, 300, 1000)))
    return f"{which} = {size}, {other} = {parent2[key2]} (large, in range)", "", _always


@st.composite
def _text_damage(draw, text: bytes) -> tuple[bytes, str, str]:
    """(new text, label, rule broken or "") of a YAML-level or byte-level damage."""
    # the large inputs (a 1 MB file, a 1.5 MB name, 20000 nested lists) cost seconds each where
    # they are read in full: drawn a tenth as often as the others
    how = draw(st.sampled_from(("bytes", "bytes", "duplicate", "tag", "python_tag", "alias_bomb", "deep",
                                "documents", "tabs", "anchor") * 3 + ("huge_comment", "huge_name", "deep_huge")))
    lines = text.decode().splitlines()
    if how == "bytes":
        data, label = draw(damaged(text))
        return data, label, ""
    if how == "duplicate":
        i = draw(st.integers(0, len(lines) - 1))
        return "\n".join(lines[:i + 1] + lines[i:]).encode() + b"\n", f"line {i + 1} twice", "a field appears twice"
    if how == "tag":
        tag = draw(st.sampled_from(("!!binary aGVsbG8=", "!!set {a, b}", "!!timestamp 2001-12-14",
                                    "!custom 3", "!!omap [a: 1]")))
        return text.replace(b"name: ", f"name: {tag} # ".encode(), 1), f"name = {tag}", "name: YAML tag or not a string"
    if how == "python_tag":
        tag = '!!python/object/apply:os.system ["touch ../outside/pwned"]'
        return text + f"extra: {tag}\n".encode(), "a python/object tag", "YAML tag refused"
    if how == "alias_bomb":
        bomb = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
        for i in range(1, 9):
            bomb.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")
        return (text + ("\n".join(bomb) + "\n").encode(), "a billion-laughs alias chain under unknown fields",
                "a0: unknown field")
    if how in ("deep", "deep_huge"):
        depth = 20000 if how == "deep_huge" else draw(st.sampled_from((50, 1000)))
        return (text.replace(b"name: ", b"name: " + b"[" * depth + b"]" * depth + b" #", 1),
                f"name nested {depth} lists deep", "name: must be a string")
    if how == "documents":
        return text + b"---\n" + text, "two YAML documents", "a single document expected"
    if how == "huge_comment":
        return text, "", ""
    if how == "huge_name":
        return (text.replace(b"name: ", b"name: " + b"n" * 1_500_000 + b" #", 1),
                "a 1.5 MB name", "")
    if how == "tabs":
        return text.replace(b"  ", b"\t", 1), "a tab as indentation", "not valid YAML (tab indentation)"
    return text.replace(b"planform:", b"planform: &p", 1) + b"aero_mesh2: *p\n", "an anchor and an alias", "aero_mesh2: unknown field"


@st.composite
def wing_cases(draw) -> Case:
    """A wing file (valid, or damaged once or twice) and the command run on it."""
    tree = draw(valid_wing())
    labels, broken = [], []
    mode = draw(st.sampled_from(("field", "valid", "field", "two_fields", "text", "field", "text")))
    for _ in range({"valid": 0, "field": 1, "two_fields": 2, "text": 0}[mode]):
        label, rule, holds = draw(_field_damage(tree))
        labels.append(label)
        broken.append((rule, holds))
    broken = [rule for rule, holds in broken if holds()]
    text = wing_yaml(tree)
    repeat = 1
    if mode == "text":
        text, label, rule = draw(_text_damage(text))
        if not label:                          # a valid wing followed by many comment lines
            repeat = draw(st.sampled_from((10, 260)))
            label = f"{repeat} x 4 kB of comment lines after a valid wing"
        labels.append(label)
        broken.append(rule)
    # the generators draw t/c <= 6 %; a damaged thickness or planform field, or damaged
    # bytes, may leave a thick section that loads (run 5: a deleted digit of root_chord
    # made t/c 0.32, whose C_Malpha > 0 was no wrong number)
    thin = mode != "text" and not any(lbl.startswith(("thickness", "planform", "units"))
                                      for lbl in labels)
    name = draw(st.sampled_from(("wing.yaml", "wing.yaml", "w.yml", "WING.YAML")))
    if repeat == 1:
        node = Node(f"in/{name}", data=text)
    else:
        node = Node(f"in/{name}", data=text, pad=b"#" + b"x" * 4094 + b"\n", repeat=repeat)
    nodes = [node]
    path = f"../in/{name}"
    if draw(st.integers(0, 9)) < 6:
        argv = ["modes", path, "--n", "3", "--json"]
        check, params = "modes", {"n": 3, "positive": True}
    else:
        mach = draw(st.sampled_from((1.2, 2.0, 3.5)))
        argv = ["steady", path, "--mach", str(mach), "--method", "piston", "--json"]
        check, params = "steady", {"mach": mach, "thin": thin}
    broken = [b for b in broken if b]
    mesh = tree.get("structural_mesh")
    if check == "modes" and isinstance(mesh, dict) and all(
            type(mesh.get(k)) is int and mesh[k] >= 1 for k in ("n_chord", "n_span")):
        # a big mesh that fits in memory is solved, and takes the time the product estimates
        # (resource_estimate: 1 ms a node on 2 busy cores); four times that is no hang, also
        # on a machine loaded by other work (200 x 50 took 25.7 s at load 5.6)
        from solver_core.resource_estimate import grid_nodes, structure_estimate
        seconds = structure_estimate(grid_nodes(mesh["n_chord"], mesh["n_span"])).seconds
        params["min_time_limit"] = 4.0 * seconds + 10.0
    return Case(kind="wing", label="; ".join(labels) or "valid wing", argv=argv, nodes=nodes,
                check=check, params=params, expect_error=" / ".join(broken))

