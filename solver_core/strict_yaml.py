"""Strict YAML for small input files: YAML 1.2 core scalars, plain decimal numbers, bounded.

PyYAML's ``SafeLoader`` follows YAML 1.1, which reads numbers nobody meant: ``1:0`` is 60
(base 60), ``020`` is 16 (octal), ``1_6`` is 16, ``0x10`` is 16, ``yes``/``off`` are booleans,
while ``9.2418e6`` (no sign in the exponent) is a string. :class:`StrictLoader` resolves
plain scalars by the YAML 1.2 core schema instead, narrowed to plain decimals:

- integers ``[-+]?(0|[1-9][0-9]*)`` and decimal floats (a point and/or an exponent,
  ``9.2418e6``, ``.5``, ``-1.5E-3``), ``.inf``/``.nan`` (refused later as not finite);
- ``true``/``false``, ``null``/``~``/empty; everything else is a string;
- a plain scalar that YAML 1.1 would have read as a number but that is not a plain decimal
  (``1:0``, ``020``, ``1_6``, ``0x10``, ``0b10``, ``00.5``) becomes a
  :class:`NumberLikeText`, a string that remembers what YAML 1.1 makes of it, so that a
  number field can refuse it naming the text and the surprise.

Numbers keep the text they were written as (:func:`as_written`): ``n_chord: 16.0`` is a
:class:`DecimalFloat` equal to 16.0 whose text is ``"16.0"``, so an error says
"n_chord = 16.0: must be an integer", not "16".

Bounds, checked on the event stream before anything is composed (PyYAML composes
recursively: 5,000 nested lists gave a 3,000-line RecursionError): at most ``max_depth``
nested collections and ``max_nodes`` nodes. File size is bounded by the caller
(:mod:`solver_core.input_file`). Tags other than the standard ones are refused, and a
mapping that repeats a key is an error (PyYAML silently keeps the last one).
"""
from __future__ import annotations

import re
from typing import Any

import yaml

from solver_core.errors import InputError
from solver_core.numtext import GivenNumber

__all__ = ["StrictLoader", "YamlInputError", "DecimalInt", "DecimalFloat", "NumberLikeText",
           "as_written", "parse_yaml", "load_yaml_file", "MAX_DEPTH", "MAX_NODES",
           "MAX_NUMBER_LENGTH", "DECIMAL_INT", "DECIMAL_FLOAT"]

#: Default bound on nested collections (a wing file nests 3 deep, a params file 4).
MAX_DEPTH = 32
#: Default bound on YAML nodes (a wing file has about 60, a params file about 100).
MAX_NODES = 10_000
#: Longest number text read as a number: a double holds 17 significant digits, and a
#: 400-digit integer is not a measurement (nor convertible to a float).
MAX_NUMBER_LENGTH = 40

_INT_TAG = "tag:yaml.org,2002:int"
_FLOAT_TAG = "tag:yaml.org,2002:float"
_BOOL_TAG = "tag:yaml.org,2002:bool"
_NULL_TAG = "tag:yaml.org,2002:null"
_NUMBER_LIKE_TAG = "tag:flutter-core,2026:number-like-text"

#: A plain decimal integer: no leading zero (YAML 1.1 reads 020 as octal 16, YAML 1.2 as 20).
DECIMAL_INT = re.compile(r"^[-+]?(0|[1-9][0-9]*)$")
#: A plain decimal float: digits with a point and/or an exponent; no leading zero before
#: further digits of the integer part.
DECIMAL_FLOAT = re.compile(r"^[-+]?((0|[1-9][0-9]*)(\.[0-9]*)?|\.[0-9]+)([eE][-+]?[0-9]+)?$")
_SPECIAL_FLOAT = re.compile(r"^([-+]?\.(inf|Inf|INF)|\.(nan|NaN|NAN))$")


class YamlInputError(InputError):
    """A YAML input is not acceptable: not YAML, too deep or large, a refused tag, a repeated key."""

    def __init__(self, message: str, *, source: str = "") -> None:
        super().__init__(message)
        self.source = source


class DecimalInt(int):
    """An int read from YAML, with ``text``: the characters it was written as."""

    text: str

    def __new__(cls, text: str) -> "DecimalInt":
        obj = super().__new__(cls, int(text))
        obj.text = text
        return obj

    def __reduce__(self):        # copies and pickles stay what they are, text included
        return (DecimalInt, (self.text,))


class DecimalFloat(GivenNumber):
    """A float read from YAML: the one number-with-its-text type of the project
    (:class:`~solver_core.numtext.GivenNumber`, as the command line's), made from YAML's
    spelling (``.inf``, ``-.nan`` included)."""

    __slots__ = ()

    def __new__(cls, text: str) -> "DecimalFloat":
        special = text.lstrip("+-").lower()
        value = {".inf": float("inf"), ".nan": float("nan")}.get(special)
        if value is None:
            value = float(text)
        elif text.startswith("-"):
            value = -value
        return super().__new__(cls, value, text)

    def __reduce__(self):
        return (DecimalFloat, (self.text,))


class NumberLikeText(str):
    """A plain scalar YAML 1.1 reads as a number but that is no plain decimal (``1:0``, ``020``).

    ``yaml11`` is the number YAML 1.1 (PyYAML's SafeLoader) makes of it, or None when even
    that fails; ``form`` names the YAML 1.1 notation (sexagesimal, octal, ...)."""

    yaml11: Any
    form: str

    def __new__(cls, text: str) -> "NumberLikeText":
        obj = super().__new__(cls, text)
        obj.yaml11, obj.form = _yaml11_reading(text)
        return obj

    def __reduce__(self):
        return (NumberLikeText, (str(self),))

    def explain(self) -> str:
        """"not a plain decimal number (YAML 1.1 reads it as 60, base 60)" or the like."""
        if len(self) > MAX_NUMBER_LENGTH and DECIMAL_FLOAT.match(self):
            return (f"a number of {len(self)} characters: more than {MAX_NUMBER_LENGTH} is not "
                    "a measured value (a double holds 17 significant digits)")
        reading = "" if self.yaml11 is None else f"; YAML 1.1 reads it as {self.yaml11!r}, {self.form}"
        return ("not a plain decimal number (write digits with an optional point and exponent, "
                f"e.g. 16, 0.041, 9.2418e6{reading})")


def as_written(value: Any) -> str | None:
    """The text a scalar read by :class:`StrictLoader` was written as (numbers and
    :class:`NumberLikeText`); None for anything else."""
    if isinstance(value, (DecimalInt, DecimalFloat)):
        return value.text
    if isinstance(value, NumberLikeText):
        return str(value)
    return None


def _yaml11_reading(text: str) -> tuple[Any, str]:
    compact = text.replace("_", "").lstrip("+-")
    if ":" in text:
        form = "base 60 (sexagesimal)"
    elif compact.startswith(("0x", "0X")):
        form = "hexadecimal"
    elif compact.startswith(("0b", "0B")):
        form = "binary"
    elif "_" in text:
        form = "with '_' digit separators dropped"
    elif len(compact) > 1 and compact[0] == "0" and compact[1].isdigit() and "." not in compact \
            and "e" not in compact.lower():
        form = "octal"
    else:
        form = "a YAML 1.1 number"
    if len(text) > MAX_NUMBER_LENGTH:
        return None, form
    try:
        return yaml.safe_load(text), form
    except (yaml.YAMLError, ValueError):
        return None, form


_YAML11_NUMBERS = [rx for resolvers in yaml.SafeLoader.yaml_implicit_resolvers.values()
                   for tag, rx in resolvers if tag in (_INT_TAG, _FLOAT_TAG)]
_YAML11_NUMBER = re.compile("|".join(f"(?:{rx.pattern})" for rx in dict.fromkeys(_YAML11_NUMBERS)),
                            re.X)
_NUMBER_START = list("-+0123456789.")


class StrictLoader(yaml.SafeLoader):
    """SafeLoader with YAML 1.2 core scalar resolution narrowed to plain decimals (module doc)."""

    yaml_implicit_resolvers = {
        first: [(tag, rx) for tag, rx in resolvers
                if tag not in (_INT_TAG, _FLOAT_TAG, _BOOL_TAG, _NULL_TAG,
                               "tag:yaml.org,2002:timestamp", "tag:yaml.org,2002:value")]
        for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}
    yaml_constructors = dict(yaml.SafeLoader.yaml_constructors)


StrictLoader.add_implicit_resolver(_BOOL_TAG, re.compile(r"^(true|True|TRUE|false|False|FALSE)$"),
                                   list("tTfF"))
StrictLoader.add_implicit_resolver(_NULL_TAG, re.compile(r"^(~|null|Null|NULL|)$"),
                                   ["~", "n", "N", ""])
StrictLoader.add_implicit_resolver(_INT_TAG, DECIMAL_INT, list("-+0123456789"))
StrictLoader.add_implicit_resolver(_FLOAT_TAG, re.compile(f"{DECIMAL_FLOAT.pattern}|"
                                                          f"{_SPECIAL_FLOAT.pattern}"),
                                   _NUMBER_START)
StrictLoader.add_implicit_resolver(_NUMBER_LIKE_TAG, _YAML11_NUMBER, _NUMBER_START)


def _number(loader: StrictLoader, node: yaml.ScalarNode):
    text = loader.construct_scalar(node)
    if len(text) > MAX_NUMBER_LENGTH:
        return NumberLikeText(text)
    if DECIMAL_INT.match(text):
        return DecimalInt(text)
    if DECIMAL_FLOAT.match(text) or _SPECIAL_FLOAT.match(text):
        return DecimalFloat(text)
    return NumberLikeText(text)        # an explicit !!int or !!float on a YAML 1.1 form


def _number_like(loader: StrictLoader, node: yaml.ScalarNode) -> NumberLikeText:
    return NumberLikeText(loader.construct_scalar(node))


StrictLoader.add_constructor(_INT_TAG, _number)
StrictLoader.add_constructor(_FLOAT_TAG, _number)
StrictLoader.add_constructor(_NUMBER_LIKE_TAG, _number_like)


def _check_shape(text: str, source: str, max_depth: int, max_nodes: int) -> None:
    """Refuse nesting deeper than ``max_depth`` or more than ``max_nodes`` nodes, from the
    event stream (libyaml's parser when present: PyYAML's own scanner is quadratic in the
    depth of flow collections). A syntax error ends the check; the parse reports it."""
    parser = getattr(yaml, "CParser", None) if yaml.__with_libyaml__ else None
    try:
        events = parser(text) if parser is not None else yaml.SafeLoader(text)
    except yaml.YAMLError:
        return
    starts = (yaml.SequenceStartEvent, yaml.MappingStartEvent)
    ends = (yaml.SequenceEndEvent, yaml.MappingEndEvent)
    nodes = (yaml.ScalarEvent, yaml.AliasEvent) + starts
    depth = count = 0
    try:
        while events.check_event():
            event = events.get_event()
            if isinstance(event, nodes):
                count += 1
                if count > max_nodes:
                    raise YamlInputError(f"{source}: more than {max_nodes} YAML nodes (from line "
                                         f"{event.start_mark.line + 1}); refused as not a file "
                                         "of this kind", source=source)
            if isinstance(event, starts):
                depth += 1
                if depth > max_depth:
                    raise YamlInputError(f"{source}: line {event.start_mark.line + 1}: "
                                         f"collections nested more than {max_depth} deep; "
                                         "refused as not a file of this kind", source=source)
            elif isinstance(event, ends):
                depth -= 1
    except yaml.YAMLError:
        return
    finally:
        events.dispose()


def _duplicate_keys(root: Any, source: str) -> None:
    """Reject a mapping that repeats a key. Walks the node graph once per node, so aliases
    (even recursive ones or "billion laughs" chains) cost nothing extra."""
    seen: set[int] = set()
    stack = [root]
    while stack:
        node = stack.pop()
        if node is None or id(node) in seen:
            continue
        seen.add(id(node))
        if isinstance(node, yaml.MappingNode):
            keys: set = set()
            for key_node, value_node in node.value:
                key = key_node.value if isinstance(key_node, yaml.ScalarNode) else None
                if key is not None and key in keys:
                    raise YamlInputError(f"{source}: line {key_node.start_mark.line + 1}: field "
                                         f"{key!r} appears twice", source=source)
                keys.add(key)
                stack.append(value_node)
        elif isinstance(node, yaml.SequenceNode):
            stack.extend(node.value)


def parse_yaml(text: str, source: str, *, max_depth: int = MAX_DEPTH,
               max_nodes: int = MAX_NODES) -> Any:
    """The document in ``text`` read with :class:`StrictLoader`, after the shape bounds.

    ``source`` (a file name) starts every message. Raises :class:`YamlInputError` for
    text that is not YAML, nesting or size beyond the bounds, a refused tag or a repeated
    key; None for an empty document."""
    _check_shape(text, source, max_depth, max_nodes)
    loader = None
    try:
        loader = StrictLoader(text)
        node = loader.get_single_node()
        if node is None:
            return None
        _duplicate_keys(node, source)
        return loader.construct_document(node)
    except yaml.constructor.ConstructorError as exc:
        mark = f"line {exc.problem_mark.line + 1}: " if exc.problem_mark else ""
        raise YamlInputError(f"{source}: {mark}YAML tag refused (only plain YAML is read, no "
                             f"application tags): {exc.problem}", source=source) from None
    except yaml.reader.ReaderError as exc:
        line = text.count("\n", 0, exc.position) + 1
        raise YamlInputError(f"{source}: not valid YAML at line {line}: character "
                             f"#x{exc.character:04x} is not allowed (a control character)",
                             source=source) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise YamlInputError(f"{source}: not valid YAML{where}: {problem}", source=source) from None
    finally:
        if loader is not None:
            loader.dispose()


def load_yaml_file(path, *, max_bytes: int, what: str, max_depth: int = MAX_DEPTH,
                   max_nodes: int = MAX_NODES) -> Any:
    """Read the YAML file ``path`` (a regular file of at most ``max_bytes``, UTF-8) with
    :func:`parse_yaml`. ``what`` names the kind of file in messages ("wing file")."""
    import os

    from solver_core.input_file import read_input_text

    text = read_input_text(path, max_bytes=max_bytes, what=what)
    return parse_yaml(text, os.fspath(path), max_depth=max_depth, max_nodes=max_nodes)
