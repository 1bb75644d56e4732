"""Fuzz cases of command-line arguments: every cheap subcommand on small valid inputs
(the tiny wing, deck, OUTPUT4 file and a supersonic Q table), with option values drawn
in range or hostile (NaN, infinities, overflow, words, extremes, huge counts) and the
argument vector damaged (an option dropped, unknown or without its value, an extra
positional argument).

``expect_error`` is set where a value breaks a rule the command documents: a Mach number
outside the table (tables never extrapolate) or not above 1 for ``steady``/``aero``, a
density not > 0, a non-finite number, a speed range not 0 < lo < hi, counts below their
minimum, a k or Mach list of ``import-nastran`` that does not fit the file or does not
increase, an unknown option.
"""
from __future__ import annotations

import math
import re

from hypothesis import strategies as st

from fuzz_bdf import TINY_DECK
from fuzz_case import Case, Node
from fuzz_op4 import TINY_OP4
from fuzz_values import argument_numbers, float_text
from fuzz_wing import TINY_WING_YAML

__all__ = ["arg_cases"]

#: the table's grid (fuzz_npz.base_table(3, 0, 0)): Mach 1.2..3.0
TABLE_MACH = (1.2, 3.0)
HUGE_COUNTS = ("0", "-1", "1", "2.5", "1e3", "", "abc", "100000", "10000000", "99999999999999999999")


def _value(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def _finite(text: str) -> bool:
    v = _value(text)
    return v is not None and math.isfinite(v)


def _int(text: str) -> int | None:
    try:
        return int(text)
    except ValueError:
        return None



def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True

@st.composite
def _number(draw, lo: float, hi: float, hostile: bool) -> str:
    if hostile:
        return draw(argument_numbers())
    return float_text(draw(st.floats(lo, hi)))


def _rule_real(name: str, text: str, ok) -> str:
    """The rule ``text`` breaks as option ``name`` (``ok``: the documented range), or ""."""
    v = _value(text)
    if v is None:
        return f"{name} {text!r}: not a number"
    if not math.isfinite(v):
        return f"{name} {text!r}: not finite"
    return "" if ok(v) else f"{name} {text}: out of its documented range"


def _rule_count(name: str, text: str, minimum: int) -> str:
    v = _int(text)
    if v is None:
        return f"{name} {text!r}: not an integer"
    return "" if v >= minimum else f"{name} {text}: must be >= {minimum}"


@st.composite
def _options(draw, command: str) -> tuple[list, list, list, dict, list]:
    """(argv, nodes, rules broken, checker params, outputs) of ``command``."""
    hostile = set(draw(st.lists(st.sampled_from(("a", "b", "c", "d", "e")), max_size=2)))
    rules, params, outputs = [], {}, []

    def real(key, name, lo, hi, ok):
        text = draw(_number(lo, hi, key in hostile))
        rule = _rule_real(name, text, ok)
        if rule:
            rules.append(rule)
        return text

    def count(key, name, lo, hi, minimum):
        text = draw(st.sampled_from(HUGE_COUNTS)) if key in hostile else str(draw(st.integers(lo, hi)))
        rule = _rule_count(name, text, minimum)
        if rule:
            rules.append(rule)
        return text

    wing = Node("in/wing.yaml", data=TINY_WING_YAML)
    from fuzz_npz import base_table

    table = Node("in/t.npz", data=base_table(3, 0, 0)[1])
    if command == "modes":
        n = count("a", "--n", 1, 6, 1)
        argv = ["modes", "../in/wing.yaml", "--n", n, "--json"]
        if draw(st.booleans()):
            argv += ["--mesh", count("b", "--mesh", 2, 10, 1), count("c", "--mesh", 2, 10, 1)]
        params = {"n": _int(n), "positive": True}
        return argv, [wing], rules, params, outputs
    if command == "modes_deck":
        n = count("a", "--n", 1, 6, 1)
        argv = ["modes", "../in/deck.bdf", "--n", n, "--json"] + (["--no-guyan"] if draw(st.booleans()) else [])
        return argv, [Node("in/deck.bdf", data=TINY_DECK)], rules, {"n": _int(n), "positive": True}, outputs
    if command in ("steady", "aero"):
        argv = [command, "../in/wing.yaml", "--mach", real("a", "--mach", 1.05, 5.0, lambda v: v > 1),
                "--method", "piston", "--json"]
        if draw(st.booleans()):
            argv += ["--n-chord", count("b", "--n-chord", 1, 10, 1)]
        if draw(st.booleans()):
            argv += ["--n-span", count("c", "--n-span", 1, 10, 1)]
        if draw(st.booleans()):
            argv.append("--no-thickness")
        if command == "aero":
            argv += ["--k", real("d", "--k", 0.0, 2.0, lambda v: v >= 0),
                     "--motion", draw(st.sampled_from(("plunge", "pitch"))),
                     "--pivot", real("e", "--pivot", 0.0, 1.0, lambda v: True)]
            return argv, [wing], rules, params, outputs
        return argv, [wing], rules, {"thin": True}, outputs
    if command in ("flutter", "vg"):
        argv = [command, "../in/t.npz", "--mach", real("a", "--mach", *TABLE_MACH,
                                                       lambda v: TABLE_MACH[0] <= v <= TABLE_MACH[1]),
                "--density", real("b", "--density", 0.05, 1.5, lambda v: v > 0)]
        if draw(st.booleans()):
            argv += ["--damping", real("c", "--damping", 0.0, 0.1, lambda v: True)]
        if draw(st.booleans()):
            lo = real("d", "--speed-range", 50.0, 400.0, lambda v: v > 0)
            hi = real("e", "--speed-range", 500.0, 3000.0, lambda v: v > 0)
            if _finite(lo) and _finite(hi) and not float(lo) < float(hi):
                rules.append(f"--speed-range {lo} {hi}: lo must be < hi")
            argv += ["--speed-range", lo, hi]
        if command == "flutter":
            argv.append("--json")
            if draw(st.booleans()):
                argv += ["--method", draw(st.sampled_from(("pk", "k")))]
            return argv, [table], rules, params, outputs
        argv += ["--csv", "v.csv", "--n-speeds", count("c", "--n-speeds", 2, 30, 2)]
        return argv, [table], rules, {"csv": "v.csv"}, ["v.csv"]
    if command == "matched":
        argv = ["matched", "../in/t.npz", "--altitude",
                real("a", "--altitude", 0.0, 20000.0, lambda v: -1000 <= v <= 86000), "--json"]
        if draw(st.booleans()):
            argv += ["--damping", real("b", "--damping", 0.0, 0.1, lambda v: True)]
        return argv, [table], rules, params, outputs
    if command == "import-nastran":
        ks = ["0.0", "0.1", "0.5"]
        if "a" in hostile:
            i = draw(st.integers(0, 2))
            ks[i] = draw(argument_numbers())
            values = [_value(k) for k in ks]
            if None in values or not all(math.isfinite(v) for v in values):
                rules.append(f"--k {' '.join(ks)}: not finite numbers")
            elif any(v < 0 for v in values) or any(b <= a for a, b in zip(values, values[1:])):
                rules.append(f"--k {' '.join(ks)}: must be >= 0 and increasing")
        if "b" in hostile:
            ks = ks[:draw(st.integers(0, 2))] if draw(st.booleans()) else ks + ["1.0"]
            rules.append(f"--k with {len(ks)} values: the file has 3 blocks")
        chord_option = draw(st.sampled_from(("--refc", "--semichord")))
        argv = ["import-nastran", "../in/t.op4", "--k", *ks, chord_option,
                real("c", chord_option, 1.0, 100.0, lambda v: v > 0),
                "--mach", real("d", "--mach", 0.0, 0.0, lambda v: v >= 0)]
        if len(ks) == 0:
            argv.remove("--k")
        for option, choices in (("--units", ("lbf-in-s", "N-m-s", "lbf-ft-s", "N-mm-s")),
                                ("--order", ("mach-major", "k-major")), ("--k-interpolation", ("linear", "cubic"))):
            if draw(st.booleans()):
                argv += [option, draw(st.sampled_from(choices))]
        if "e" in hostile:
            name = draw(st.sampled_from(("QHH", "KHH", "qhhl", "", "X" * 40)))
            argv += ["--qhh", name]
            if name.upper() not in ("QHHL",):
                rules.append(f"--qhh {name!r}: not the file's aerodynamic matrix")
        argv += ["-o", "out.npz"]
        return argv, [Node("in/t.op4", data=TINY_OP4)], rules, {"table": "out.npz"}, ["out.npz"]
    # qtable, piston theory
    machs = ["1.5", "2.0"]
    if "a" in hostile:
        machs[draw(st.integers(0, 1))] = draw(argument_numbers())
        values = [_value(m) for m in machs]
        if None in values or not all(math.isfinite(v) for v in values) or not (values[0] > 1 and values[1] > values[0]):
            rules.append(f"--mach {' '.join(machs)}: must be finite, > 1 and increasing")
    ks = ["0.0", "0.2"]
    if "b" in hostile:
        ks = draw(st.sampled_from((["0.2"], ["0.2", "0.1"], ["-0.1", "0.2"], ["0", "nan"], ["0"] + ["1e-9"] * 2)))
        rules.append(f"--k {' '.join(ks)}: at least two, >= 0, increasing")
    argv = ["qtable", "../in/wing.yaml", "--mach", *machs, "--k", *ks, "--method", "piston",
            "--modes", count("c", "--modes", 1, 3, 1), "--quiet", "-o", "q.npz"]
    if draw(st.booleans()):
        argv += ["--aero-mesh", count("d", "--aero-mesh", 2, 6, 1), count("e", "--aero-mesh", 2, 6, 1)]
    if draw(st.booleans()):
        argv += ["--piston-order", draw(st.sampled_from(("1", "3")))]
    return argv, [wing], rules, {"table": "q.npz"}, ["q.npz"]


def droppable_options(argv: list[str]) -> list[int]:
    """Positions in ``argv`` of the options a case may drop: option names, never a value that
    looks like one ("--1" is a drawn Mach number: dropped as an option, its broken rule stayed
    expected, run 5's false wrong_number), and not --json (the checks read it), --quiet, nor
    steady/aero's --method piston (the default is the BEM: seconds a case)."""
    return [i for i, a in enumerate(argv) if re.fullmatch(r"-o|--[a-z][a-z-]*", a)
            and a not in ("--json", "--quiet", "--method")]


COMMANDS = ("flutter", "modes", "steady", "import-nastran", "vg", "matched", "aero", "qtable", "modes_deck")
#: options without a default, per command (import-nastran: --refc or --semichord, whichever is given)
REQUIRED = {"flutter": ("--mach", "--density"), "vg": ("--mach", "--density", "--csv"),
            "steady": ("--mach",), "aero": ("--mach", "--k", "--motion"), "matched": ("--altitude",),
            "import-nastran": ("--k", "--refc", "--semichord", "-o"), "qtable": ("--mach", "--k", "-o")}


@st.composite
def arg_cases(draw) -> Case:
    """A subcommand with drawn option values, its argument vector possibly damaged."""
    command = draw(st.sampled_from(COMMANDS))
    argv, nodes, rules, params, outputs = draw(_options(command))
    label = " ".join(argv)[:160]
    how = draw(st.sampled_from(("none", "none", "none", "drop", "unknown", "no_value", "extra", "dash")))
    if how == "drop":
        options = droppable_options(argv)
        if options:
            i = draw(st.sampled_from(options))
            dropped = argv[i]
            end = i + 1
            # a negative number ("-1.9") is a value, not the next option: argparse reads it so
            while end < len(argv) and (not argv[end].startswith("-") or _is_number(argv[end])):
                end += 1
            argv = argv[:i] + argv[end:]
            label = f"{dropped} dropped: {label}"
            rules = [r for r in rules if not r.startswith((f"{dropped} ", f"{dropped}:"))]
            if dropped == "--n":
                params.pop("n", None)          # the default number of modes then
            if dropped in REQUIRED.get(command, ()):
                rules.append(f"{dropped}: a required option left out")
    elif how == "unknown":
        argv = argv + [draw(st.sampled_from(("--mahc", "--density2", "-x", "--jsonn")))]
        rules.append(f"{argv[-1]}: unknown option")
        label = f"unknown option {argv[-1]}: {label}"
    elif how == "no_value":
        options = [i for i, a in enumerate(argv) if a in ("--mach", "--density", "--n", "--altitude", "--k")]
        if options:
            i = draw(st.sampled_from(options))
            end = i + 1
            # a negative number ("-1.9") is a value, not the next option: argparse reads it so
            while end < len(argv) and (not argv[end].startswith("-") or _is_number(argv[end])):
                end += 1
            rules.append(f"{argv[i]} without its value")
            label = f"{argv[i]} without its value: {label}"
            argv = argv[:i + 1] + argv[end:]
    elif how == "extra":
        argv = argv + ["extra.yaml"]
        rules.append("an extra positional argument")
        label = f"extra positional argument: {label}"
    elif how == "dash":
        argv = argv[:1] + ["--"] + argv[1:]
        label = f"'--' first: {label}"
        rules.append("'--' makes every option a positional argument")
    check = {"modes_deck": "modes", "import-nastran": "table", "qtable": "table"}.get(command, command)
    return Case(kind="args", label=label, argv=argv, nodes=nodes, check=check, params=params,
                expect_error=" / ".join(rules), outputs=outputs)
