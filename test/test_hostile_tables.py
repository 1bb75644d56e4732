"""Hostile Q-table files (issue 15): typed header fields, member dtypes and shapes, bounded
reading, and statically unstable or stiffness-free structures.

Each bad file is made from the valid 2-mode table of test_reliability_tables.py with one thing
changed and the content hash recomputed, so that the hash check does not hide the fault. The
expected text of each message comes from the input itself (the field and the value as the file
writes it, in JSON) and from docs/QTABLE_FORMAT.md; the natural frequencies from
f = sqrt(K/M)/(2π). Every refusal is one line naming the file.
"""
from __future__ import annotations

import io
import json
import math
import struct
import tracemalloc
import zipfile
import zlib

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_reliability_tables import ARRAY_NAMES, members, small_table

from solver_core.tables import TableError, load_table, save_table
from solver_core.tables.qtable import content_hash_of

W1, W2 = 2 * math.pi * 10.0, 2 * math.pi * 14.0          # small_table's modes, rad/s
# docs/QTABLE_FORMAT.md: the header fields and their JSON types, the metadata keys the code
# reads, the header's caps, the table's limits
HEADER_TYPES = {"format_version": ("integer",), "semichord_ref": ("number",), "method": ("string",),
                "thickness": ("boolean",), "wing_hash": ("string",), "code_version": ("string",),
                "units": ("string",), "description": ("string",), "metadata": ("object",)}
METADATA_TYPES = {"regime": ("string",), "k_interpolation": ("string",),
                  "bem_formulation": ("string", "null"), "aero_options": ("object",),
                  "transfer": ("string",), "n_aero_points": ("integer",),
                  "structure_source": ("string",), "source": ("string",), "deck_units": ("string",),
                  "aero_matrix": ("string",), "block_order": ("string",),
                  "generalized_coordinate": ("string",)}
MAX_HEADER_CHARS, MAX_HEADER_DEPTH = 1_048_576, 32
MAX_Q_ENTRIES = 16_777_216


@pytest.fixture(scope="module")
def good_members(tmp_path_factory):
    return members(save_table(small_table(), tmp_path_factory.mktemp("good") / "good.npz"))


def header_of(data):
    return json.loads(str(data["header"][()]))


def rehashed(data, header_text=None):
    """``data`` with ``header_text`` (default: its own) as header and the content hash
    recomputed where the arrays allow (members of a non-numeric dtype keep the old hash:
    they are refused before the hash is checked)."""
    data = dict(data)
    if header_text is not None:
        data["header"] = np.array(header_text)
    if all(np.asarray(data[n]).dtype.kind in "fiub" for n in ARRAY_NAMES if n in data):
        try:
            arrays = {n: np.asarray(data[n], dtype=float) for n in ARRAY_NAMES if n in data}
            data["content_hash"] = np.array(content_hash_of(arrays, json.loads(str(data["header"][()]))))
        except (TypeError, ValueError):
            pass
    return data


def save_npz(path, data):
    with open(path, "wb") as fh:
        np.savez(fh, **data)
    return path


def refusal(path, *words):
    """load_table(path) raises one line naming the file and every word; the message."""
    with pytest.raises(TableError) as info:
        load_table(path)
    message = str(info.value)
    assert message.startswith(f"Q table file {path}: "), message
    assert len(message.splitlines()) == 1, message
    for word in words:
        assert word in message, (word, message)
    return message


def with_header(tmp_path, good_members, name="bad.npz", **changes):
    header = header_of(good_members)
    header.update(changes)
    return save_npz(tmp_path / name, rehashed(good_members, json.dumps(header, sort_keys=True)))


def with_arrays(tmp_path, good_members, name="bad.npz", **arrays):
    return save_npz(tmp_path / name, rehashed(dict(good_members, **arrays)))


# -- header fields -----------------------------------------------------------------------------

@pytest.mark.parametrize("field, value, words", [
    # tracebacks before: dict("abc"), float("abc")
    ("metadata", "abc", ['metadata = "abc": must be a JSON object']),
    ("semichord_ref", "abc", ['semichord_ref = "abc": must be a number']),
    # taken as true before
    ("thickness", "yes", ['thickness = "yes": must be true or false']),
    ("thickness", 1, ["thickness = 1: must be true or false"]),
    # accepted before, then overflowed in the solvers
    ("semichord_ref", 1e300, ["semichord_ref = 1e+300: must be between 0.0001 and 1000 m"]),
    ("semichord_ref", 1e-9, ["semichord_ref = 1e-09: must be between 0.0001 and 1000 m"]),
    ("semichord_ref", True, ["semichord_ref = true: must be a number, not a boolean"]),
    ("method", ["piston"], ['method = ["piston"]: must be a string']),
    ("description", None, ["description = null: must be a string"]),
])
def test_header_field_of_the_wrong_type_or_range(tmp_path, good_members, field, value, words):
    refusal(with_header(tmp_path, good_members, **{field: value}), "header: ", *words)


@pytest.mark.parametrize("key, value, words", [
    ("k_interpolation", "quadratic", ['metadata.k_interpolation = "quadratic": must be one of "linear", "cubic"']),
    ("k_interpolation", 3, ["metadata.k_interpolation = 3: must be a string"]),
    ("aero_options", "n_chord=16", ['metadata.aero_options = "n_chord=16": must be a JSON object']),
    ("regime", "hypersonic", ['metadata.regime = "hypersonic"']),
    ("n_aero_points", -1, ["metadata.n_aero_points = -1: must be >= 0"]),
])
def test_metadata_key_the_code_reads_of_the_wrong_type(tmp_path, good_members, key, value, words):
    """Keys the interpolator and the table reuse read: a wrong one was accepted at load and
    failed later without naming the file (k_interpolation) or with a traceback (aero_options)."""
    header = header_of(good_members)
    header["metadata"] = {**header["metadata"], key: value}
    refusal(with_header(tmp_path, good_members, metadata=header["metadata"]), *words)


def test_header_with_a_field_missing_or_unknown(tmp_path, good_members):
    header = header_of(good_members)
    del header["units"]          # was taken as units = "" before
    path = save_npz(tmp_path / "missing.npz", rehashed(good_members, json.dumps(header)))
    refusal(path, "header: missing units")
    refusal(with_header(tmp_path, good_members, colour="red"), 'unknown field "colour"')


def test_header_text_not_strict_json(tmp_path, good_members):
    """NaN is not JSON (Python writes and reads it); a key given twice is ambiguous."""
    text = json.dumps(header_of(good_members), sort_keys=True)
    nan = text.replace('"semichord_ref": 0.5', '"semichord_ref": NaN')
    assert nan != text
    refusal(save_npz(tmp_path / "nan.npz", rehashed(good_members, nan)), "NaN is not a JSON number")
    twice = text.replace('"semichord_ref": 0.5', '"semichord_ref": 0.5, "semichord_ref": 1e300')
    refusal(save_npz(tmp_path / "twice.npz", rehashed(good_members, twice)),
            'key "semichord_ref" given twice')


def test_header_nested_too_deep_or_too_long(tmp_path, good_members):
    """100 000 levels gave a RecursionError traceback; the caps are named."""
    deep = "[" * 100_000 + "]" * 100_000
    data = dict(good_members, header=np.array(deep))
    refusal(save_npz(tmp_path / "deep.npz", data), "nested 100000 levels deep",
            f"more than the {MAX_HEADER_DEPTH}")
    header = header_of(good_members)
    header["description"] = "x" * MAX_HEADER_CHARS
    long = json.dumps(header, sort_keys=True)
    refusal(save_npz(tmp_path / "long.npz", rehashed(good_members, long)), "member header",
            f"a string of {len(long)} characters", str(MAX_HEADER_CHARS))


# -- members ------------------------------------------------------------------------------------

@pytest.mark.parametrize("member, dtype", [("Q_real", np.float16), ("Q_imag", np.float32),
                                           ("mach", np.float32), ("modal_mass", np.int64),
                                           ("natural_frequencies_hz", np.longdouble)])
def test_member_of_another_dtype(tmp_path, good_members, member, dtype):
    """Accepted before (converted to float64), though the format says float64."""
    data = rehashed(dict(good_members, **{member: good_members[member].astype(dtype)}))
    refusal(save_npz(tmp_path / "dtype.npz", data), f"member {member}: dtype",
            "expected float64")


def test_float64_of_either_byte_order_is_float64(tmp_path, good_members):
    data = dict(good_members, Q_real=good_members["Q_real"].astype(">f8"))
    table = load_table(save_npz(tmp_path / "big.npz", data))
    assert table.content_hash == small_table().content_hash


@pytest.mark.parametrize("member, value, words", [
    ("header", lambda d: np.array([str(d["header"][()])]), ["member header shape (1,): expected a scalar"]),
    ("content_hash", lambda d: np.array(str(d["content_hash"][()]).encode()),
     ["member content_hash: dtype |S64", "expected a string"]),
    ("content_hash", lambda d: np.array(str(d["content_hash"][()])[:63]),
     ["member content_hash: a string of 63 characters: expected 64"]),
])
def test_string_members_of_another_form(tmp_path, good_members, member, value, words):
    refusal(save_npz(tmp_path / "str.npz", dict(good_members, **{member: value(good_members)})), *words)


def test_a_member_the_format_does_not_have(tmp_path, good_members):
    refusal(save_npz(tmp_path / "extra.npz", dict(good_members, extra=np.ones(3))),
            "member 'extra': not a member of a Q table")


def test_a_member_twice_in_the_archive(tmp_path, good_members):
    """zipfile keeps the last of two entries of one name: which one was the table's?"""
    entries = [stored(n, npy_bytes(a)) for n, a in good_members.items()]
    entries.append(stored("mach", npy_bytes(good_members["mach"] + 0.1)))
    refusal(write_zip(tmp_path / "twice.npz", entries), "member 'mach' appears twice")


def test_a_file_larger_than_any_table_is_refused_unopened(tmp_path):
    """Above the format's limits a table file is at most about 298 MB (docs/QTABLE_FORMAT.md);
    a 400 MB (sparse) file is refused by its size, before its zip directory is read."""
    big = tmp_path / "big.npz"
    with open(big, "wb") as fh:
        fh.truncate(400_000_000)
    refusal(big, "400000000 bytes: larger than any Q table")


def npy_bytes(array=None, *, dtype="<f8", shape=None):
    """A .npy file's bytes: of ``array``, or only the header declaring ``dtype``/``shape``."""
    buf = io.BytesIO()
    if array is not None:
        np.save(buf, array)
    else:
        np.lib.format.write_array_header_1_0(buf, {"descr": dtype, "fortran_order": False,
                                                   "shape": tuple(shape)})
    return buf.getvalue()


def write_zip(path, entries):
    """A zip archive of ``entries``: (name, stored bytes, deflated (bool), uncompressed size,
    crc32) each, written field by field so that the directory may declare a size the data do
    not have (zipfile cannot write that)."""
    out, central = bytearray(), bytearray()
    for name, payload, deflated, size, crc in entries:
        name_b, method, offset = name.encode(), 8 if deflated else 0, len(out)
        out += struct.pack("<IHHHHHIIIHH", 0x04034B50, 20, 0, method, 0, 0x21, crc,
                           len(payload), size, len(name_b), 0) + name_b + payload
        central += struct.pack("<IHHHHHHIIIHHHHHII", 0x02014B50, 20, 20, 0, method, 0, 0x21,
                               crc, len(payload), size, len(name_b), 0, 0, 0, 0, 0,
                               offset) + name_b
    end = struct.pack("<IHHHHIIH", 0x06054B50, 0, 0, len(entries), len(entries), len(central),
                      len(out), 0)
    path.write_bytes(bytes(out + central + end))
    return path


def stored(name, blob):
    return (f"{name}.npy", blob, False, len(blob), zlib.crc32(blob))


def zeros_deflated(n_blocks):
    """A raw deflate stream of n_blocks × 16 MiB of zero bytes, ~16 kB per block: one block
    compressed once and repeated (each ends in a full flush, so it stands alone)."""
    c = zlib.compressobj(9, zlib.DEFLATED, -15)
    block = c.compress(bytes(1 << 24)) + c.flush(zlib.Z_FULL_FLUSH)
    return block * n_blocks + b"\x03\x00"       # + an empty final block


GIB3_BLOCKS = 192                                  # 192 × 16 MiB = 3 GiB


def bomb_entries(good, header_shape, declared):
    """The good members, with Q_real a deflated 3 GiB of zeros behind a .npy header of
    ``header_shape``, its size in the directory ``declared`` (bytes of the whole member).
    The CRC is that of the header alone: computing it over 3 GiB takes seconds, and a
    reader that gets as far as checking it has already inflated everything."""
    entries = [stored(n, npy_bytes(good[n])) for n in good if n != "Q_real"]
    head = npy_bytes(shape=header_shape)
    c = zlib.compressobj(9, zlib.DEFLATED, -15)
    payload = c.compress(head) + c.flush(zlib.Z_FULL_FLUSH) + zeros_deflated(GIB3_BLOCKS)
    entries.append(("Q_real.npy", payload, True, declared(len(head)), zlib.crc32(head)))
    return entries


@pytest.mark.parametrize("case", ["size disagrees with the header", "shape disagrees with the table"])
def test_a_3_gib_decompression_bomb_is_refused_unread(tmp_path, good_members, case):
    """A ~3 MB archive whose Q_real inflates to 3 GiB. Before: inflated (3.1 GB resident,
    94 s) into a MemoryError traceback under a 4 GB limit. Now refused from the zip directory
    and the .npy header alone: the Python heap peak (numpy's buffers included) stays small."""
    data_bytes = 3 * 2**30
    if case == "size disagrees with the header":     # header: the table's (3, 8, 2, 2)
        entries = bomb_entries(good_members, (3, 8, 2, 2), lambda head: head + data_bytes)
        words = ["member Q_real", f"{data_bytes + 128} bytes uncompressed", "implies 896"]
    else:                                            # header and directory agree on 3 GiB
        entries = bomb_entries(good_members, (data_bytes // 256, 8, 2, 2), lambda head: head + data_bytes)
        words = ["member Q_real shape (12582912, 8, 2, 2): expected (n_mach, n_k, n, n) = (3, 8, 2, 2)"]
    path = write_zip(tmp_path / "bomb.npz", entries)
    assert path.stat().st_size < 4_000_000
    with zipfile.ZipFile(path) as zf:                 # a valid archive, as declared
        assert zf.getinfo("Q_real.npy").file_size == data_bytes + 128
    tracemalloc.start()
    try:
        refusal(path, *words)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 50 * 2**20, peak


@pytest.mark.parametrize("member, shape, words", [
    ("mach", (10**8,), ["n_mach = 100000000 (from mach): must be 1 .. 1000"]),
    ("reduced_frequency", (1,), ["n_k = 1 (from reduced_frequency): must be 2 .. 1000"]),
    ("modal_mass", (2, 3), ["member modal_mass shape (2, 3): expected (n, n), square"]),
    ("modal_mass", (1000, 1000), ["Q: n_mach·n_k·n² = 3·8·1000² = 24000000 entries",
                                  f"more than the {MAX_Q_ENTRIES}"]),
])
def test_table_dimensions_are_bounded_before_reading(tmp_path, good_members, member, shape, words):
    """The members giving the table's dimensions are declared huge (or malformed); their data
    are never read, only their .npy headers: the directory declares what the headers imply
    (the archive holds the header alone, with its CRC, as if cut after it)."""
    entries = []
    for name in good_members:
        if name == member:
            head = npy_bytes(shape=shape)
            entries.append((f"{name}.npy", head, False, len(head) + 8 * math.prod(shape),
                            zlib.crc32(head)))
        else:
            entries.append(stored(name, npy_bytes(good_members[name])))
    refusal(write_zip(tmp_path / "dims.npz", entries), *words)


# -- values, and tables built in code ----------------------------------------------------------

@pytest.mark.parametrize("member, change, words", [
    # each overflowed in the interpolator or solvers (numpy warnings, then a traceback)
    ("mach", lambda a: np.array([1.2, 2.0, 1e308]), ["mach[2] = 1e+308: must be between 0 and 100"]),
    ("reduced_frequency", lambda a: np.concatenate([a[:-1], [1e308]]),
     ["reduced_frequency[7] = 1e+308: must be between 0 and 1000"]),
    ("reduced_frequency", lambda a: np.concatenate([[0.0, 1e-300], a[2:]]),
     ["reduced_frequency[1] = 1e-300: must be 0 or at least 1e-12"]),   # Im Q / k overflowed
    ("reduced_frequency", lambda a: np.concatenate([[5e-324], a[1:]]),     # the fuzz campaign's
     ["reduced_frequency[0] = 5e-324: must be 0 or at least 1e-12"]),
    ("reduced_frequency", lambda a: np.concatenate([[0.0, 1e-12, 1.0000001e-12], a[3:]]),
     ["reduced_frequency[2] = 1.0000001e-12 after 1e-12: closer than 2e-18"]),  # 1e-18 of 2
    ("Q_real", lambda a: np.full_like(a, 1e308), ["Q[0, 0, 0, 0] = (1e+308+0j): larger in magnitude than 1e+100"]),
    ("modal_damping", lambda a: np.full_like(a, 1e308), ["modal_damping[0, 0] = 1e+308: larger in magnitude"]),
])
def test_values_beyond_any_table_are_refused(tmp_path, good_members, member, change, words):
    refusal(with_arrays(tmp_path, good_members, **{member: change(good_members[member])}), *words)


def test_in_memory_tables_get_the_same_header_checks():
    """A table built in code (import, build, lowest_modes) is checked by the same schema, with
    the values shown as Python writes them."""
    from solver_core.tables import QTable

    base = small_table()
    fields = {name: getattr(base, name) for name in (
        "mach", "reduced_frequency", "Q", "modal_mass", "modal_stiffness", "modal_damping",
        "semichord_ref", "natural_frequencies_hz", "method", "thickness", "description", "metadata")}
    with pytest.raises(TableError, match="thickness = 'yes': must be true or false"):
        QTable(**{**fields, "thickness": "yes"})
    with pytest.raises(TableError, match=r"semichord_ref = 1e\+300: must be between"):
        QTable(**{**fields, "semichord_ref": 1e300})
    with pytest.raises(TableError, match=r"metadata = 'abc': must be a JSON object"):
        QTable(**{**fields, "metadata": "abc"})


# -- property: one field or member of another type --------------------------------------------

_JSON_SCALARS = {"null": st.none(), "boolean": st.booleans(),
                 "integer": st.integers(-10**20, 10**20),
                 "number": st.floats(allow_nan=False, allow_infinity=False),
                 "string": st.text(max_size=20)}
_JSON_ANY = st.recursive(st.one_of(*_JSON_SCALARS.values()),
                         lambda inner: st.lists(inner, max_size=3)
                         | st.dictionaries(st.text(max_size=5), inner, max_size=3), max_leaves=6)


def _json_kind(value):
    if isinstance(value, bool) or value is None:
        return "boolean" if isinstance(value, bool) else "null"
    return {int: "integer", float: "number", str: "string", list: "array", dict: "object"}[type(value)]


def _other_type(types):
    """A JSON value whose type is none of ``types`` ("number" admitting integers)."""
    allowed = set(types) | ({"integer"} if "number" in types else set())
    return _JSON_ANY.filter(lambda v: _json_kind(v) not in allowed)


FIELDS = list(HEADER_TYPES.items()) + [(f"metadata.{k}", t) for k, t in METADATA_TYPES.items()]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_property_one_header_field_of_another_json_type(tmp_path, good_members, data):
    name, types = data.draw(st.sampled_from(FIELDS), label="field")
    value = data.draw(_other_type(types), label="value")
    header = header_of(good_members)
    if name.startswith("metadata."):
        header["metadata"][name.split(".", 1)[1]] = value
    else:
        header[name] = value
    path = save_npz(tmp_path / "property.npz", rehashed(good_members, json.dumps(header)))
    refusal(path, f"{name} = ")


_OTHER_DTYPES = ["<f2", "<f4", "<i8", "<i4", "|u1", "|b1", "<c16", "<U3", "|S3"]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_property_one_member_of_another_dtype_or_shape(tmp_path, good_members, data):
    """Any member: another dtype (same values where they convert), or another shape (one axis
    longer or shorter, one axis more or fewer). The message names the member, or for a member
    that gives a dimension, the member it is read from."""
    name = data.draw(st.sampled_from(sorted(good_members)), label="member")
    arr = np.asarray(good_members[name])
    if data.draw(st.booleans(), label="dtype") or arr.ndim == 0:
        dtype = data.draw(st.sampled_from(_OTHER_DTYPES + ["<f8"]), label="new dtype")
        if dtype == "<f8" and arr.dtype.kind == "f" or dtype.startswith("<U") and arr.dtype.kind == "U":
            dtype = "<f4"
        with np.errstate(all="ignore"):
            new = arr.astype(dtype) if arr.dtype.kind != "U" else np.array(1.5).astype(dtype)
    else:
        shape = list(arr.shape)
        how = data.draw(st.sampled_from(["longer", "shorter", "more", "fewer"]), label="shape")
        axis = data.draw(st.integers(0, arr.ndim - 1), label="axis")
        if how == "longer":
            shape[axis] += 1
        elif how == "shorter":
            shape[axis] -= 1
        elif how == "more":
            shape.insert(axis, 1)
        else:
            shape.pop(axis)
        new = np.resize(arr, shape) if math.prod(shape) else np.zeros(shape)
    changed = dict(good_members, **{name: new})
    path = save_npz(tmp_path / "property.npz", changed if name == "content_hash" else rehashed(changed))
    message = refusal(path)
    assert name in message, (name, message)


# -- the structure: stiffness and natural frequencies -------------------------------------------

@pytest.mark.parametrize("frequencies, words", [
    ([-10.0, 14.0], ["natural_frequencies_hz[0] = -10.0: must be >= 0"]),
    ([10.0, 14.0 * 2 * math.pi], ["natural_frequencies_hz[1] = 87.96459430051421: inconsistent",
                                  "= 14 Hz"]),        # rad/s written for Hz
    ([14.0, 10.0], ["natural_frequencies_hz[0] = 14.0: inconsistent", "= 10 Hz"]),   # swapped
    ([10.0, 14.001], ["natural_frequencies_hz[1] = 14.001: inconsistent"]),
])
def test_natural_frequencies_negative_or_inconsistent(tmp_path, good_members, frequencies, words):
    """Accepted before; f_i = sqrt(K_ii/M_ii)/(2π) = 10, 14 Hz for small_table's diagonal
    matrices (M = I, K = diag(ω₁², ω₂²))."""
    refusal(with_arrays(tmp_path, good_members, natural_frequencies_hz=np.array(frequencies)), *words)


def test_natural_frequencies_within_the_tolerance_load(tmp_path, good_members):
    """1e-7 relative off (the format's tolerance is 1e-6) and a rigid-body mode stored as 0 Hz
    whose stiffness is round-off (ω² = 1e-10 of the largest: below 1e-8)."""
    path = with_arrays(tmp_path, good_members, natural_frequencies_hz=np.array([10.0 * (1 + 1e-7), 14.0]))
    assert load_table(path).natural_frequencies_hz[0] == 10.0 * (1 + 1e-7)
    n = 3
    data = dict(good_members)
    data["modal_mass"] = np.eye(n)
    data["modal_stiffness"] = np.diag([1e-10 * W2**2, W1**2, W2**2])
    data["modal_damping"] = np.zeros((n, n))
    data["natural_frequencies_hz"] = np.array([0.0, 10.0, 14.0])
    for part in ("Q_real", "Q_imag"):
        q = np.zeros(good_members[part].shape[:2] + (n, n))
        q[:, :, 1:, 1:] = good_members[part]
        data[part] = q
    assert load_table(save_npz(tmp_path / "rigid.npz", rehashed(data))).n_modes == 3


STATICALLY_UNSTABLE = "statically unstable at zero airspeed"


@pytest.mark.parametrize("stiffness, frequencies, words", [
    # before: "flutter 1331.6 m/s, divergence 658.4 m/s, converged" on such a table
    (np.diag([-W1**2, W2**2]), [10.0, 14.0], [f"modal_stiffness[0, 0] = {-W1**2!r}: negative stiffness",
                                              STATICALLY_UNSTABLE]),
    # coupled: positive diagonal, eigenvalues ω² = 3W1², −W1²
    (W1**2 * np.array([[1.0, 2.0], [2.0, 1.0]]), [10.0, 14.0],
     [f"eigenvalue ω² = {-W1**2:.6g} rad²/s²", STATICALLY_UNSTABLE]),
    # below the rigid-body round-off: ω² = −1e-6 of the largest
    (np.diag([-1e-6 * W2**2, W2**2]), [0.0, 14.0], ["modal_stiffness[0, 0]", STATICALLY_UNSTABLE]),
    # before: "converged, no flutter"
    (np.zeros((2, 2)), [0.0, 0.0], ["modal_stiffness: no elastic mode (all 2 modes have zero stiffness)"]),
    (W1**2 * np.array([[1.0, 0.5], [0.4, 1.0]]), [10.0, 14.0],
     [f"modal_stiffness[0, 1] = {0.5 * W1**2!r} but modal_stiffness[1, 0] = {0.4 * W1**2!r}: must be symmetric"]),
])
def test_statically_unstable_or_stiffness_free_structure_is_refused(tmp_path, good_members, stiffness,
                                                                    frequencies, words):
    path = with_arrays(tmp_path, good_members, modal_stiffness=stiffness,
                       natural_frequencies_hz=np.array(frequencies))
    refusal(path, *words)


def test_modal_matrices_too_small_to_compute_with(tmp_path, good_members):
    """A denormal M_ii: ω² = K_ii/M_ii overflows (it passed, then the solvers overflowed)."""
    refusal(with_arrays(tmp_path, good_members, modal_mass=np.diag([5e-324, 1.0])),
            "too large or too small to compute with")


@pytest.fixture
def unstable(tmp_path, good_members):
    return with_arrays(tmp_path, good_members, modal_stiffness=np.diag([-W1**2, W2**2]))


@pytest.mark.parametrize("argv", [
    ["flutter", "{path}", "--mach", "2", "--density", "0.5"],
    ["flutter", "{path}", "--mach", "2", "--density", "0.5", "--method", "k"],
    ["vg", "{path}", "--mach", "2", "--density", "0.5", "--csv", "{tmp}/vg.csv"],
    ["matched", "{path}", "--altitude", "10000"],
])
def test_every_cli_path_refuses_a_statically_unstable_table(unstable, tmp_path, capsys, argv):
    from solver_core.cli import main

    argv = [a.format(path=unstable, tmp=tmp_path) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and STATICALLY_UNSTABLE in err and str(unstable) in err, err
    assert not (tmp_path / "vg.csv").exists()


def test_the_monitor_solver_refuses_a_statically_unstable_table(unstable):
    from flutter_ros.table_solver import TableSolver

    with pytest.raises(TableError, match=STATICALLY_UNSTABLE):
        TableSolver(unstable)


def test_an_unstable_table_built_in_code_is_refused():
    """Imports and builds construct QTable in memory: the same check."""
    from solver_core.tables import QTable

    base = small_table()
    fields = {name: getattr(base, name) for name in (
        "mach", "reduced_frequency", "Q", "modal_mass", "modal_damping", "semichord_ref",
        "natural_frequencies_hz", "method", "thickness", "description", "metadata")}
    with pytest.raises(TableError, match=STATICALLY_UNSTABLE):
        QTable(**fields, modal_stiffness=np.diag([-W1**2, W2**2]))


def test_an_op4_import_labels_each_mode_with_its_own_frequency(tmp_path):
    """HA145B's KHH, MHH, QHHL with the 10 modes written in descending frequency order (the
    file's own order is ascending): each mode keeps f_i = sqrt(KHH_ii/MHH_ii)/(2π), computed
    here from the file's matrices, and lowest_modes keeps the lowest ones. Before, the import
    stored the sorted eigenvalues, so mode 0 (now the highest) was labelled 2.04 Hz and
    lowest_modes(3) kept the three highest modes."""
    from pyNastran.op4.op4 import read_op4, write_op4
    from reference_data import HA145B_OP4, require

    from solver_core.tables.nastran_op4 import import_op4

    raw = {name.strip(): np.asarray(getattr(m, "data", m))
           for name, m in read_op4(str(require(HA145B_OP4))).items()}
    order = np.arange(10)[::-1]
    K, M = raw["KHH"][np.ix_(order, order)], raw["MHH"][np.ix_(order, order)]
    blocks = raw["QHHL"].reshape(10, 7, 10)[order][:, :, order].reshape(10, 70)
    path = tmp_path / "reversed.op4"
    write_op4(str(path), {"KHH": (6, K), "MHH": (6, M), "QHHL": (2, blocks)}, is_binary=False,
              precision="double")
    table = import_op4(path, reduced_frequencies=[0.000001, 0.001, 0.05, 0.10, 0.20, 0.50, 1.0],
                       reference_chord=131.232)
    expected = np.sqrt(np.diag(K) / np.diag(M)) / (2 * np.pi)
    assert np.all(np.diff(expected) < 0)
    np.testing.assert_allclose(table.natural_frequencies_hz, expected, rtol=1e-12)
    kept = table.lowest_modes(3).natural_frequencies_hz
    np.testing.assert_allclose(np.sort(kept), np.sort(expected)[:3], rtol=1e-12)


def test_matched_on_a_table_too_short_in_k_is_one_line_not_a_traceback(tmp_path, capsys):
    """small_table cut at k = 0.05: at 10 Hz and b = 0.5 m the p-k roots leave the table's k
    range above V = ω b / k = 2π·10·0.5/0.05 ≈ 628 m/s, so no flutter answer can be trusted
    at Mach 1.2; ``matched`` said so by a RuntimeError traceback (found by the fuzz campaign)."""
    from test_reliability_tables import KS

    from solver_core.cli import main
    from solver_core.tables import QTable

    base, kept = small_table(), KS <= 0.05
    short = QTable(mach=base.mach, reduced_frequency=KS[kept], Q=base.Q[:, kept],
                   modal_mass=base.modal_mass, modal_stiffness=base.modal_stiffness,
                   modal_damping=base.modal_damping, semichord_ref=base.semichord_ref,
                   natural_frequencies_hz=base.natural_frequencies_hz, method="piston",
                   thickness=False)
    path = save_table(short, tmp_path / "short.npz")
    assert main(["matched", str(path), "--altitude", "5000"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and f"{path}: flutter solution failed at Mach 1.2" in err, err
    assert "not evaluated" in err


@pytest.mark.parametrize("option, values, words", [
    ("--mach", ["1.5", "4.7728916928616515e+156"], "mach[1] = 4.7728916928616515e+156: must be finite, > 1.0 and ≤ 100"),
    ("--k", ["0", "1e300"], "reduced_frequency[1] = 1e300: must be finite, ≥ 0.0 and ≤ 1000"),
])
def test_qtable_grid_values_no_table_may_hold_are_refused(tmp_path, capsys, option, values, words):
    """docs/QTABLE_FORMAT.md: a table holds Mach 0..100 and k 0..1000; a build beyond them
    overflowed in piston theory (OverflowError traceback, found by the fuzz campaign)."""
    from solver_core.cli import main
    from solver_core.resources import config_path

    other = {"--mach": ["--k", "0", "0.2"], "--k": ["--mach", "1.5"]}[option]
    argv = ["qtable", str(config_path("wings", "ha145_aluminium.yaml")), option, *values, *other,
            "--method", "piston", "--modes", "1", "--quiet", "-o", str(tmp_path / "q.npz")]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and words in err, err
    assert not (tmp_path / "q.npz").exists()


def test_an_empty_aerodynamic_matrix_name_is_refused_not_taken_as_the_default(tmp_path, capsys):
    """``--qhh ''`` named no matrix; it was read as "no --qhh" and QHHL imported (exit 0)."""
    from reference_data import HA145B_OP4, require

    from solver_core.cli import main

    out = tmp_path / "t.npz"
    argv = ["import-nastran", str(require(HA145B_OP4)), "--k", "0.000001", "0.001", "0.05", "0.10",
            "0.20", "0.50", "1.0", "--refc", "131.232", "--qhh", "", "-o", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "(--qhh) = ''" in err, err
    assert not out.exists()


@pytest.mark.parametrize("n_speeds", ["10000000", "5001", "1"])
def test_vg_speed_counts_beyond_the_documented_range_are_refused_at_once(tmp_path, capsys, n_speeds):
    """``--n-speeds 10000000`` ran p-k for hours (killed by the fuzz campaign's time limit);
    solver_core.defaults.MAX_N_SPEEDS = 5000 is the documented cap."""
    from solver_core.cli import main

    path = save_table(small_table(), tmp_path / "t.npz")
    argv = ["vg", str(path), "--mach", "2", "--density", "1.225", "--speed-range", "50", "2852",
            "--n-speeds", n_speeds, "--csv", str(tmp_path / "v.csv")]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.endswith(f"--n-speeds = {n_speeds}: must be from 2 to 5000"), err
    assert not (tmp_path / "v.csv").exists()


@pytest.mark.parametrize("method", ["pk", "k"])
@pytest.mark.parametrize("speed_range", [("4.9e-324", "516.96"), ("100", "1e300")])
def test_speed_ranges_beyond_any_flight_are_refused(tmp_path, capsys, method, speed_range):
    """A lower speed of 4.9e-324 m/s overflowed k = ω b / V (a RuntimeWarning before the
    answer, found by the fuzz campaign); solver_core.defaults.SPEED_LIMITS = (0.1, 1e5) m/s."""
    from solver_core.cli import main

    path = save_table(small_table(), tmp_path / "t.npz")
    argv = ["flutter", str(path), "--mach", "2", "--density", "0.18", "--method", method,
            "--speed-range", *speed_range]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.endswith(f"speed_range = ({speed_range[0]}, {speed_range[1]}): need 0.1 <= lo < hi "
                        "<= 100000 (m/s)"), err


@pytest.mark.parametrize("pivot", ["1.1356140709149158e+270", "-10.5", "10.0000001"])
def test_a_pitch_axis_no_wing_has_is_refused(tmp_path, capsys, pivot):
    """``aero --pivot 1.1e270`` overflowed the rigid pitch (a RuntimeWarning before the
    answer, found by the fuzz campaign); solver_core.aero.coefficients.PIVOT_RANGE."""
    from solver_core.cli import main
    from solver_core.resources import config_path

    argv = ["aero", str(config_path("wings", "ha145_aluminium.yaml")), "--mach", "2.68",
            "--method", "piston", "--k", "0.78", "--motion", "pitch", "--pivot", pivot]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.endswith(f"--pivot = {pivot}: must be a chord fraction from -10 to 10"), err


def test_aero_at_a_reduced_frequency_no_table_may_hold_is_refused(capsys):
    """``aero --k 1.8e308``: a RuntimeWarning (invalid value) before a NaN-free answer
    (found by the fuzz campaign); k at most 1000, as a Q table (docs/QTABLE_FORMAT.md)."""
    from solver_core.cli import main
    from solver_core.resources import config_path

    argv = ["aero", str(config_path("wings", "ha145_aluminium.yaml")), "--mach", "3.14",
            "--method", "piston", "--k", "1.7976931348623157e308", "--motion", "pitch"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.endswith("--k = 1.7976931348623157e308: must be at most 1000"), err


@pytest.mark.parametrize("command", ["steady", "aero"])
@pytest.mark.parametrize("option, value", [("--n-span", "100000"), ("--n-chord", "0")])
def test_mesh_overrides_keep_to_the_wing_files_aero_mesh_range(capsys, command, option, value):
    """docs/WING_SCHEMA.md: aero_mesh divisions in [1, 400]; ``steady --n-chord 2 --n-span
    100000`` (piston theory) ran past the fuzz campaign's time limit."""
    from solver_core.cli import main
    from solver_core.resources import config_path

    argv = [command, str(config_path("wings", "ha145_aluminium.yaml")), "--mach", "2",
            "--method", "piston", option, value]
    if command == "aero":
        argv += ["--k", "0.1", "--motion", "plunge"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.endswith(f"{option} = {value}: must be an integer in [1, 400]"), err


@pytest.mark.parametrize("command, option, counts", [
    ("qtable", "--aero-mesh", ("100000", "2")), ("qtable", "--aero-mesh", ("4", "0")),
    ("paper-tables", "--aero-mesh", ("401", "4")), ("paper-tables", "--struct-mesh", ("2", "1001"))])
def test_mesh_options_keep_to_the_wing_files_mesh_range(capsys, tmp_path, command, option, counts):
    """docs/WING_SCHEMA.md: aero_mesh divisions in [1, 400], structural_mesh in [1, 1000];
    ``qtable --method piston --aero-mesh 100000 2`` built 200,000 panels past the fuzz
    campaign's 10 s limit (run 5) before this bound; refused before any solve, no file left."""
    from solver_core.cli import main
    from solver_core.resources import config_path

    out = tmp_path / "q.npz"
    if command == "qtable":
        argv = ["qtable", str(config_path("wings", "ha145_aluminium.yaml")), "--mach", "1.5", "2",
                "--k", "0", "0.2", "--method", "piston", "--modes", "2", "--quiet", "-o", str(out),
                option, *counts]
    else:
        argv = ["paper-tables", option, *counts]
    assert main(argv) == 2
    high = 1000 if option == "--struct-mesh" else 400
    err = capsys.readouterr().err.strip()
    assert err.endswith(f"{option} = {' '.join(counts)}: both counts must be integers in "
                        f"[1, {high}]"), err
    assert list(tmp_path.iterdir()) == []


def test_piston_theory_keeps_its_mesh_to_the_wing_files_range():
    """The library bound, for callers past the command line (a precompute node's aero_mesh)."""
    from solver_core.aero.piston import PistonAeroModel, PistonInputError
    from solver_core.resources import config_path
    from solver_core.wing import load_wing

    wing = load_wing(config_path("wings", "ha145_aluminium.yaml"))
    with pytest.raises(PistonInputError, match=r"n_span = 401: must be an integer in \[1, 400\]"):
        PistonAeroModel(wing, n_span=401)
    with pytest.raises(PistonInputError, match=r"n_chord = 0: must be an integer in \[1, 400\]"):
        PistonAeroModel(wing, n_chord=0)
