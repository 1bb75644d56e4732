"""Fuzz cases of Q-table files (.npz, docs/QTABLE_FORMAT.md), run through ``flutter TABLE``
(and ``matched``, ``vg --csv``).

A small valid table is drawn and written by the product's own ``save_table``; then one
member or the header is changed and the ``content_hash`` member recomputed with the
product's ``content_hash_of`` (as test_reliability_tables does), so that the hash check
does not hide what follows it; or the archive itself is damaged (bytes, duplicate or huge
members, a member whose .npy header declares a huge shape, a compressed member that
inflates to 64 MB). ``expect_error`` holds the rule of docs/QTABLE_FORMAT.md a change
breaks (non-finite values, shapes, grids not increasing, mass not symmetric positive
definite, an unknown method or version, object arrays).
"""
from __future__ import annotations

import functools
import io
import json
import math
import tempfile
import warnings
import zipfile
from pathlib import Path

import numpy as np
from hypothesis import strategies as st

from fuzz_case import Case, Node
from fuzz_values import damaged

__all__ = ["npz_cases", "small_table", "table_bytes", "ARRAY_NAMES"]

ARRAY_NAMES = ("mach", "reduced_frequency", "Q_real", "Q_imag", "modal_mass", "modal_stiffness",
               "modal_damping", "natural_frequencies_hz")


def small_table(n: int, machs, ks, coupling: float, damping: float, semichord: float):
    """A valid :class:`QTable`: M = I, K = diag(ω²), Q = A/β − ik·c·I with A coupling
    neighbouring modes antisymmetrically (the closed-form pair of the solver tests, n modes)."""
    from solver_core.tables import QTable

    machs, ks = np.asarray(machs, float), np.asarray(ks, float)
    omega = 2 * np.pi * 10.0 * np.arange(1, n + 1) ** 1.5
    a = np.zeros((n, n))
    for i in range(n - 1):
        a[i, i + 1], a[i + 1, i] = coupling, -coupling
    beta = np.sqrt(np.abs(machs ** 2 - 1.0)) + 0.2
    q = (a[None, None] / beta[:, None, None, None]
         - 1j * damping * ks[None, :, None, None] * np.eye(n)[None, None])
    q = np.broadcast_to(q, (machs.size, ks.size, n, n)).copy()
    return QTable(mach=machs, reduced_frequency=ks, Q=q, modal_mass=np.eye(n),
                  modal_stiffness=np.diag(omega ** 2), modal_damping=np.zeros((n, n)),
                  semichord_ref=semichord, natural_frequencies_hz=omega / (2 * np.pi),
                  method="piston", thickness=False, description="fuzz table")


def table_bytes(table) -> bytes:
    """The bytes ``save_table`` writes for ``table``."""
    from solver_core.tables import save_table

    with tempfile.TemporaryDirectory() as tmp:
        return save_table(table, Path(tmp) / "t.npz").read_bytes()


def _members(data: bytes) -> dict:
    with np.load(io.BytesIO(data), allow_pickle=False) as archive:
        return {name: archive[name] for name in archive.files}


def _pack(members: dict, rehash: bool) -> bytes:
    from solver_core.tables.qtable import content_hash_of

    members = dict(members)
    if rehash:
        try:
            header = json.loads(str(members["header"][()]))
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", np.ComplexWarning)
                arrays = {n: np.asarray(members[n]).astype(float) for n in ARRAY_NAMES if n in members}
            members["content_hash"] = np.array(content_hash_of(arrays, header))
        except (ValueError, TypeError, KeyError, RecursionError):
            pass                      # nothing to hash it with: the stored hash stays
    buffer = io.BytesIO()
    np.savez(buffer, **members)
    return buffer.getvalue()


def _npy_with_header(shape: tuple, payload: bytes) -> bytes:
    """A .npy member whose header declares ``shape`` (float64) followed by ``payload``."""
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, {"descr": "<f8", "fortran_order": False, "shape": shape})
    return header.getvalue() + payload


@functools.lru_cache(maxsize=1)
def inflating_table() -> bytes:
    """A base table whose mach member is a deflated .npy of 64 MB of zeros (about 65 kB in
    the file); built once per process (a fraction of a second)."""
    _, data, _ = base_table(2, 0, 0)
    zeros = np.zeros(1 << 23)
    buffer = io.BytesIO()
    with zipfile.ZipFile(io.BytesIO(data)) as source, \
            zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for info in source.infolist():
            if info.filename != "mach.npy":
                archive.writestr(info.filename, source.read(info))
        archive.writestr("mach.npy", _npy_with_header(zeros.shape, zeros.tobytes()))
    return buffer.getvalue()


def _archive(entries: list) -> bytes:
    """A zip of (name, bytes) entries, duplicates allowed."""
    buffer = io.BytesIO()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")          # zipfile warns of duplicate names
        with zipfile.ZipFile(buffer, "w") as archive:
            for name, data in entries:
                archive.writestr(name, data)
    return buffer.getvalue()


#: (Mach numbers, reduced frequencies) of the base tables
GRIDS = (((1.2, 2.0, 3.0), (0.0, 0.01, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0)), ((2.0,), (0.0, 0.5)),
         ((1.5, 2.5), (0.0, 0.1, 0.3, 1.0)), ((0.0, 0.5, 0.9), (0.0, 0.05, 0.2, 1.0)),
         ((0.3,), (0.01, 0.1, 0.4, 1.0, 2.0)), ((1.2, 1.3, 1.4, 1.5), (0.0, 0.2, 0.4)))
#: (coupling, damping, semichord m) of the base tables
PHYSICS = ((0.084, 0.1, 0.5), (0.3, 0.02, 0.1), (0.02, 0.4, 0.8), (0.15, 0.15, 0.3))


@functools.lru_cache(maxsize=None)
def base_table(n: int, grid: int, physics: int):
    """(table, the bytes save_table writes for it, its members) of one of the base tables."""
    machs, ks = GRIDS[grid]
    table = small_table(n, machs, ks, *PHYSICS[physics])
    data = table_bytes(table)
    return table, data, _members(data)


@st.composite
def _member_damage(draw, members: dict) -> tuple[dict, str, str, bool]:
    """(members, label, rule broken or "", rehash) with one change."""
    how = draw(st.sampled_from(("value", "shape", "dtype", "missing", "extra", "version", "semichord",
                                "method", "header", "grid", "mass", "stiffness", "deep_metadata",
                                "long_description")))
    members = dict(members)
    header = json.loads(str(members["header"][()]))
    if how == "value":
        name = draw(st.sampled_from(ARRAY_NAMES))
        arr = members[name].astype(float).copy()
        index = draw(st.integers(0, arr.size - 1))
        value = draw(st.sampled_from((math.nan, math.inf, -math.inf, 1e308, -1e308, 0.0, -1.0, 5e-324)))
        arr.flat[index] = value
        members[name] = arr
        rule = f"{name} holds {value}: not finite" if not math.isfinite(value) else ""
        if not rule and name in ("mach", "reduced_frequency") and (np.any(arr < 0) or np.any(np.diff(arr) <= 0)):
            rule = f"{name}: must be >= 0 and strictly increasing"
        if not rule and name == "modal_mass" and np.abs(arr).max() < 1e150:
            sym = 0.5 * (arr + arr.T)
            if np.abs(arr - arr.T).max() > 1e-3 * np.abs(arr).max() or np.linalg.eigvalsh(sym).min() <= 0:
                rule = "modal_mass: must be symmetric positive definite"
        return members, f"{name}.flat[{index}] = {value}", rule, True
    if how == "shape":
        name = draw(st.sampled_from(ARRAY_NAMES))
        old = members[name].shape
        new = draw(st.sampled_from(((), (0,), (1,), (3, 1), (2, 2, 2), (7,), (1, 1, 1, 1, 1))))
        if new == old:
            new = old + (1,)
        members[name] = np.ones(new)
        return members, f"{name} shape {old} -> {new}", f"{name} shape {new}: inconsistent", True
    if how == "dtype":
        name = draw(st.sampled_from(ARRAY_NAMES))
        dtype = draw(st.sampled_from(("U4", "O", "S3", "complex128", "float32", "int64", "bool")))
        arr = members[name]
        if dtype == "O":
            members[name] = np.array([1, "x", None], dtype=object)
            rule = f"{name}: object array (would need pickle)"
        elif dtype in ("U4", "S3"):
            members[name] = arr.astype(dtype)
            rule = f"{name}: dtype {dtype}: not a float array"
        else:
            members[name] = arr.astype(dtype)
            rule = ""
        return members, f"{name} as {dtype}", rule, dtype != "O"
    if how == "missing":
        name = draw(st.sampled_from(ARRAY_NAMES + ("header", "content_hash")))
        del members[name]
        return members, f"no {name} member", f"missing {name}", name != "content_hash"
    if how == "extra":
        members["x"] = np.ones(3)
        return members, "an extra member x", "", True
    if how in ("version", "semichord", "method"):
        key = {"version": "format_version", "semichord": "semichord_ref", "method": "method"}[how]
        value = draw(st.sampled_from({
            "version": (0, 2, "1", None, 1.5, True, -1, 10 ** 30),
            "semichord": (0, -1.0, "0.5", None, math.nan, math.inf, 1e308, 5e-324, [0.5]),
            "method": ("vortex", "", 5, None, "PISTON")}[how]))
        header[key] = value
        members["header"] = np.array(json.dumps(header, sort_keys=True))
        benign = {"semichord": (1e308, 5e-324)}.get(how, ())
        rule = "" if value in benign else f"header {key} = {value!r}: not a valid value"
        return members, f"header {key} = {value!r}", rule, True
    if how == "header":
        text = draw(st.sampled_from(("{not json", "[]", "1", '"x"', "", "null", '{"format_version": 1}')))
        members["header"] = np.array(text)
        return members, f"header = {text!r}", f"header {text!r}: not a complete JSON object", True
    if how == "grid":
        change = draw(st.sampled_from(("one_k", "duplicate_k", "decreasing_mach", "negative_k")))
        ks, machs = members["reduced_frequency"].astype(float), members["mach"].astype(float)
        if change == "one_k":
            members["reduced_frequency"] = ks[:1]
            members["Q_real"], members["Q_imag"] = members["Q_real"][:, :1], members["Q_imag"][:, :1]
            return members, "a single reduced frequency", "at least two reduced frequencies", True
        if change == "duplicate_k":
            ks = ks.copy()
            ks[1] = ks[0]
            members["reduced_frequency"] = ks
            return members, "two equal reduced frequencies", "reduced_frequency strictly increasing", True
        if change == "negative_k":
            members["reduced_frequency"] = ks - ks[-1] - 1.0
            return members, "negative reduced frequencies", "reduced_frequency >= 0", True
        if machs.size < 2:
            members["mach"] = -machs - 1.0
            return members, "a negative Mach", "mach >= 0", True
        members["mach"] = machs[::-1].copy()
        return members, "Mach numbers decreasing", "mach strictly increasing", True
    if how == "mass":
        change = draw(st.sampled_from(("negative", "asymmetric", "zero")))
        m = members["modal_mass"].astype(float).copy()
        if change == "negative":
            m[0, 0] = -1.0
        elif change == "asymmetric":
            m[0, 1] = 0.5
        else:
            m[:] = 0.0
        members["modal_mass"] = m
        return members, f"modal_mass {change}", "modal_mass symmetric positive definite", True
    if how == "stiffness":
        change = draw(st.sampled_from(("negative", "zero", "frequencies")))
        if change == "frequencies":
            members["natural_frequencies_hz"] = members["natural_frequencies_hz"] * 3.0
            return members, "natural_frequencies_hz x 3 (not those of K and M)", "", True
        k = members["modal_stiffness"].astype(float).copy()
        k[0, 0] = -abs(k[0, 0]) if change == "negative" else 0.0
        members["modal_stiffness"] = k
        return members, f"modal_stiffness[0, 0] {change}", "", True
    if how == "deep_metadata":
        depth = draw(st.sampled_from((100, 5000, 100000)))
        text = json.dumps(header, sort_keys=True)
        members["header"] = np.array(text[:-1] + ', "zz": ' + "[" * depth + "]" * depth + "}")
        return members, f"header with a list nested {depth} deep", "", True
    header["description"] = "d" * draw(st.sampled_from((10 ** 5, 2 * 10 ** 6)))
    members["header"] = np.array(json.dumps(header, sort_keys=True))
    return members, f"a {len(header['description'])}-character description", "", True


@st.composite
def _archive_damage(draw, data: bytes, members: dict) -> tuple[bytes, str, str]:
    how = draw(st.sampled_from(("bytes", "duplicate", "huge_shape", "not_npz", "npy", "bytes", "duplicate",
                                "huge_shape", "not_npz", "npy", "inflate")))
    if how == "bytes":
        new, label = draw(damaged(data))
        return new, label, ""
    if how == "duplicate":
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            entries = [(i.filename, archive.read(i)) for i in archive.infolist()]
        fake = io.BytesIO()
        np.save(fake, np.full(members["mach"].shape, 9.0))
        return _archive(entries + [("mach.npy", fake.getvalue())]), "mach.npy twice in the zip", ""
    if how == "huge_shape":
        name = draw(st.sampled_from(ARRAY_NAMES))
        shape = draw(st.sampled_from(((10 ** 9,), (10 ** 5, 10 ** 5), (2 ** 62,), (10 ** 7,))))
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            entries = [(i.filename, archive.read(i)) for i in archive.infolist() if i.filename != f"{name}.npy"]
        member = _npy_with_header(shape, b"\x00" * 64)
        return (_archive(entries + [(f"{name}.npy", member)]), f"{name}.npy declares shape {shape}",
                f"{name}: declared shape {shape} without the data")
    if how == "inflate":
        return inflating_table(), "mach.npy inflates to 64 MB of zeros (base table 2, 0, 0)", \
            "mach: 2^23 values, not the table's grid"
    if how == "not_npz":
        text = draw(st.sampled_from((b"", b"hello\n", b"PK\x03\x04garbage", b"\x93NUMPY", b"{}")))
        return text, f"the file is {text!r}", "not a Q table"
    single = io.BytesIO()
    np.save(single, np.ones(4))
    return single.getvalue(), "a single .npy array", "not a Q table (a single array)"


@st.composite
def npz_cases(draw) -> Case:
    """A Q table (valid or damaged) and ``flutter``/``matched``/``vg`` on it."""
    table, data, members = base_table(draw(st.integers(2, 4)), draw(st.integers(0, len(GRIDS) - 1)),
                                      draw(st.integers(0, len(PHYSICS) - 1)))
    mode = draw(st.sampled_from(("member", "valid", "member", "archive", "member")))
    label, broken = "valid table", ""
    if mode == "member":
        changed, label, broken, rehash = draw(_member_damage(members))
        data = _pack(changed, rehash)
    elif mode == "archive":
        data, label, broken = draw(_archive_damage(data, members))
    name = draw(st.sampled_from(("t.npz", "t.npz", "T.NPZ", "table")))
    path = f"../in/{name}"
    machs = table.mach.tolist()
    mach = draw(st.sampled_from(machs))
    if len(machs) > 1 and draw(st.booleans()):
        mach = 0.5 * (machs[0] + machs[1])
    density = draw(st.sampled_from((0.3, 1.2256, 0.05)))
    command = draw(st.sampled_from(("flutter", "flutter", "flutter", "flutter_k", "matched", "vg")))
    if command.startswith("flutter"):
        argv = ["flutter", path, "--mach", repr(mach), "--density", repr(density), "--json"]
        if command == "flutter_k":
            argv += ["--method", "k"]
        check, params, outputs = "flutter", {}, []
    elif command == "matched":
        argv = ["matched", path, "--altitude", draw(st.sampled_from(("0", "5000", "12000"))), "--json"]
        check, params, outputs = "matched", {}, []
    else:
        argv = ["vg", path, "--mach", repr(mach), "--density", repr(density), "--csv", "vg.csv",
                "--n-speeds", "12"]
        check, params, outputs = "vg", {"csv": "vg.csv"}, ["vg.csv"]
    return Case(kind="npz", label=label, argv=argv, nodes=[Node(f"in/{name}", data=data)], check=check,
                params=params, expect_error=broken, outputs=outputs)
