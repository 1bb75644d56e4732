"""A Nastran bulk-data deck read for the structural import: every card's text and place kept,
and only the cards the import uses handed to pyNastran, after their fields were read strictly.

Why not pyNastran's ``read_bdf`` on the file alone (1.4.1, measured):

- its ``float()``-based field reader takes ``nan``, ``inf``, ``1.+999`` (inf), ``1_0.0`` and
  Arabic digits as numbers, and keeps no text or line of a card to name in a message;
- an INCLUDE of a file that is not a deck turned that file's lines into "cards", whose names
  (its text: the first field of the system password file) came back in the error;
- its own INCLUDE handling writes ``pyNastran_crash.bdf`` into the working directory when a
  path is bad, and would read a device (the zero device) without end.

So here: the deck and every INCLUDE target must be a readable regular text file
(:func:`solver_core.input_file.read_input_bytes`), together at most
:data:`~solver_core.structure.bdf_cards.MAX_DECK_BYTES`; INCLUDEs are expanded here (a relative
name from the main deck's folder, as pyNastran does; at most
:data:`~solver_core.structure.bdf_cards.MAX_INCLUDE_DEPTH` deep, never a file including
itself), so pyNastran only ever reads text it is given. Each card keeps its file and line. A
card name Nastran does not know is refused by file and line alone (its text never echoed); a
known card the import does not support by name, id, file and line; cards without effect on the
structure (:data:`~solver_core.structure.bdf_cards.IGNORED_CARDS`) are dropped; every field of
a supported card must be of its kind (:data:`~solver_core.structure.bdf_cards.FIELDS`), read
with the strict number reader (:mod:`solver_core.numtext`); an id given twice with different
fields is refused. pyNastran then builds the card objects.
"""
from __future__ import annotations

import functools
import io
import logging
import os
import re
from contextlib import redirect_stderr, redirect_stdout
from dataclasses import dataclass
from pathlib import Path

from solver_core.input_file import InputFileError, read_input_bytes
from solver_core.resource_estimate import require, structure_estimate
from solver_core.physical_range import PhysicalRange
from solver_core.numtext import NumberTextError, read_fortran_real
from solver_core.structure.bdf_cards import (FIELDS, ID_SPACES, IGNORED_CARDS, IGNORED_PARAMS,
                                             MAX_DECK_BYTES, MAX_INCLUDE_DEPTH, MAX_THRU_SPAN,
                                             SUPPORTED_CARDS)
from solver_core.structure.errors import BdfImportError

__all__ = ["Card", "Deck", "read_deck"]

_INT = re.compile(r"[+-]?[0-9]+")
_WORD = re.compile(r"[A-Z][A-Z0-9]*")
_COMPONENTS = re.compile(r"0|[1-6]{1,6}")
_DOFS = re.compile(r"[1-6]{1,6}")
_MAX_ID = 99_999_999


@dataclass(frozen=True)
class Card:
    """One bulk-data card as written: ``fields[0]`` the name, ``fields[i]`` field i's text
    (stripped, "" when blank); ``file`` the name of the file it is in, ``line`` (1-based) the
    line it starts on."""

    name: str
    fields: tuple[str, ...]
    file: str
    line: int

    @property
    def id(self) -> str:
        return self.text(1)

    @property
    def where(self) -> str:
        return f"{self.file}, line {self.line}"

    def text(self, index: int) -> str:
        return self.fields[index] if index < len(self.fields) else ""

    def real(self, index: int, default: float | None = None) -> float | None:
        """Field ``index`` as the number its text is (read exactly; the field's kind was
        checked when the card was read), ``default`` when blank."""
        text = self.text(index)
        return _number(text) if text else default

    def check(self, index: int, field: str, value_si: float, rng: PhysicalRange, *, note: str = "") -> float:
        """``value_si`` (the SI value of field ``index``) when it lies in ``rng``; else refuse
        naming the field as written, ``note`` (what else entered the SI value, e.g. WTMASS)
        and the range."""
        if not rng.contains(value_si):
            unit = f" {rng.unit}" if rng.unit else ""
            self.fail(field, self.text(index), f"{value_si:.4g}{unit}{note} is outside the physical "
                                               f"range {rng.text()} ({rng.why})")
        return value_si

    def fail(self, field: str, text: str, reason: str, *, fields: bool = False):
        """Raise the import's error naming file, line, card, id, field and the text as written
        (``fields``: ``text`` joins several fields, e.g. G1..G4, each already checked)."""
        # a Nastran field holds at most 16 characters: a longer text is not a field's, and is
        # not echoed whole (it may be a line of a file that is not a deck)
        shown = (text if fields or len(text) <= 16 else f"{text[:16]}…") if text else "(blank)"
        raise BdfImportError(f"{self.where}: {self.name} {_shown_id(self.id)}: {field} = {shown}: "
                             f"{reason}")


class Deck:
    """The cards of a deck (``cards[name]``, in file order) and pyNastran's model of the
    supported ones (``model``, None while the cards are being checked)."""

    def __init__(self, label: str, model, cards: dict[str, list[Card]]) -> None:
        self.label, self.model, self.cards = label, model, cards
        self._index: dict[str, dict] = {}

    def card(self, name: str, card_id) -> Card:
        """The card ``name`` whose field 1 is ``card_id`` (an id, or a PARAM's name)."""
        if name not in self._index:           # built once all cards are read (lookups come after)
            self._index[name] = {}
            for card in self.cards.get(name, []):
                self._index[name].setdefault(_key(card.id), card)
        return self._index[name][_key(card_id)]


@functools.lru_cache(maxsize=65536)
def _number(text: str) -> float:
    """The value of a real field's text (checked to be one when the card was read); cached, as
    decks repeat the same few texts (0.0, a thickness) thousands of times."""
    return float(read_fortran_real(text))


def _shown_id(text: str) -> str:
    """A card's field 1 for a message: an integer id or a PARAM name as written, else "?" (the
    text of a line that only looks like a card is not echoed)."""
    return text if _INT.fullmatch(text) or (_WORD.fullmatch(text.upper()) and len(text) <= 8) else "?"


def _key(card_id) -> int | str:
    """A card id as a lookup key: the integer of an integer field, else its upper-case text."""
    text = str(card_id).strip()
    return int(text) if _INT.fullmatch(text) else text.upper()


def read_deck(path: str | os.PathLike, check=None) -> Deck:
    """Read the bulk-data deck ``path`` (module docstring). ``check(deck)``, when given, is
    called with the cards read (``deck.model`` still None) before pyNastran builds anything
    from them, so values it refuses never reach pyNastran's own assertions. Raises
    :class:`BdfImportError`."""
    path = Path(path)
    lines, origins = _Expander(path).run()
    # the memory a plate model of this many grids needs is checked before pyNastran parses the
    # deck: parsing a deck too big to solve takes longer than the refusal should (a 400 x 400
    # plate, 15.6 MB, ~20 s)
    n_grids = sum(1 for line in lines if line[:4].upper() == "GRID")
    if n_grids:
        require(structure_estimate(n_grids), source=path.name)
    if not any(line.strip() and not line.lstrip().startswith("$") for line in lines):
        raise BdfImportError(f"{path.name}: empty: no bulk data in it")
    # a deck with executive and case control (CEND) is read as such; bulk data alone is
    # pyNastran's "punch" mode, which refuses a BEGIN BULK line: blanked, so lines keep their place
    punch = not any(line.strip().upper().startswith("CEND") for line in lines)
    if punch:
        lines = ["$" if line.strip().upper().startswith("BEGIN BULK") else line for line in lines]
    if not lines[-1].strip().upper().startswith("ENDDATA"):
        # pyNastran gives the last card of a deck without ENDDATA the place of the deck's last
        # line, not of the card's first: an ENDDATA of our own closes it
        lines, origins = lines + ["ENDDATA"], origins + [(origins[-1][0], origins[-1][1] + 1)]
    cards: dict[str, list[Card]] = {}
    deck = Deck(path.name, None, cards)

    def sift(raw, known):
        kept = _admit(raw, known, origins, cards)
        for name in SUPPORTED_CARDS:
            cards.setdefault(name, [])
        if check is not None:
            try:
                check(deck)
            except BdfImportError:
                raise
            except Exception as exc:     # a fault of the check itself: not pyNastran's to report
                raise _CheckFault(exc) from exc
        return kept

    deck.model = _run_pynastran(path.name, "\n".join(lines) + "\n", punch, sift)
    return deck


class _CheckFault(Exception):
    """Carries an unexpected error of a ``check`` callback through pyNastran's reader."""


class _Expander:
    """The deck's lines with its INCLUDE files in place, and where each line comes from."""

    def __init__(self, main: Path) -> None:
        self.main, self.total = main, 0
        self.lines: list[str] = []
        self.origins: list[tuple[str, int]] = []
        self.done = False

    def run(self) -> tuple[list[str], list[tuple[str, int]]]:
        self._visit(self.main, self.main.name, (os.path.realpath(self.main),), "")
        return self.lines, self.origins

    def _visit(self, path: Path, label: str, stack: tuple[str, ...], where: str) -> None:
        """Add the lines of ``path`` (``label`` in messages; ``where``: the INCLUDE naming it)."""
        try:
            # bounded by what is left of the deck's budget; a FIFO or device is never opened
            data = read_input_bytes(path, max_bytes=MAX_DECK_BYTES - self.total, what="Nastran deck")
        except InputFileError as exc:
            raise BdfImportError(f"{where}{exc}") from None
        self.total += len(data)
        if b"\0" in data:
            line = data[:data.index(b"\0")].count(b"\n") + 1
            raise BdfImportError(f"{label}, line {line}: a NUL byte: not a text file")
        text = data.decode("utf-8", errors="replace").split("\n")
        i = 0
        while i < len(text) and not self.done:
            line = text[i].rstrip("\r")
            if line[:7].upper() == "INCLUDE":
                name, after = _include_name(text, i, label)
                target = Path(name) if os.path.isabs(name) else self.main.parent / name
                where = f"{label}, line {i + 1}: INCLUDE '{name}'"
                real = os.path.realpath(target)
                if real in stack:
                    raise BdfImportError(f"{where}: includes a file that is including it")
                if len(stack) > MAX_INCLUDE_DEPTH:
                    raise BdfImportError(f"{where}: INCLUDE files nested more than "
                                         f"{MAX_INCLUDE_DEPTH} deep")
                self._visit(target, name, stack + (real,), f"{label}, line {i + 1}: INCLUDE: ")
                i = after
                continue
            self.lines.append(line)
            self.origins.append((label, i + 1))
            if line.strip().upper().startswith("ENDDATA"):
                self.done = True                  # Nastran reads nothing after ENDDATA
            i += 1


def _include_name(text: list[str], i: int, label: str) -> tuple[str, int]:
    """The file name of the INCLUDE statement on line ``i`` and the index of the line after it
    (a quoted name may go on over the next lines, as Nastran allows)."""
    rest = text[i].rstrip("\r")[7:].strip()
    if rest.startswith("'"):
        body, j = rest[1:], i + 1
        while "'" not in body:
            if j >= len(text) or j - i > 10:
                raise BdfImportError(f"{label}, line {i + 1}: INCLUDE: no closing quote after the "
                                     "file name")
            body += text[j].strip()
            j += 1
        name, tail = body.split("'", 1)
        if tail.strip():
            raise BdfImportError(f"{label}, line {i + 1}: INCLUDE: more after the quoted file name")
    else:
        parts = rest.split()
        if len(parts) != 1:
            raise BdfImportError(f"{label}, line {i + 1}: INCLUDE: one file name expected "
                                 "(in single quotes)")
        name, j = parts[0], i + 1
    if not name:
        raise BdfImportError(f"{label}, line {i + 1}: INCLUDE: an empty file name")
    return name, j


def _run_pynastran(label: str, text: str, punch: bool, admit):
    from pyNastran.bdf.bdf import BDF

    class _Reader(BDF):
        """pyNastran's reader with the cards sifted (``admit``) before it parses them."""

        def get_bdf_cards(self, bulk_data_lines, bulk_data_ilines=None):
            cards_list, cards_dict, card_count = super().get_bdf_cards(bulk_data_lines,
                                                                       bulk_data_ilines)
            raw = list(cards_list) + [[name, *entry] for name, entries in cards_dict.items()
                                      for entry in entries]
            kept = admit(raw, self.cards_to_read)
            counts = {}
            for entry in kept:
                counts[entry[0]] = counts.get(entry[0], 0) + 1
            return kept, {}, counts

    log = logging.getLogger("solver_core.structure.pyNastran")
    log.setLevel(logging.CRITICAL)
    model = _Reader(log=log)
    try:
        with redirect_stdout(io.StringIO()), redirect_stderr(io.StringIO()):
            model.read_bdf(io.StringIO(text), xref=False, punch=punch, validate=False)
    except BdfImportError:
        raise
    except _CheckFault as fault:
        raise fault.args[0]
    except Exception as exc:  # pyNastran raises many types for malformed input
        # its messages quote card text and file contents: only the type is shown
        raise BdfImportError(f"{label}: not a bulk-data deck pyNastran can read "
                             f"({type(exc).__name__})") from None
    return model


def _admit(raw: list, known, origins: list[tuple[str, int]], cards: dict[str, list[Card]]) -> list:
    """The pyNastran card entries to parse: supported cards whose fields are all of their kind
    (``known``: the card names pyNastran knows). Records every card in ``cards``; refuses what
    is not a deck's or not supported."""
    from pyNastran.bdf.bdf_interface.utils import to_fields

    kept, seen = [], {}
    for entry in raw:
        name, _comment, card_lines, ifile_iline = entry
        file, line = origins[int(ifile_iline[1])]
        if "=" in name or name in ("", "*", "+"):
            raise BdfImportError(f"{file}, line {line}: replicated or continued fields without "
                                 "a card: not supported")
        if name not in known and name not in IGNORED_CARDS:
            # never echo the text: an INCLUDE of a file that is not a deck lands here
            raise BdfImportError(f"{file}, line {line}: not a Nastran bulk-data card (is the file "
                                 "a Nastran deck?)")
        try:
            fields = tuple(str(f).strip() if f is not None else "" for f in to_fields(card_lines, name))
        except Exception:  # pyNastran's field splitter on a malformed card
            raise BdfImportError(f"{file}, line {line}: {name}: its fields cannot be split "
                                 "(small, large or free field format)") from None
        card = Card(name, fields, file, line)
        if name in IGNORED_CARDS:
            continue
        if name not in SUPPORTED_CARDS:
            raise BdfImportError(f"{card.where}: card {name} {_shown_id(card.id)}: unsupported (structure "
                                 "import reads GRID, CQUAD4, CTRIA3, PSHELL, MAT1, SPC/SPC1/SPCADD, "
                                 "CONM2, ASET/ASET1, PARAM)")
        _check_fields(card)
        space = ID_SPACES.get(name)
        if space is not None:
            key = (space, int(card.id))
            if key in seen and seen[key].fields[1:] != card.fields[1:]:
                first = seen[key]
                raise BdfImportError(f"{card.where}: {name} {card.id}: the {space} id {card.id} is "
                                     f"also {first.name} {first.id} at {first.where}")
            seen[key] = card
        cards.setdefault(name, []).append(card)
        kept.append(entry)
    return kept


def _check_fields(card: Card) -> None:
    """Every field of ``card`` of the kind :data:`FIELDS` gives it; fields not listed blank."""
    layout = FIELDS[card.name]
    listed = {index for index, _, _ in layout}
    rest_from = None
    fields = card.fields
    for index, field, kind in layout:
        text = fields[index] if index < len(fields) else ""
        if kind in ("ids+", "pairs+"):
            rest_from = index
            _check_list(card, index, field, kind)
            break
        if kind == "param":
            _check_param(card)                   # N and its value V1 (field 2)
            listed.add(2)
            continue
        _check_kind(card, field, text, kind)
    for index in range(1, len(fields) if rest_from is None else min(rest_from, len(fields))):
        if fields[index] and index not in listed:
            card.fail(f"field {index}", fields[index], f"{card.name} has nothing in field {index}")


def _check_kind(card: Card, field: str, text: str, kind: str) -> None:
    """Refuse ``text`` unless it is of ``kind`` (a FIELDS kind; ``?``: blank allowed)."""
    if not text:
        if kind == "dofs":
            card.fail(field, text, "required: the degrees of freedom to fix, digits 1 to 6 (blank "
                                   "or 0 is a scalar point's component)")
        if not kind.endswith("?"):
            card.fail(field, text, "required")
        return
    reason = _kind_fault(text, kind.rstrip("?"))
    if reason is not None:
        card.fail(field, text, reason)


@functools.lru_cache(maxsize=65536)
def _kind_fault(text: str, base: str) -> str | None:
    """Why the non-blank ``text`` is not of the kind ``base``, or None; cached, as a deck
    repeats its texts (ids are few per card type, thicknesses and zeros many times)."""
    if base == "id":
        if not _INT.fullmatch(text) or not 1 <= int(text) <= _MAX_ID:
            return f"must be an id, an integer from 1 to {_MAX_ID}"
    elif base == "int":
        if not _INT.fullmatch(text):
            return "must be an integer"
    elif base == "components":
        if not _COMPONENTS.fullmatch(text) or len(set(text)) != len(text):
            return "must be components: digits 1 to 6, each at most once"
    elif base == "dofs":
        if not _DOFS.fullmatch(text) or len(set(text)) != len(text):
            return ("must be the degrees of freedom of a GRID: digits 1 to 6, each at most once "
                    "(0 is a scalar point's component)")
    elif base in ("real", "int|real"):
        if base == "int|real" and _INT.fullmatch(text):
            return None
        try:
            read_fortran_real(text.upper())
        except NumberTextError as exc:
            return str(exc)
    else:  # pragma: no cover - a kind FIELDS does not use
        raise AssertionError(base)
    return None


def _check_list(card: Card, start: int, field: str, kind: str) -> None:
    """The rest of an SPC1, SPCADD, ASET1 (ids, ``THRU``) or ASET ((id, components) pairs)."""
    items = [(i, card.text(i)) for i in range(start, len(card.fields)) if card.text(i)]
    if not items:
        card.fail(field, "", "at least one entry is required")
    if kind == "pairs+":
        values = [card.text(i) for i in range(start, len(card.fields))]
        while values and not values[-1]:
            values.pop()
        for k in range(0, len(values), 2):
            _check_kind(card, f"ID{k // 2 + 1}", values[k], "id")
            _check_kind(card, f"C{k // 2 + 1}", values[k + 1] if k + 1 < len(values) else "",
                        "components")
        return
    for position, (index, text) in enumerate(items):
        if text.upper() != "THRU":
            _check_kind(card, f"{field} (field {index})", text, "id")
            continue
        if position == 0 or position == len(items) - 1 or items[position + 1][1].upper() == "THRU":
            card.fail(f"field {index}", text, "THRU needs an id before and after it")
        first, last = items[position - 1][1], items[position + 1][1]
        _check_kind(card, f"{field} (field {items[position + 1][0]})", last, "id")
        span = int(last) - int(first) + 1
        if span < 1:
            card.fail(f"{field} (fields {items[position - 1][0]}-{items[position + 1][0]})",
                      f"{first} THRU {last}", "the range must go up", fields=True)
        if span > MAX_THRU_SPAN:
            card.fail(f"{field} (fields {items[position - 1][0]}-{items[position + 1][0]})",
                      f"{first} THRU {last}", f"{span} ids, more than the {MAX_THRU_SPAN} a range "
                      "may span (a plate wing's deck has far fewer grids)", fields=True)


def _check_param(card: Card) -> None:
    name = card.text(1).upper()
    if not _WORD.fullmatch(name):
        card.fail("N", card.text(1), "must be a parameter name")
    value = card.text(2)
    if name == "WTMASS":
        _check_kind(card, "V1", value, "real")
    elif name == "COUPMASS":
        _check_kind(card, "V1", value, "int")
    elif name in IGNORED_PARAMS:
        if value and not (_INT.fullmatch(value) or _WORD.fullmatch(value.upper())):
            try:
                read_fortran_real(value)
            except NumberTextError as exc:
                card.fail("V1", value, str(exc))
    else:
        raise BdfImportError(f"{card.where}: PARAM {card.text(1)}: unsupported")

