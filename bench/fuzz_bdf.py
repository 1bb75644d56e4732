"""Fuzz cases of Nastran bulk-data decks, run through ``modes DECK --n 3``.

A valid deck is drawn (a small cantilevered plate of CQUAD4 or CTRIA3 elements, PSHELL,
MAT1, SPC1 at the root, PARAM WTMASS, optionally CONM2 masses and an ASET1, with or without
executive and case control; or one of the bundled HA145 decks), then damaged: a field
replaced by a hostile text, a physical value out of its range, a missing or duplicated
reference, an unsupported card, an INCLUDE of a missing file, of itself or of a device, or
the bytes damaged. ``expect_error`` is set where the deck cannot be a structure (a
non-finite or impossible material or thickness, a dangling reference, a duplicate id, a
card the importer documents as refused, an INCLUDE that cannot be read).
"""
from __future__ import annotations

import functools
import re

from hypothesis import strategies as st

from fuzz_case import Case, Node
from fuzz_values import damaged, number_texts

__all__ = ["bdf_cases", "valid_deck", "nas8", "TINY_DECK"]

HOSTILE_FIELDS = ("nan", "NaN", "inf", "-inf", "1.+309", "1.-400", "1.0d3", "*", "=", "abc",
                  "1e999", "99999999", "-1", "0", "0.", "-0.", "", "1.2.3", "+", "1+", "1.e")


def nas8(value) -> str:
    """``value`` as a Nastran small field (at most 8 characters, exponent without E)."""
    if isinstance(value, int):
        return str(value)
    v = float(value)
    if v == 0.0:
        return "0."
    for digits in range(7, 0, -1):
        text = f"{v:.{digits}g}"
        if "e" in text:
            mantissa, exponent = text.split("e")
            if "." not in mantissa:
                mantissa += "."
            power = int(exponent)
            text = mantissa + ("+" if power >= 0 else "-") + str(abs(power))
        elif "." not in text:
            text += "."
        if len(text) <= 8:
            return text
    raise ValueError(f"{value!r} does not fit a small field")


def _card(fields: list) -> list:
    """Small-field lines of a card (name + fields, continuations after 8 data fields)."""
    name, data = fields[0], list(fields[1:])
    lines, first = [], True
    while first or data:
        chunk, data = data[:8], data[8:]
        head = name if first else "+"
        text = head.ljust(8) + "".join(str(f).ljust(8)[:8] if not isinstance(f, str) or len(f) <= 8
                                       else f for f in chunk)
        if data:
            text = text.ljust(72) + "+"
        lines.append(text.rstrip())
        first = False
    return lines


@st.composite
def valid_deck(draw) -> tuple[list, dict]:
    """(cards, facts): cards as lists [name, field, ...] of a small valid deck."""
    nx, ny = draw(st.integers(2, 5)), draw(st.integers(2, 6))
    chord, span = draw(st.floats(2.0, 10.0)), draw(st.floats(4.0, 20.0))
    taper = draw(st.floats(0.4, 1.0))
    sweep = draw(st.floats(0.0, 0.6)) * span
    cards = []
    gid = {}
    for j in range(ny + 1):
        eta = j / ny
        c = chord * (1 - (1 - taper) * eta)
        for i in range(nx + 1):
            n = len(gid) + 1
            gid[i, j] = n
            cards.append(["GRID", n, "", nas8(sweep * eta + c * i / nx), nas8(span * eta), "0."])
    tria = draw(st.booleans())
    eid = 0
    for j in range(ny):
        for i in range(nx):
            a, b, c_, d = gid[i, j], gid[i + 1, j], gid[i + 1, j + 1], gid[i, j + 1]
            if tria:
                cards.append(["CTRIA3", eid + 1, 1, a, b, c_])
                cards.append(["CTRIA3", eid + 2, 1, a, c_, d])
                eid += 2
            else:
                cards.append(["CQUAD4", eid + 1, 1, a, b, c_, d])
                eid += 1
    cards.append(["PSHELL", 1, 1, nas8(draw(st.floats(0.02, 0.12))), 1])
    e = draw(st.floats(5e6, 3e7))
    if draw(st.booleans()):
        cards.append(["MAT1", 1, nas8(e), "", nas8(draw(st.floats(0.2, 0.4))), nas8(draw(st.floats(0.05, 0.3)))])
    else:
        cards.append(["MAT1", 1, nas8(e), nas8(e / 2.6), "", nas8(draw(st.floats(0.05, 0.3)))])
    cards.append(["PARAM", "WTMASS", nas8(0.0025901)])
    root = [gid[i, 0] for i in range(nx + 1)]
    cards.append(["SPC1", 1, 123456] + root)
    if draw(st.booleans()):
        cards.append(["CONM2", 1000, gid[nx, ny], 0, nas8(draw(st.floats(0.001, 0.05)))])
    if draw(st.booleans()):
        cards.append(["ASET1", 3] + [n for (i, j), n in sorted(gid.items()) if j > 0][:40])
    cards.append(["EIGR", 10, "MGIV", "", "", "", 4])
    facts = {"executive": draw(st.booleans()), "grids": len(gid), "root": root}
    return cards, facts


def deck_text(cards: list, facts: dict, includes: tuple = ()) -> bytes:
    lines = []
    if facts.get("executive"):
        lines += ["SOL 103", "CEND", "SPC = 1", "METHOD = 10", "BEGIN BULK"]
    lines += [f"INCLUDE '{name}'" for name in includes]
    for card in cards:
        lines += _card(card)
    lines.append("ENDDATA")
    return ("\n".join(lines) + "\n").encode()


#: cards the importer documents as refused ("any other card that could change the structure")
UNSUPPORTED = (["CBAR", 900, 1, 1, 2, "0.", "0.", "1."], ["RBE2", 901, 1, 123456, 2],
               ["CORD2R", 5, 0, "0.", "0.", "0.", "0.", "0.", "1.", "1.", "0.", "0."],
               ["MPC", 7, 1, 3, "1.", 2, 3, "-1."], ["CELAS1", 902, 1, 1, 3],
               ["MAT8", 2, "1.+7", "1.+6", ".3", "5.+5"], ["PCOMP", 3, "", "", "", "", "", "", "", 1, ".01", "0."])


@st.composite
def _damage(draw, cards: list, facts: dict) -> tuple[list, str, str, dict]:
    """(cards, label, rule broken or "", extras) with one damage applied."""
    how = draw(st.sampled_from(("field", "physics", "reference", "duplicate", "unsupported", "delete",
                                "free", "include", "param", "conm2", "spc_none", "big", "format")))
    extras = {}
    if how == "field":
        i = draw(st.integers(0, len(cards) - 1))
        if len(cards[i]) < 2:
            return cards, "nothing", "", extras
        k = draw(st.integers(1, len(cards[i]) - 1))
        if draw(st.booleans()):
            text = draw(st.sampled_from(HOSTILE_FIELDS))
        else:
            text = draw(number_texts())[0][:8]
        old = cards[i][k]
        cards[i][k] = text
        return cards, f"{cards[i][0]} field {k + 1}: {old!r} -> {text!r}", "", extras
    if how == "physics":
        target = draw(st.sampled_from(("E", "NU", "RHO", "T", "G")))
        mat = next(c for c in cards if c[0] == "MAT1")
        shell = next(c for c in cards if c[0] == "PSHELL")
        value = draw(st.sampled_from({"E": ("-1.+7", "0.", "nan", "1.+309"), "NU": ("0.5", "-1.", ".7", "nan"),
                                      "RHO": ("-.1", "nan", "inf"), "T": ("-.05", "nan", "1.+309"),
                                      "G": ("-1.+6", "nan")}[target]))
        if target == "T":
            shell[3] = value
            return cards, f"PSHELL T = {value}", f"PSHELL T = {value}: a thickness must be finite and > 0", extras
        slot = {"E": 2, "G": 3, "NU": 4, "RHO": 5}[target]
        mat[slot] = value
        if target == "G":
            mat[4] = ""
        return cards, f"MAT1 {target} = {value}", f"MAT1 {target} = {value}: not a material", extras
    if how == "reference":
        which = draw(st.sampled_from(("grid", "pid", "mid", "spc_grid", "aset_grid")))
        if which == "grid":
            elem = next(c for c in cards if c[0] in ("CQUAD4", "CTRIA3"))
            elem[3] = 777777
            return cards, f"{elem[0]} {elem[1]}: GRID 777777", "a GRID that is not defined", extras
        if which == "pid":
            elem = next(c for c in cards if c[0] in ("CQUAD4", "CTRIA3"))
            elem[2] = 42
            return cards, f"{elem[0]} {elem[1]}: PID 42", "a property that is not defined", extras
        if which == "mid":
            next(c for c in cards if c[0] == "PSHELL")[2] = 42
            next(c for c in cards if c[0] == "PSHELL")[4] = 42
            return cards, "PSHELL MID 42", "a material that is not defined", extras
        if which == "aset_grid":
            cards.append(["ASET1", 3, 888888])
            return cards, "ASET1 names GRID 888888", "a GRID that is not defined", extras
        next(c for c in cards if c[0] == "SPC1").append(888888)
        return cards, "SPC1 names GRID 888888", "a GRID that is not defined", extras
    if how == "duplicate":
        grid = next(c for c in cards if c[0] == "GRID")
        twin = list(grid)
        twin[3] = nas8(float(grid[3]) + 1.0)
        cards.append(twin)
        return cards, f"GRID {grid[1]} twice, at two places", "a GRID id used twice", extras
    if how == "unsupported":
        card = list(draw(st.sampled_from(UNSUPPORTED)))
        cards.insert(draw(st.integers(0, len(cards))), card)
        return cards, f"unsupported card {card[0]}", f"card {card[0]}: documented as refused", extras
    if how == "delete":
        names = sorted({c[0] for c in cards})
        name = draw(st.sampled_from(names))
        cards = [c for c in cards if c[0] != name]
        broken = {"MAT1": "no MAT1 for the PSHELL", "PSHELL": "no PSHELL for the elements",
                  "GRID": "no GRID cards"}.get(name, "")
        if name in ("CQUAD4", "CTRIA3"):
            broken = "no elements"
        if name == "SPC1":
            extras["free"] = True
        return cards, f"every {name} deleted", broken, extras
    if how == "free":
        extras["free_field"] = True
        return cards, "free-field format (commas)", "", extras
    if how == "include":
        which = draw(st.sampled_from(("missing", "self", "zero", "dir", "deep")))
        extras["include"] = which
        broken = {"missing": "INCLUDE of a missing file", "self": "a deck that INCLUDEs itself",
                  "zero": "INCLUDE of a character device", "dir": "INCLUDE of a folder",
                  "deep": "INCLUDE of a file that INCLUDEs itself"}[which]
        return cards, f"INCLUDE ({which})", broken, extras
    if how == "param":
        value = draw(st.sampled_from(("0.", "-1.", "nan", "1.+309", "abc")))
        next(c for c in cards if c[:2] == ["PARAM", "WTMASS"])[2] = value
        return cards, f"PARAM WTMASS = {value}", f"PARAM WTMASS = {value}: a mass scale must be finite and > 0", extras
    if how == "conm2":
        value = draw(st.sampled_from(("-1.", "nan", "inf")))
        cards.append(["CONM2", 1001, cards[0][1], 0, value])
        return cards, f"CONM2 mass = {value}", f"CONM2 mass = {value}: must be finite and >= 0", extras
    if how == "spc_none":
        cards = [c for c in cards if c[0] != "SPC1"]
        extras["free"] = True
        return cards, "no SPC1 (a free structure)", "", extras
    if how == "big":
        n = draw(st.sampled_from((25, 150, 400)))
        extras["big"] = n
        return cards, f"a {n} x {n} plate", "", extras
    extras["large_field"] = True
    return cards, "GRID cards in large-field format", "", extras


def _large_field_grid(card: list) -> list:
    fields = [str(f) for f in card[1:]]
    first = "GRID*".ljust(8) + "".join(f.ljust(16)[:16] for f in fields[:4])
    second = "*".ljust(8) + "".join(f.ljust(16)[:16] for f in fields[4:8])
    return [first.rstrip(), second.rstrip()]


def _render(cards: list, facts: dict, extras: dict, includes=()) -> bytes:
    if extras.get("free_field"):
        lines = ["SOL 103", "CEND", "SPC = 1", "BEGIN BULK"] if facts.get("executive") else []
        lines += [f"INCLUDE '{name}'" for name in includes]
        lines += [",".join(str(f) for f in card) for card in cards] + ["ENDDATA"]
        return ("\n".join(lines) + "\n").encode()
    if extras.get("large_field"):
        text = deck_text([c for c in cards if c[0] != "GRID"], facts, includes).decode().splitlines()
        grids = [line for c in cards if c[0] == "GRID" for line in _large_field_grid(c)]
        at = next(i for i, line in enumerate(text) if not line.startswith(("SOL", "CEND", "SPC =", "METHOD",
                                                                             "BEGIN", "INCLUDE")))
        return ("\n".join(text[:at] + grids + text[at:]) + "\n").encode()
    return deck_text(cards, facts, includes)


def _big_plate(n: int) -> tuple[list, dict]:
    cards, gid = [], {}
    for j in range(n + 1):
        for i in range(n + 1):
            gid[i, j] = len(gid) + 1
            cards.append(["GRID", gid[i, j], "", nas8(4.0 * i / n), nas8(10.0 * j / n), "0."])
    for j in range(n):
        for i in range(n):
            cards.append(["CQUAD4", len(cards) + 1, 1, gid[i, j], gid[i + 1, j], gid[i + 1, j + 1], gid[i, j + 1]])
    cards += [["PSHELL", 1, 1, ".04", 1], ["MAT1", 1, "1.+7", "", ".3", ".1"], ["PARAM", "WTMASS", ".0025901"],
              ["SPC1", 1, 123456] + [gid[i, 0] for i in range(n + 1)]]
    return cards, {"executive": False}


@functools.lru_cache(maxsize=None)
def big_deck(n: int) -> bytes:
    """The deck of an n x n CQUAD4 plate (made once per size: 400 x 400 is 10 MB)."""
    return deck_text(*_big_plate(n))


@st.composite
def bdf_cases(draw) -> Case:
    """A deck (valid or damaged) and ``modes DECK --n N --json`` on it."""
    from solver_core.resources import data_path

    bundled = draw(st.integers(0, 9)) == 0
    if bundled:
        name = draw(st.sampled_from(("ha145_structure_aluminium.bdf", "ha145_structure_magnesium.bdf")))
        base = data_path("nastran", "ha145_15deg_swept_wing", name).read_bytes()
    cards, facts = draw(valid_deck())
    mode = draw(st.sampled_from(("card", "valid", "card", "bytes", "card_and_bytes")))
    label, broken, extras = "valid deck", "", {}
    if mode in ("card", "card_and_bytes") and not bundled:
        cards, label, broken, extras = draw(_damage(cards, facts))
    deck_name = draw(st.sampled_from(("deck.bdf", "deck.bdf", "deck.dat", "DECK.BDF", "deck.nas", "deck")))
    includes, nodes = (), []
    inc = extras.get("include")
    if inc == "missing":
        includes = ("missing_part.bdf",)
    elif inc == "self":
        includes = (deck_name,)
    elif inc == "zero":
        includes = ("zero.bdf",)
        nodes.append(Node("in/zero.bdf", kind="chardev", device=(1, 5)))
    elif inc == "dir":
        includes = ("part",)
        nodes.append(Node("in/part", kind="dir"))
    elif inc == "deep":
        includes = ("loop.bdf",)
        nodes.append(Node("in/loop.bdf", data=b"INCLUDE 'loop.bdf'\n"))
    if bundled:
        text = base
    elif extras.get("big"):
        text = big_deck(extras["big"])
    else:
        text = _render(cards, facts, extras, includes)
    if bundled:
        label = f"bundled {name}"
    if mode in ("bytes", "card_and_bytes") or (bundled and mode != "valid"):
        text, how = draw(damaged(text))
        label = f"{label}; {how}"
        # byte damage may cut away the card a card damage broke (a deck truncated before the
        # second GRID 1): the rule then no longer holds, and only what the bytes say is judged
        broken = "an empty deck" if how.startswith("emptied") else "" if mode == "card_and_bytes" else broken
    nodes.insert(0, Node(f"in/{deck_name}", data=text))
    n = draw(st.sampled_from((3, 3, 3, 1, 8)))
    argv = ["modes", f"../in/{deck_name}", "--n", str(n), "--json"]
    if draw(st.integers(0, 4)) == 0:
        argv.append("--no-guyan")
    # a deck damaged so that no SPC card is left (truncated before it, its line cut) is a free
    # structure as much as one the generator left without supports: rigid-body modes, 0 Hz
    # (a bulk SPC, SPC1 or SPCADD card; "SPC = n" is the case control's request for one)
    supported = any(line.lstrip().upper().startswith(b"SPC") and not re.match(rb"\s*SPC\s*=", line, re.I)
                    for line in text.splitlines())
    return Case(kind="bdf", label=label, argv=argv, nodes=nodes, check="modes",
                params={"n": n, "positive": supported and not extras.get("free")},
                expect_error=broken)


#: A fixed small valid deck (3 x 3 CQUAD4 plate), for cases that fuzz something else.
TINY_DECK = big_deck(3)
