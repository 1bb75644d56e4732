"""Fuzz cases of Nastran OUTPUT4 files, run through ``import-nastran FILE.op4 ... -o OUT.npz``.

A valid ASCII OUTPUT4 file is drawn (KHH, MHH, optionally BHH, and QHHL for a grid of
Mach numbers and reduced frequencies of a small modal model; or the bundled HA145B file),
then damaged: a header number (columns, rows, form, type) changed or made huge, a column
record made inconsistent, a value replaced by a hostile text, a matrix made physically
impossible (mass not positive definite, non-finite entries) or left out, the k/Mach lists
of the command line made inconsistent with the file, or the bytes damaged.
"""
from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from fuzz_case import Case, Node
from fuzz_values import damaged

__all__ = ["op4_cases", "op4_text", "modal_matrices", "TINY_OP4", "TINY_OP4_ARGS"]

HOSTILE_VALUES = ("NaN", "Inf", "-Inf", "1.0E+999", "ABCDEFGHIJ", "1.0D+02", "", "1.0E-999",
                  "--1.0E+00", "1.0E+0A", "9" * 30)


def _matrix_block(name: str, matrix: np.ndarray, form: int) -> list:
    """ASCII OUTPUT4 lines of one matrix (columns stored whole, 5 values of E16.9 a line)."""
    complex_ = np.iscomplexobj(matrix)
    nrows, ncols = matrix.shape
    lines = [f"{ncols:8d}{nrows:8d}{form:8d}{4 if complex_ else 2:8d}{name:<8s}1P,5E16.9"]
    for j in range(ncols):
        column = matrix[:, j]
        words = np.column_stack([column.real, column.imag]).ravel() if complex_ else column
        lines.append(f"{j + 1:8d}{1:8d}{words.size:8d}")
        for start in range(0, words.size, 5):
            lines.append("".join(f"{v:16.9E}" for v in words[start:start + 5]))
    lines.append(f"{ncols + 1:8d}{1:8d}{1:8d}")
    lines.append(f"{1.0:16.9E}")
    return lines


def op4_text(matrices: dict) -> bytes:
    """An ASCII OUTPUT4 file of ``matrices`` (name -> 2-D array; complex for QHH/QHHL)."""
    lines = []
    for name, matrix in matrices.items():
        form = 6 if name in ("KHH", "MHH") and np.allclose(matrix, matrix.T) else 2
        lines += _matrix_block(name, np.asarray(matrix), form)
    return ("\n".join(lines) + "\n").encode()


@st.composite
def modal_matrices(draw) -> tuple[dict, list, list]:
    """({KHH, MHH, [BHH], QHHL}, k list, Mach list) of a small modal model (lbf-in-s)."""
    n = draw(st.integers(2, 5))
    masses = np.array([draw(st.floats(0.5, 50.0)) for _ in range(n)])
    freqs = np.cumsum([draw(st.floats(5.0, 200.0)) for _ in range(n)])
    stiff = (2 * np.pi * freqs) ** 2 * masses
    n_k = draw(st.integers(2, 6))
    ks = sorted({round(draw(st.floats(0.001, 2.0)), 4) for _ in range(n_k)} | {0.001})
    if len(ks) < 2:
        ks.append(ks[-1] + 0.5)
    machs = sorted({draw(st.sampled_from((0.0, 0.5, 0.8, 1.2, 2.0))) for _ in range(draw(st.integers(1, 3)))})
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    q0 = rng.normal(size=(n, n)) * stiff.mean() * 1e-3
    q1 = rng.normal(size=(n, n)) * stiff.mean() * 1e-4
    blocks = [q0 + 1j * k * q1 for _ in machs for k in ks]
    mats = {"KHH": np.diag(stiff), "MHH": np.diag(masses)}
    if draw(st.booleans()):
        mats["BHH"] = np.diag(masses * 0.01)
    mats["QHHL"] = np.hstack(blocks)
    return mats, ks, machs


def _args(ks, machs, refc: str = "10.0") -> list:
    return ["--k", *[repr(float(k)) for k in ks], "--mach", *[repr(float(m)) for m in machs], "--refc", refc]


@st.composite
def _matrix_damage(draw, mats: dict, ks: list, machs: list) -> tuple[dict, list, str, str]:
    """(matrices, argv tail, label, rule broken or "")."""
    how = draw(st.sampled_from(("nan", "mass", "missing", "asym", "negative_k", "zero_mass", "huge",
                                "k_count", "refc", "k_order", "mach_count", "rename")))
    mats = {k: v.copy() for k, v in mats.items()}
    tail = _args(ks, machs)
    if how == "nan":
        name = draw(st.sampled_from(sorted(mats)))
        value = draw(st.sampled_from((np.nan, np.inf, -np.inf)))
        mats[name].flat[draw(st.integers(0, mats[name].size - 1))] = value
        return mats, tail, f"{name} entry = {value}", f"{name} holds {value}: not finite"
    if how == "mass":
        mats["MHH"][0, 0] = -abs(mats["MHH"][0, 0])
        return mats, tail, "MHH[0, 0] < 0", "MHH not positive definite"
    if how == "zero_mass":
        mats["MHH"][:] = 0.0
        return mats, tail, "MHH = 0", "MHH not positive definite"
    if how == "missing":
        name = draw(st.sampled_from(("KHH", "MHH", "QHHL")))
        del mats[name]
        return mats, tail, f"no {name}", f"no {name} matrix"
    if how == "asym":
        mats["KHH"][0, 1] = mats["KHH"][0, 0]
        return mats, tail, "KHH not symmetric", "KHH not symmetric"
    if how == "negative_k":
        mats["KHH"][0, 0] = -abs(mats["KHH"][0, 0])
        return mats, tail, "KHH[0, 0] < 0 (statically unstable)", ""
    if how == "huge":
        mats["KHH"] = mats["KHH"] * (1e300 / np.abs(mats["KHH"]).max())
        return mats, tail, "KHH scaled to a largest entry of 1e300", ""
    if how == "k_count":
        extra = draw(st.sampled_from(("more", "fewer")))
        new = ks + [ks[-1] + 1.0] if extra == "more" else ks[:-1]
        return mats, _args(new, machs), f"--k with {len(new)} values for {len(ks)}", "--k count differs from the file's blocks"
    if how == "refc":
        value = draw(st.sampled_from(("0", "-10", "nan", "inf", "1e-320", "1e308")))
        rule = f"--refc {value}: must be a finite length > 0" if value in ("0", "-10", "nan", "inf") else ""
        return mats, _args(ks, machs, value), f"--refc {value}", rule
    if how == "k_order":
        if len(ks) < 2:
            return mats, tail, "one k", ""
        new = list(reversed(ks))
        return mats, _args(new, machs), "--k in decreasing order", "reduced frequencies must increase"
    if how == "mach_count":
        new = machs + [machs[-1] + 1.0]
        return mats, _args(ks, new), f"--mach with {len(new)} values for {len(machs)}", "--mach count differs from the file's blocks"
    mats["QHH"] = mats.pop("QHHL")
    return mats, tail, "the aerodynamic matrix named QHH", ""


@st.composite
def _text_damage(draw, text: bytes) -> tuple[bytes, str, str]:
    how = draw(st.sampled_from(("value", "header", "column", "bytes", "binary", "end")))
    lines = text.decode().split("\n")
    headers = [i for i, line in enumerate(lines) if len(line) >= 40 and line[32:40].strip().isalpha()]
    if how == "value":
        rows = [i for i, line in enumerate(lines) if len(line) >= 16 and i not in headers and "E" in line]
        i = draw(st.sampled_from(rows))
        value = draw(st.sampled_from(HOSTILE_VALUES))
        lines[i] = value.rjust(16) + lines[i][16:]
        return "\n".join(lines).encode(), f"line {i + 1}: first value -> {value[:20]!r}", ""
    if how == "header":
        i = draw(st.sampled_from(headers))
        field = draw(st.integers(0, 3))
        value = draw(st.sampled_from((999999999, 0, -5, 7, 100000, 2**31)))
        line = lines[i]
        lines[i] = line[:8 * field] + f"{value:8d}"[-8:] + line[8 * field + 8:]
        what = ("columns", "rows", "form", "type")[field]
        return "\n".join(lines).encode(), f"header of {line[32:40].strip()}: {what} = {value}", ""
    if how == "column":
        records = [i for i, line in enumerate(lines) if len(line) == 24 and line.replace(" ", "").lstrip("-").isdigit()]
        i = draw(st.sampled_from(records))
        field = draw(st.integers(0, 2))
        value = draw(st.sampled_from((999999999, 0, -1, 50)))
        lines[i] = lines[i][:8 * field] + f"{value:8d}"[-8:] + lines[i][8 * field + 8:]
        return "\n".join(lines).encode(), f"column record line {i + 1}: field {field + 1} = {value}", ""
    if how == "binary":
        junk = draw(st.binary(min_size=0, max_size=400))
        return junk, f"{len(junk)} random bytes", "not an OUTPUT4 file" if len(junk) < 8 else ""
    if how == "end":
        return text.rsplit(b"\n", 3)[0] + b"\n", "last end-of-matrix record cut", ""
    data, label = draw(damaged(text))
    return data, label, ""


#: the bundled HA145B file's MKAERO list and reference chord (docs/QTABLE_FORMAT.md)
BUNDLED_ARGS = ["--k", "0.000001", "0.001", "0.05", "0.1", "0.2", "0.5", "1.0", "--refc", "131.232",
                "--mach", "0"]


@st.composite
def op4_cases(draw) -> Case:
    """An OUTPUT4 file (valid or damaged) and ``import-nastran`` of it."""
    from solver_core.resources import data_path

    mats, ks, machs = draw(modal_matrices())
    bundled = draw(st.integers(0, 9)) == 0
    tail = BUNDLED_ARGS if bundled else _args(ks, machs)
    mode = draw(st.sampled_from(("matrix", "valid", "text", "matrix", "text")))
    label, broken = "valid OUTPUT4", ""
    if bundled:
        text = data_path("nastran", "ha145b_bah_wing", "ha145b.op4").read_bytes()
        label = "bundled ha145b.op4"
    else:
        if mode == "matrix":
            mats, tail, label, broken = draw(_matrix_damage(mats, ks, machs))
        text = op4_text(mats)
    if mode == "text":
        text, how, rule = draw(_text_damage(text))
        label, broken = f"{label}; {how}", rule
    name = draw(st.sampled_from(("in.op4", "in.op4", "IN.OP4", "in.dat")))
    argv = ["import-nastran", f"../in/{name}", *tail, "-o", "out.npz"]
    return Case(kind="op4", label=label, argv=argv, nodes=[Node(f"in/{name}", data=text)],
                check="table", params={"table": "out.npz"}, expect_error=broken, outputs=["out.npz"])


def _tiny():
    stiff = (2 * np.pi * np.array([10.0, 25.0])) ** 2
    q = np.array([[0.0, 50.0], [-50.0, 0.0]])
    mats = {"KHH": np.diag(stiff), "MHH": np.eye(2),
            "QHHL": np.hstack([q - 1j * k * 20.0 * np.eye(2) for k in (0.0, 0.1, 0.5)])}
    return op4_text(mats)


#: A fixed small valid OUTPUT4 file and the import-nastran options that fit it (Mach 0).
TINY_OP4 = _tiny()
TINY_OP4_ARGS = ["--k", "0.0", "0.1", "0.5", "--refc", "10.0", "--mach", "0"]
