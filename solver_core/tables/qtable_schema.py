"""The Q table file schema (docs/QTABLE_FORMAT.md) as data, and the checks that apply it.

One declaration, used by both the :class:`~solver_core.tables.QTable` constructor (so that
nothing is written that cannot be read back) and :func:`~solver_core.tables.load_table`
(before anything else of a file is read or computed):

- :data:`HEADER_FIELDS`: each header field's JSON type, whether it is required, its allowed
  values or range (with unit); :data:`METADATA_FIELDS` the same for the metadata keys the
  code reads (other metadata keys are free JSON);
- :data:`MEMBERS`: each ``.npz`` member's dtype and shape in terms of the table's dimensions
  ``n_mach``, ``n_k`` (from ``mach``, ``reduced_frequency``) and ``n`` (from ``modal_mass``),
  whose sizes are bounded by :data:`DIMENSION_LIMITS` and :data:`MAX_Q_ENTRIES`; the ranges of
  their values (:data:`GRID_RANGES`, :data:`MIN_GRID_STEP`, :data:`MAX_MAGNITUDE`, checked by
  :func:`check_values` once the data are read);
- :data:`MAX_HEADER_CHARS` and :data:`MAX_HEADER_DEPTH`: the size and nesting of the header
  JSON, checked on the text before it is parsed (a parser recurses once per level).

Errors are :class:`TableError` without the file name (the caller adds it), naming the field
and its value as the file's JSON writes it (or as Python does, for values given in code).
"""
from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from solver_core.aero.registry import BEM_FORMULATIONS, TABLE_METHODS
from solver_core.errors import InputError

__all__ = ["TableError", "FORMAT_VERSION", "AERO_METHODS", "Field", "Member", "HEADER_FIELDS",
           "METADATA_FIELDS", "MEMBERS", "DIMENSION_LIMITS", "MAX_Q_ENTRIES", "MAX_HEADER_CHARS",
           "MAX_HEADER_DEPTH", "SEMICHORD_RANGE_M", "GRID_RANGES", "MIN_GRID_STEP",
           "MIN_NONZERO_REDUCED_FREQUENCY",
           "MAX_MAGNITUDE", "shown", "shown_python", "check_header", "parse_header",
           "header_depth", "table_dimensions", "check_dimensions", "check_member_dtype",
           "check_member_shape", "check_values", "expected_shape", "max_file_bytes"]


class TableError(InputError):
    """A Q table (in memory or on disk) is malformed; the message names the field and value."""


#: Version of the on-disk layout; loading refuses any other (docs/QTABLE_FORMAT.md, version policy).
FORMAT_VERSION = 1
#: The aerodynamic methods a table may come from (:data:`solver_core.aero.registry.TABLE_METHODS`).
AERO_METHODS = TABLE_METHODS
#: Reference semichord b_ref, m: 0.1 mm (a small wind-tunnel panel is ~100 times larger) to
#: 1 km (wing chords are tens of metres at most). Outside, k = ω·b/V and the solvers' speeds
#: lose meaning long before they overflow (b = 1e300 did overflow).
SEMICHORD_RANGE_M = (1e-4, 1e3)
#: Header JSON: at most this many characters (a table's header is ~1 kB; 1 MiB leaves room for
#: long descriptions and metadata) and this nesting depth (the format's own is 3: header,
#: metadata, aero_options).
MAX_HEADER_CHARS = 1 << 20
MAX_HEADER_DEPTH = 32
#: Table dimensions (inclusive ranges): Mach numbers, reduced frequencies, modes. A flutter
#: analysis uses tens of modes and of grid points; the bounds keep every small member small.
DIMENSION_LIMITS = {"n_mach": (1, 1000), "n_k": (2, 1000), "n": (1, 1000)}
#: Grid values (inclusive): Mach numbers 0 .. 100 (piston theory's hypersonic use ends near
#: Mach 20), reduced frequencies k = ω·b/V 0 .. 1000 (flutter tables stop near k = 10).
GRID_RANGES = {"mach": (0.0, 100.0), "reduced_frequency": (0.0, 1000.0)}
#: Consecutive grid values closer than MIN_GRID_STEP·max(1, largest |value|) are refused: a
#: cubic spline divides by the step cubed, which with entries up to MAX_MAGNITUDE stays below
#: ~1e160 above this floor (k = 0, 1e-300 overflowed); a step of one ulp (np.unique of two
#: nearly equal values: 5.6e-17 at k = 0.33) is allowed.
MIN_GRID_STEP = 1e-18
#: Smallest nonzero reduced frequency: the interpolator splines Im Q / k, which a k of
#: 5e-324 made infinite (a ValueError traceback, found by the fuzz campaign). Nastran decks
#: write k = 0 as 1e-6 or 1e-4 (HA145B's MKAERO: 0.000001), far above it.
MIN_NONZERO_REDUCED_FREQUENCY = 1e-12
#: Largest |entry| of Q, the modal matrices and the frequencies: ~80 orders beyond any SI modal
#: quantity (K = ω²M stays below ~1e17), ~200 below float64 overflow, so the solvers' products
#: (ρV²·Q, ω²·M) stay finite; Mach and k entries of 1e308 overflowed.
MAX_MAGNITUDE = 1e100
#: Largest n_mach·n_k·n² (entries of Q): 2²⁴, 128 MiB per float64 part, ~1000 times the bundled
#: HA145 table (11 × 15 × 10²); loading peaks near 40 bytes per entry (docs/QTABLE_FORMAT.md).
MAX_Q_ENTRIES = 1 << 24

_JSON_TYPES = {"integer": "an integer", "number": "a number", "boolean": "true or false",
               "string": "a string", "object": "a JSON object", "null": "null"}
#: What a value is, for "must be X, not Y".
_TYPE_NAMES = {"integer": "an integer", "number": "a number", "boolean": "a boolean",
               "string": "a string", "object": "an object", "null": "null", "array": "an array"}
#: A JSON string, possibly unterminated (matched to the end then): linear, no backtracking.
_JSON_STRING = re.compile(r'"(?:[^"\\]|\\.)*"?', re.DOTALL)


@dataclass(frozen=True)
class Field:
    """One JSON field: allowed JSON ``types`` (keys of ``_JSON_TYPES``; "number" admits
    integers), ``required``, ``choices`` (allowed values) and ``why`` (what is said when the
    value is not one of them, instead of listing them), inclusive ``low``/``high`` bounds
    with their ``unit``."""

    types: tuple[str, ...]
    required: bool = True
    choices: tuple = ()
    low: float | None = None
    high: float | None = None
    unit: str = ""
    why: str = ""


HEADER_FIELDS: dict[str, Field] = {
    "format_version": Field(("integer",), choices=(FORMAT_VERSION,),
                            why=f"this code reads version {FORMAT_VERSION} only "
                                "(docs/QTABLE_FORMAT.md)"),
    "semichord_ref": Field(("number",), low=SEMICHORD_RANGE_M[0], high=SEMICHORD_RANGE_M[1],
                           unit="m"),
    "method": Field(("string",), choices=AERO_METHODS),
    "thickness": Field(("boolean",)),
    "wing_hash": Field(("string",)),
    "code_version": Field(("string",)),
    "units": Field(("string",), choices=("SI",),
                   why="tables are stored in SI only (convert at import, see docs/QTABLE_FORMAT.md)"),
    "description": Field(("string",)),
    "metadata": Field(("object",)),
}

METADATA_FIELDS: dict[str, Field] = {
    "regime": Field(("string",), False, ("subsonic", "supersonic", "mixed")),
    "k_interpolation": Field(("string",), False, ("linear", "cubic")),
    "bem_formulation": Field(("string", "null"), False, (*BEM_FORMULATIONS, None)),
    "aero_options": Field(("object",), False),
    "formulation_options": Field(("object",), False),
    "transfer": Field(("string",), False),
    "n_aero_points": Field(("integer",), False, low=0),
    "structure_source": Field(("string",), False),
    "source": Field(("string",), False),
    "deck_units": Field(("string",), False),
    "aero_matrix": Field(("string",), False),
    "block_order": Field(("string",), False, ("mach-major", "k-major")),
    "generalized_coordinate": Field(("string",), False),
}


@dataclass(frozen=True)
class Member:
    """One ``.npz`` member: ``kind`` "float64" (either byte order) or "unicode" (a 0-d
    string), its ``shape`` in dimension names, and for strings the allowed character count
    (``chars`` exactly, or at most ``max_chars``)."""

    kind: str
    shape: tuple[str, ...] = ()
    chars: int | None = None
    max_chars: int | None = None


MEMBERS: dict[str, Member] = {
    "mach": Member("float64", ("n_mach",)),
    "reduced_frequency": Member("float64", ("n_k",)),
    "modal_mass": Member("float64", ("n", "n")),
    "modal_stiffness": Member("float64", ("n", "n")),
    "modal_damping": Member("float64", ("n", "n")),
    "natural_frequencies_hz": Member("float64", ("n",)),
    "Q_real": Member("float64", ("n_mach", "n_k", "n", "n")),
    "Q_imag": Member("float64", ("n_mach", "n_k", "n", "n")),
    "header": Member("unicode", max_chars=MAX_HEADER_CHARS),
    "content_hash": Member("unicode", chars=64),
}
#: Where each dimension is read: (member, axis). These members are small by the limits.
_DIMENSION_SOURCES = {"n_mach": ("mach", 0), "n_k": ("reduced_frequency", 0), "n": ("modal_mass", 0)}


def shown(value: Any, limit: int = 80) -> str:
    """``value`` as JSON text (how the header writes it: 1e+300, "abc", true, null), cut to
    about ``limit`` characters; Python values JSON cannot write are shown by repr."""
    try:
        text = json.dumps(value, allow_nan=True)   # ASCII: no line separator gets out
    except (TypeError, ValueError, RecursionError):
        text = repr(value)
    return _cut(text, limit)


def shown_python(value: Any, limit: int = 80) -> str:
    """``value`` as Python writes it (repr: 'abc', True, None), cut to about ``limit``
    characters: for values given in code rather than read from a file."""
    try:
        text = repr(value)
    except RecursionError:
        text = f"<a {type(value).__name__} nested too deep to show>"
    return _cut(text, limit)


def _cut(text: str, limit: int) -> str:
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


def _json_type(value: Any) -> str:
    """The JSON type name of a parsed (or Python) value, "other" for none."""
    if value is None:
        return "null"
    if isinstance(value, bool):          # before int: bool is an int in Python
        return "boolean"
    if isinstance(value, int):
        return "integer"
    if isinstance(value, float):
        return "number"
    if isinstance(value, str):
        return "string"
    if isinstance(value, dict):
        return "object"
    if isinstance(value, (list, tuple)):
        return "array"
    return "other"


def _check_field(name: str, value: Any, field: Field, show=shown) -> None:
    kind = _json_type(value)
    allowed = set(field.types) | ({"integer"} if "number" in field.types else set())
    if kind not in allowed:
        wanted = " or ".join(_JSON_TYPES[t] for t in field.types)
        raise TableError(f"{name} = {show(value)}: must be {wanted}, not "
                         f"{_TYPE_NAMES.get(kind, 'a Python ' + type(value).__name__)}")
    if field.choices and value not in field.choices:
        raise TableError(f"{name} = {show(value)}: " + (field.why or "must be one of " +
                                                         ", ".join(show(c) for c in field.choices)))
    if kind in ("integer", "number"):
        unit = f" {field.unit}" if field.unit else ""
        if not math.isfinite(value):
            raise TableError(f"{name} = {show(value)}: must be a finite number{unit}")
        if field.low is not None and field.high is not None and not field.low <= value <= field.high:
            raise TableError(f"{name} = {show(value)}: must be between {field.low:g} and "
                             f"{field.high:g}{unit}")
        if field.low is not None and value < field.low:
            raise TableError(f"{name} = {show(value)}: must be >= {field.low:g}{unit}")


def check_header(header: dict, show=shown) -> None:
    """Check a header (the JSON object of a table file, or :meth:`QTable.header`) against
    :data:`HEADER_FIELDS`, and its metadata's known keys against :data:`METADATA_FIELDS`;
    values are named by ``show`` (:func:`shown` for a file's JSON, :func:`shown_python`).

    ``format_version`` is checked first (another version may have other fields); then no
    field may be missing or unknown; then each field's type, choices and range."""
    if not isinstance(header, dict):
        raise TableError(f"header = {show(header)}: must be a JSON object")
    if "format_version" in header:
        _check_field("format_version", header["format_version"], HEADER_FIELDS["format_version"],
                     show)
    missing = [name for name, f in HEADER_FIELDS.items() if f.required and name not in header]
    if missing:
        raise TableError(f"header: missing {', '.join(missing)} (docs/QTABLE_FORMAT.md)")
    unknown = [name for name in header if name not in HEADER_FIELDS]
    if unknown:
        raise TableError(f"header: unknown field {shown(unknown[0])}: not in format version "
                         f"{FORMAT_VERSION} (fields: {', '.join(HEADER_FIELDS)})")
    for name, field in HEADER_FIELDS.items():
        _check_field(name, header[name], field, show)
    metadata = header["metadata"]
    for key in metadata:
        if not isinstance(key, str):
            raise TableError(f"metadata key {key!r}: must be a string")
    for key, field in METADATA_FIELDS.items():
        if key in metadata:
            _check_field(f"metadata.{key}", metadata[key], field, show)


def header_depth(text: str) -> int:
    """Deepest nesting of JSON arrays and objects in ``text`` (brackets inside strings not
    counted), found without parsing (no recursion), so that it is safe on any input."""
    bare = _JSON_STRING.sub('""', text)
    steps = np.frombuffer(bare.encode("utf-32-le"), dtype="<u4")
    delta = (np.isin(steps, (ord("["), ord("{"))).astype(np.int64)
             - np.isin(steps, (ord("]"), ord("}"))).astype(np.int64))
    return int(np.cumsum(delta).max(initial=0))


def _refuse_constant(name: str):
    raise ValueError(f"{name} is not a JSON number (the format writes strict JSON)")


def _no_duplicates(pairs):
    seen = {}
    for key, value in pairs:
        if key in seen:
            raise ValueError(f"key {shown(key)} given twice")
        seen[key] = value
    return seen


def parse_header(text: str) -> dict:
    """The header object from its JSON ``text``: at most :data:`MAX_HEADER_CHARS` characters
    and :data:`MAX_HEADER_DEPTH` levels (checked first), strict JSON (no NaN/Infinity, no key
    given twice), an object. Its fields are not checked here (:func:`check_header`)."""
    if len(text) > MAX_HEADER_CHARS:
        raise TableError(f"header: {len(text)} characters: more than the {MAX_HEADER_CHARS} "
                         "a table header may have")
    depth = header_depth(text)
    if depth > MAX_HEADER_DEPTH:
        raise TableError(f"header: nested {depth} levels deep: more than the {MAX_HEADER_DEPTH} "
                         "a table header may have")
    try:
        header = json.loads(text, parse_constant=_refuse_constant, object_pairs_hook=_no_duplicates)
    except (ValueError, RecursionError) as exc:  # JSONDecodeError is a ValueError
        raise TableError(f"header: not valid JSON ({exc})") from None
    if not isinstance(header, dict):
        raise TableError(f"header = {shown(header)}: not a JSON object")
    return header


def expected_shape(name: str, dims: dict[str, int]) -> tuple[int, ...]:
    """The shape member ``name`` must have for the table dimensions ``dims``."""
    return tuple(dims[d] for d in MEMBERS[name].shape)


def check_dimensions(dims: dict[str, int]) -> None:
    """``dims`` (n_mach, n_k, n) within :data:`DIMENSION_LIMITS` and n_mach·n_k·n² within
    :data:`MAX_Q_ENTRIES`."""
    for name, (low, high) in DIMENSION_LIMITS.items():
        if not low <= dims[name] <= high:
            source = _DIMENSION_SOURCES[name][0]
            raise TableError(f"{name} = {dims[name]} (from {source}): must be {low} .. {high}")
    entries = dims["n_mach"] * dims["n_k"] * dims["n"] ** 2
    if entries > MAX_Q_ENTRIES:
        raise TableError(f"Q: n_mach·n_k·n² = {dims['n_mach']}·{dims['n_k']}·{dims['n']}² = "
                         f"{entries} entries: more than the {MAX_Q_ENTRIES} a table may have")


def _dtype_ok(member: Member, dtype: np.dtype) -> bool:
    if member.kind == "float64":
        return dtype.kind == "f" and dtype.itemsize == 8
    return dtype.kind == "U"


def check_member_dtype(name: str, dtype: np.dtype) -> None:
    """Member ``name`` declared as ``dtype``: the dtype of :data:`MEMBERS` (float64 in either
    byte order, or a unicode string); an object dtype is refused as needing pickle."""
    member = MEMBERS[name]
    if dtype.hasobject:
        raise TableError(f"member {name}: dtype {dtype}: would need pickle to load; refused")
    if not _dtype_ok(member, dtype):
        want = "float64" if member.kind == "float64" else "a string (unicode)"
        raise TableError(f"member {name}: dtype {dtype.str} ({dtype}): expected {want}")


def check_member_shape(name: str, dtype: np.dtype, shape: tuple[int, ...], dims: dict[str, int]) -> None:
    """Member ``name`` declared with ``shape``: the shape of :data:`MEMBERS` for the table
    dimensions ``dims``, and for a string member (``dtype``) its length."""
    member = MEMBERS[name]
    want = expected_shape(name, dims)
    if tuple(shape) != want:
        dims_text = ", ".join(member.shape) + ("," if len(member.shape) == 1 else "")
        origin = ("" if not member.shape else
                  " (n_mach from mach, n_k from reduced_frequency, n from modal_mass)")
        raise TableError(f"member {name} shape {tuple(shape)}: expected "
                         f"{'a scalar ()' if not member.shape else f'({dims_text}) = {want}'}{origin}")
    chars = dtype.itemsize // 4
    if member.chars is not None and chars != member.chars:
        raise TableError(f"member {name}: a string of {chars} characters: expected {member.chars}")
    if member.max_chars is not None and chars > member.max_chars:
        raise TableError(f"member {name}: a string of {chars} characters: more than the "
                         f"{member.max_chars} allowed")


def table_dimensions(shapes: dict[str, tuple[int, ...]]) -> dict[str, int]:
    """n_mach, n_k and n from the declared shapes of ``mach``, ``reduced_frequency`` and
    ``modal_mass`` (1-d, 1-d, square), checked against the limits (:func:`check_dimensions`)."""
    for name, ndim in (("mach", 1), ("reduced_frequency", 1), ("modal_mass", 2)):
        shape = tuple(shapes[name])
        if len(shape) != ndim or (ndim == 2 and shape[0] != shape[1]):
            want = "(n, n), square" if ndim == 2 else f"({'n_mach' if name == 'mach' else 'n_k'},)"
            raise TableError(f"member {name} shape {shape}: expected {want}")
    dims = {d: int(shapes[src][axis]) for d, (src, axis) in _DIMENSION_SOURCES.items()}
    check_dimensions(dims)
    return dims


def check_values(name: str, values: np.ndarray) -> None:
    """The finite ``values`` of member ``name`` ("Q" for Q_real and Q_imag together) within
    their range: a grid in :data:`GRID_RANGES` with steps of at least :data:`MIN_GRID_STEP`
    times max(1, its largest value) (increasing order is the constructor's check), anything
    else within ±:data:`MAX_MAGNITUDE`. Names the first entry out of range, as stored."""
    if name in GRID_RANGES:
        low, high = GRID_RANGES[name]
        out = np.flatnonzero((values < low) | (values > high))
        if out.size:
            i = int(out[0])
            raise TableError(f"{name}[{i}] = {float(values[i])!r}: must be between {low:g} and {high:g}")
        if name == "reduced_frequency":
            tiny = np.flatnonzero((values > 0) & (values < MIN_NONZERO_REDUCED_FREQUENCY))
            if tiny.size:
                i = int(tiny[0])
                raise TableError(f"{name}[{i}] = {float(values[i])!r}: must be 0 or at least "
                                 f"{MIN_NONZERO_REDUCED_FREQUENCY:g} (Im Q / k would overflow)")
        steps = np.diff(values)
        floor = MIN_GRID_STEP * max(1.0, float(np.abs(values).max(initial=0.0)))
        close = np.flatnonzero((steps > 0) & (steps < floor))
        if close.size:
            i = int(close[0])
            raise TableError(f"{name}[{i + 1}] = {float(values[i + 1])!r} after {float(values[i])!r}: "
                             f"closer than {floor:g} (a spline across the step would overflow)")
        return
    with np.errstate(over="ignore"):     # |1e308 + 1e308j| is inf: out of range all the same
        out = np.flatnonzero(np.abs(values) > MAX_MAGNITUDE)
    if out.size:
        index = tuple(int(i) for i in np.unravel_index(int(out[0]), values.shape))
        raise TableError(f"{name}{list(index)} = {values[index].item()!r}: larger in magnitude than "
                         f"{MAX_MAGNITUDE:g} (no modal quantity is near it; the solvers would overflow)")


def max_file_bytes() -> int:
    """An upper bound of a valid table file's size (every member at its largest, plus 1 MiB
    for the zip and .npy headers): a larger file cannot be a table."""
    n_m, n_k, n = (DIMENSION_LIMITS[d][1] for d in ("n_mach", "n_k", "n"))
    floats = 2 * MAX_Q_ENTRIES + 3 * n * n + n_m + n_k + n
    return 8 * floats + 4 * (MAX_HEADER_CHARS + 64) + (1 << 20)
