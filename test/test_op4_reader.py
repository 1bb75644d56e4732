"""OUTPUT4 files read exactly or refused (issue 15, "Hostile and absurd input").

Every number of an OP4 file is the double nearest to its text (Fortran forms included) or the
file is refused naming the file, line, matrix, row, column and text; the structure (headers,
word counts, rows) is checked before anything is allocated; the import's options and the
matrices have physical ranges. Mutations start from the shipped HA145B file (real Nastran
output, dense, 1P,5E16.9); the sparse and binary layouts are written here by a writer of the
test's own, from the layout documented in solver_core/tables/op4_reader.py.
"""
import math
import os
import re
import struct
import warnings
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
from hypothesis import HealthCheck, event, given, settings, strategies as st
from reference_data import HA145B_OP4, require

from solver_core.cli import main
from solver_core.tables import TableError
from solver_core.tables.nastran_op4 import MAX_FREQUENCY_HZ, import_op4
from solver_core.tables.op4_reader import MAX_ENTRIES, read_op4
from solver_core.units import INCH, LBF

K_LIST = [0.000001, 0.001, 0.05, 0.10, 0.20, 0.50, 1.0]   # MKAERO1 of the deck (its README)
REFC_IN = 131.232
ENERGY = LBF * INCH                                       # lbf·in -> N·m
KHH_11_LINE = 3            # the file's line 3 holds KHH(1,1) = 1.336571171E+03, one 16-column field


@pytest.fixture(scope="module")
def lines():
    return require(HA145B_OP4).read_text().splitlines()


def with_line(tmp_path, lines, number, text, name="m.op4") -> Path:
    """The shipped file with its line ``number`` (1-based) replaced by ``text``."""
    out = list(lines)
    out[number - 1] = text
    path = tmp_path / name
    path.write_text("\n".join(out) + "\n")
    return path


def imported(path):
    return import_op4(path, reduced_frequencies=K_LIST, reference_chord=REFC_IN, mach=[0.0])


# --- numbers -------------------------------------------------------------------------------

@pytest.mark.parametrize("text, value", [
    (" 1.336571171+03", 1336.571171),        # Fortran: exponent without E (valid output)
    (" 1.336571171-03", 0.001336571171),
    (" 1.336571171D+03", 1336.571171),       # double-precision exponent letter
    ("1.3365711710D+03", 1336.571171),       # the full 16 columns
    (" .1336571171E+04", 1336.571171),
    ("  1.336571171E+0", 1.336571171),
    ("   1.336571171E3", 1336.571171),
])
def test_fortran_forms_are_read_exactly(tmp_path, lines, text, value):
    path = with_line(tmp_path, lines, KHH_11_LINE, text)
    # the reference is the text itself; pyNastran 1.4.1 read the first two (no letter E) as 0.0
    assert imported(path).modal_stiffness[0, 0] == pytest.approx(value * ENERGY, rel=1e-15)


@pytest.mark.parametrize("text, reason", [
    ("             NaN", "not a real number"),           # pyNastran: 0.0, and a table was written
    ("        Infinity", "not a real number"),
    ("       -Infinity", "not a real number"),
    ("             inf", "not a real number"),
    (" 1.000000000E+999", "17 characters where 1 field of 16"),   # pyNastran: cut to 1e99
    (" 1.00000000E+999", "beyond the range of a double"),
    ("     1336.571171", "has no exponent"),   # 1P,E16.9 would read it as 133.6571171
    (" 1.33657 171E+03", "not a real number"),
    ("    1.336571171E3", "17 characters where 1 field of 16"),
    ("", "0 characters where 1 field of 16"),
])
def test_bad_number_fields_are_refused_naming_matrix_row_column_and_text(tmp_path, lines, text, reason):
    path = with_line(tmp_path, lines, KHH_11_LINE, text)
    with pytest.raises(TableError) as info:
        imported(path)
    message = str(info.value)
    assert str(path) in message and "line 3" in message and reason in message
    if "characters" not in reason:
        assert f"matrix KHH row 1 column 1 = {text.strip()}:" in message


def test_a_huge_value_is_read_exactly_and_then_refused_as_no_modal_matrix(tmp_path, lines):
    path = with_line(tmp_path, lines, KHH_11_LINE, " 1.000000000+300")
    assert read_op4(path)["KHH"][0, 0] == 1e300                   # pyNastran: 0.0
    with pytest.raises(TableError, match=r"KHH row 1 column 1: \|entry\| = 1\.130e\+299 N·m in SI: "
                                         r"beyond 1e\+30"):
        imported(path)


def test_a_complex_entry_names_its_part(tmp_path, lines):
    # line 49 is the first data line of QHHL: entry (1, 1) real, (1, 1) imaginary, (2, 1) ...
    bad = lines[48][:16] + "             NaN" + lines[48][32:]
    with pytest.raises(TableError, match=r"line 49: matrix QHHL row 1 column 1 \(imaginary part\) = NaN"):
        imported(with_line(tmp_path, lines, 49, bad))


# --- structure -----------------------------------------------------------------------------

@pytest.mark.parametrize("number, text, match", [
    (1, "  100000  100000       6       2KHH     1P,5E16.9", r"100000 × 100000 entries: more than"),
    (1, "      10      10       6       7KHH     1P,5E16.9", r"type = 7: must be 1-4"),
    (1, "      10      10       3       2KHH     1P,5E16.9", r"form = 3: not supported"),
    (1, "      10      10       6       2KHH     1P,5F16.9", r"number format 1P,5F16.9"),
    (1, "      10      10       6       2KHH", r"number format \(none\)"),
    (1, "root:x:0:0:root:/root:/bin/bash", r"line 1: not an OUTPUT4 matrix header"),
    (4, "       1       1       1", r"line 4: matrix KHH row 1 column 1: given twice"),
    (4, "       2      11       1", r"line 4: matrix KHH column 2: rows 11 to 11: outside its 10 rows"),
    (6, "       1       3       1", r"line 6: matrix KHH: column 1 after column 2"),
    (4, "       2       2     1.0", r"line 4: not a column header"),
    (2, "       1       1       2", r"line 3: 16 characters where 2 fields of 16"),
    (48, "       1       1      21", r"line 48: matrix QHHL: 21 numbers: a complex matrix needs"),
])
def test_structure_errors_are_refused_with_the_line(tmp_path, lines, number, text, match):
    # the huge header used to be allocated (1e10 doubles, 80 GB) before anything was read
    with pytest.raises(TableError, match=match) as info:
        imported(with_line(tmp_path, lines, number, text))
    assert "/bin/bash" not in str(info.value)        # a foreign file's text is never echoed


def test_a_file_cut_short_or_empty_is_refused(tmp_path, lines):
    cut = tmp_path / "cut.op4"
    cut.write_text("\n".join(lines[:30]) + "\n")
    with pytest.raises(TableError, match=r"cut.op4'?: ends after line 30, inside matrix MHH"):
        imported(cut)
    empty = tmp_path / "empty.op4"
    empty.write_text("\n\n")
    with pytest.raises(TableError, match=r"empty: no OUTPUT4 matrix"):
        imported(empty)
    latin = tmp_path / "latin.op4"
    latin.write_bytes("\n".join(lines[:2]).encode() + b"\n \xe91.336571171E+03\n")
    with pytest.raises(TableError, match=r"line 3: not ASCII text"):
        imported(latin)


def test_a_directory_a_device_and_a_fifo_say_what_they_are(tmp_path):
    with pytest.raises(TableError, match=r"is a directory"):
        imported(tmp_path)
    with pytest.raises(TableError, match=r"is a character device"):
        imported(os.devnull)
    fifo = tmp_path / "pipe.op4"
    os.mkfifo(fifo)
    with pytest.raises(TableError, match=r"is a FIFO"):    # never opened: reading it would block
        imported(fifo)
    with pytest.raises(TableError, match=r"Nastran OUTPUT4 file '.*absent.op4': not found"):
        imported(tmp_path / "absent.op4")


# --- the layouts Nastran also writes: sparse ASCII, binary ---------------------------------

def ascii_header(name, A, bigmat=False, fmt="1P,3E23.16"):
    ntype = 4 if np.iscomplexobj(A) else 2
    rows = -A.shape[0] if bigmat else A.shape[0]
    return f"{A.shape[1]:8d}{rows:8d}{2:8d}{ntype:8d}{name:<8s}{fmt}"


def numbers_of(values):
    if np.iscomplexobj(values):
        return [v for z in values for v in (z.real, z.imag)]
    return list(values)


def ascii_lines(numbers, per_line=3, width=23):
    texts = [f"{v:{width}.16E}" for v in numbers]
    return ["".join(texts[i:i + per_line]) for i in range(0, len(texts), per_line)]


def runs(column):
    """(first row, values) of the runs of consecutive non-zero entries of a column (1-based)."""
    out, start = [], None
    for i, v in enumerate(list(column) + [0]):
        if v != 0 and start is None:
            start = i
        elif v == 0 and start is not None:
            out.append((start + 1, column[start:i]))
            start = None
    return out


def ascii_sparse(name, A, bigmat=False):
    """OUTPUT4 FORMATTED sparse layout (double precision: 2 words a number)."""
    lines = [ascii_header(name, A, bigmat)]
    words_per_entry = 4 if np.iscomplexobj(A) else 2
    for j in range(A.shape[1]):
        strings = runs(A[:, j])
        if not strings:
            continue
        head = 2 if bigmat else 1
        nw = sum(head + words_per_entry * len(v) for _, v in strings)
        lines.append(f"{j + 1:8d}{0:8d}{nw:8d}")
        for first, values in strings:
            words = words_per_entry * len(values)
            lines.append(f"{words + 1:8d}{first:8d}" if bigmat else f"{first + 65536 * (words + 1):8d}")
            lines += ascii_lines(numbers_of(values))
    lines += [f"{A.shape[1] + 1:8d}{1:8d}{1:8d}", f"{1.0:23.16E}"]
    return lines


def record(payload, endian="<"):
    return struct.pack(endian + "i", len(payload)) + payload + struct.pack(endian + "i", len(payload))


def binary(name, A, endian="<", sparse=False, single=False):
    """OUTPUT4 binary layout: Fortran records, 4-byte integers."""
    cplx = np.iscomplexobj(A)
    ntype = (3 if single else 4) if cplx else (1 if single else 2)
    dtype = np.dtype(endian + ("f4" if single else "f8"))
    word = 1 if single else 2
    out = record(struct.pack(endian + "4i", A.shape[1], A.shape[0], 2, ntype) + f"{name:<8s}".encode(),
                 endian)
    for j in range(A.shape[1]):
        strings = runs(A[:, j])
        if not strings:
            continue
        if not sparse:
            first, last = strings[0][0], strings[-1][0] + len(strings[-1][1]) - 1
            data = np.array(numbers_of(A[first - 1:last, j]), dtype=dtype).tobytes()
            out += record(struct.pack(endian + "3i", j + 1, first, len(data) // 4) + data, endian)
            continue
        body = b""
        for first, values in strings:
            data = np.array(numbers_of(values), dtype=dtype).tobytes()
            body += struct.pack(endian + "i", first + 65536 * (len(data) // 4 + 1)) + data
        out += record(struct.pack(endian + "3i", j + 1, 0, len(body) // 4) + body, endian)
    out += record(struct.pack(endian + "3i", A.shape[1] + 1, 1, word) + np.ones(1, dtype).tobytes(),
                  endian)
    return out


def example(complex_=False, rows=7, cols=5):
    rng = np.random.default_rng(15)
    A = rng.normal(size=(rows, cols)) * 10.0 ** rng.integers(-30, 30, size=(rows, cols))
    if complex_:
        A = A + 1j * rng.normal(size=(rows, cols))
    A[2:4, 1] = 0.0                  # a gap inside a column: two strings
    A[:, 3] = 0.0                    # a null column: not written
    return A


@pytest.mark.parametrize("complex_", [False, True])
@pytest.mark.parametrize("bigmat", [False, True])
def test_sparse_ascii_is_read_exactly(tmp_path, complex_, bigmat):
    A = example(complex_)
    path = tmp_path / "sparse.op4"
    path.write_text("\n".join(ascii_sparse("QHH", A, bigmat)) + "\n")
    np.testing.assert_array_equal(read_op4(path)["QHH"], A)       # 17 digits: exact round trip


def test_sparse_counts_that_do_not_add_up_are_refused(tmp_path):
    lines = ascii_sparse("KHH", example())
    lines[1] = lines[1][:16] + f"{int(lines[1][16:24]) + 3:8d}"     # NW 3 words more than written
    path = tmp_path / "counts.op4"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(TableError, match=r"line \d+: matrix KHH column 1: (not a string header|a string)"):
        read_op4(path)


@pytest.mark.parametrize("complex_", [False, True])
@pytest.mark.parametrize("endian", ["<", ">"])
@pytest.mark.parametrize("sparse", [False, True])
def test_binary_is_read_exactly(tmp_path, complex_, endian, sparse):
    A = example(complex_)
    path = tmp_path / "b.op4"
    path.write_bytes(binary("MHH", A, endian, sparse))
    np.testing.assert_array_equal(read_op4(path)["MHH"], A)
    single = np.round(example(complex_), 3).astype(np.complex64 if complex_ else np.float32)
    path.write_bytes(binary("MHH", single, endian, sparse, single=True))
    np.testing.assert_array_equal(read_op4(path)["MHH"], single.astype(complex if complex_ else float))


def test_binary_nan_cut_records_and_huge_headers_are_refused(tmp_path):
    A = example()
    A[4, 2] = np.nan
    path = tmp_path / "b.op4"
    path.write_bytes(binary("KHH", A))
    with pytest.raises(TableError, match=r"byte \d+: matrix KHH row 5 column 3 = nan: not finite"):
        read_op4(path)
    good = binary("KHH", example())
    path.write_bytes(good[:-5])
    with pytest.raises(TableError, match=r"record length \d+: beyond the end of the file"):
        read_op4(path)
    path.write_bytes(record(struct.pack("<4i", 10**6, 10**6, 2, 2) + b"KHH     ") + good[32:])
    with pytest.raises(TableError, match=rf"1000000 × 1000000 entries: more than the {MAX_ENTRIES}"):
        read_op4(path)


# --- the import: options and physical consistency ------------------------------------------

def run_cli(capsys, tmp_path, *options):
    out = tmp_path / "t.npz"
    argv = ["import-nastran", str(require(HA145B_OP4)), *options, "-o", str(out)]
    code = main(argv)
    return code, capsys.readouterr().err, out


BASE = ["--k", *map(str, K_LIST), "--mach", "0"]


@pytest.mark.parametrize("options, message", [
    (BASE + ["--refc", "1e308"], "reference chord REFC (--refc) = 1e308: must be within 0.0393701 and "
                                 "39370.1 in (1 mm to 1 km)"),
    (BASE + ["--refc", "0.0"], "reference chord REFC (--refc) = 0.0:"),
    (BASE + ["--semichord", "1e-9"], "semichord (--semichord) = 1e-9:"),
    (BASE + ["--refc", "1312.32", "--units", "N-m-s"], "reference chord REFC (--refc) = 1312.32: must "
                                                         "be within 0.001 and 1000 m (1 mm to 1 km)"),
    (["--k", *map(str, K_LIST[:-1]), "1e5", "--mach", "0", "--refc", "131.232"],
     "reduced frequency k[6] (--k) = 1e5: must be within 0 and 100"),
    (["--k", *map(str, K_LIST), "--mach", "10.0000000001", "--refc", "131.232"],
     "Mach number [0] (--mach) = 10.0000000001: must be within 0 and 10"),
])
def test_options_out_of_their_physical_range_are_one_line_errors_quoting_the_text(
        capsys, tmp_path, options, message):
    # before: all accepted and a table written (1e308 then overflowed in `flutter --method k`)
    code, err, out = run_cli(capsys, tmp_path, *options)
    assert code == 2 and not out.exists()
    assert len(err.strip().splitlines()) == 1
    assert err.startswith(f"flutter-core import-nastran: error: {message}")


@pytest.mark.parametrize("option, text", [("--refc", "nan"), ("--refc", "inf"), ("--refc", "1e999"),
                                          ("--k", "nan"), ("--mach", "1_0")])
def test_options_that_are_not_numbers_are_refused_by_the_parser(capsys, tmp_path, option, text):
    options = {"--refc": BASE + ["--refc", text], "--k": ["--k", text, "--refc", "131.232"],
               "--mach": BASE[:-2] + ["--mach", text, "--refc", "131.232"]}[option]
    with pytest.raises(SystemExit) as info:
        run_cli(capsys, tmp_path, *options)
    err = capsys.readouterr().err
    assert info.value.code == 2 and f"argument {option}: {text!r}:" in err.splitlines()[-1]


def scaled(lines, name, row, col, factor):
    """Lines with the dense entry (row, col) of matrix ``name`` (1-based) times ``factor``."""
    out = list(lines)
    start = next(i for i, line in enumerate(out) if line[32:40].strip() == name)
    i = start + 1
    while True:
        icol, irow, nw = (int(out[i][8 * k:8 * k + 8]) for k in range(3))
        if icol == col:
            index = row - irow
            line, k = i + 1 + index // 5, index % 5
            value = float(out[line][16 * k:16 * k + 16]) * factor
            out[line] = out[line][:16 * k] + f"{value:16.9E}" + out[line][16 * k + 16:]
            return out
        i += 1 + math.ceil(nw / 5)


def test_a_file_with_an_off_diagonal_mhh_entry_is_refused_as_not_symmetric(tmp_path, lines):
    # MHH(2, 1) = 0 in the file: give column 1 a second entry (row 2) that column 2 does not have
    out = list(lines)
    i = out.index(next(line for line in out if line[32:40].strip() == "MHH")) + 1
    out[i] = "       1       1       2"
    out[i + 1] = out[i + 1] + " 1.000000000E+00"
    path = tmp_path / "asym.op4"
    path.write_text("\n".join(out) + "\n")
    with pytest.raises(TableError, match=r"MHH is not symmetric: row 1 column 2 = 0\.0, row 2 column 1 = 1\.0"):
        imported(path)


def test_negative_stiffness_and_absurd_frequencies_are_refused(tmp_path, lines):
    path = tmp_path / "neg.op4"
    path.write_text("\n".join(scaled(lines, "KHH", 3, 3, -1.0)) + "\n")
    # KHH(3,3) = -1.481503779E+04 lbf·in = -1673.87 N·m (× 4.448222 N × 0.0254 m): refused by
    # the structure check every table gets, naming the file
    with pytest.raises(TableError, match=r"neg\.op4.*modal_stiffness\[2, 2\] = -1673\.87.*statically "
                                         r"unstable at zero airspeed"):
        imported(path)
    # MHH(1,1) times 1e-12: f1 = sqrt(1.336571171E+03 / 8.160929680E-12) / 2π = 2.03679e6 Hz
    path.write_text("\n".join(scaled(lines, "MHH", 1, 1, 1e-12)) + "\n")
    with pytest.raises(TableError, match=rf"natural frequency of 2\.03679e\+06 Hz: above {MAX_FREQUENCY_HZ:g}"):
        imported(path)


# --- property: any one number field mutated -------------------------------------------------

def number_fields(lines):
    """(line index, field index, last on its line, matrix, row, col, part) of every number of
    the dense file."""
    out, i = [], 0
    while i < len(lines):
        head = lines[i]
        name, ncols, cplx = head[32:40].strip(), int(head[:8]), int(head[24:32]) in (3, 4)
        i += 1
        while True:
            icol, irow, nw = (int(lines[i][8 * k:8 * k + 8]) for k in range(3))
            i += 1
            for n in range(nw):
                entry, part = divmod(n, 2) if cplx else (n, 0)
                if icol <= ncols:
                    last = n % 5 == 4 or n == nw - 1
                    out.append((i + n // 5, n % 5, last, name, irow + entry, icol, part))
            i += math.ceil(nw / 5)
            if icol > ncols:
                break
    return out


FORTRAN_REAL = re.compile(r"([+-]?(?:[0-9]+\.[0-9]*|\.[0-9]+))([eEdD][+-]?[0-9]+|[+-][0-9]+)")


def oracle(text, last):
    """The value of a valid 16-column field (the last of a line may be shorter: the line ends
    there), by a reading of the grammar independent of the code; None if it is not one."""
    stripped = text.strip()
    match = FORTRAN_REAL.fullmatch(stripped)
    width_ok = 0 < len(text.rstrip()) <= 16 if last else len(text) == 16
    if not width_ok or not match:
        return None
    exponent = match.group(2).lstrip("eEdD")
    value = float(match.group(1) + "e" + exponent)
    return value if math.isfinite(value) else None


def field_texts():
    number = st.floats(allow_nan=True, allow_infinity=True, width=64)
    styles = st.sampled_from(["{:16.9E}", "{:16.9e}", "{:.9E}", "{:g}", "{!r}", "D", "bare", "{:17.9E}"])

    def render(value, style):
        if style == "D":
            return f"{value:16.9E}".replace("E", "D")
        if style == "bare":                                   # Fortran: no letter before the sign
            return f"{value:17.9E}".replace("E", "")[-16:]
        return style.format(value)
    junk = st.text(alphabet=" 0123456789.+-EeDdNaIifntyx", max_size=20)
    named = st.sampled_from(["NaN", "Infinity", "-Infinity", "inf", "", " " * 16, "1_0.0E+00",
                             " 1.000000000+300", "-1.000000000-300"])
    return st.one_of(st.builds(render, number, styles), junk, named,
                     st.builds(lambda t: t.rjust(16), junk))


def table_entry(table, name, row, col, part):
    """The SI table entry read from matrix ``name`` (row, col, real/imaginary part), and the
    factor that converts the file's value to it."""
    if name in ("KHH", "MHH"):
        matrix = table.modal_stiffness if name == "KHH" else table.modal_mass
        return matrix[row - 1, col - 1], ENERGY
    block, j = divmod(col - 1, 10)
    entry = table.Q[0, block, row - 1, j]
    return (entry.imag if part else entry.real), INCH**3


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_property_one_mutated_number_field_is_read_exactly_or_refused(tmp_path, lines, data):
    fields = number_fields(lines)
    line, k, *_ = data.draw(st.sampled_from(fields), label="field")
    text = data.draw(field_texts(), label="text")
    out = list(lines)
    out[line] = out[line][:16 * k] + text + out[line][16 * k + 16:]
    path = tmp_path / "p.op4"
    path.write_text("\n".join(out) + "\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")                        # no RuntimeWarning before the answer
        try:
            table = imported(path)
        except TableError as exc:
            message = str(exc)
            assert str(path) in message and "\n" not in message
            event("refused")
            return
    event("accepted")
    # accepted: every field of the changed line, cut at the format's 16 columns, was a valid
    # number and is in the table exactly (the other lines are the file's own)
    for slot_line, slot, last, name, row, col, part in fields:
        if slot_line != line:
            continue
        field = out[line][16 * slot:16 * slot + 16]
        value = oracle(field, last)
        assert value is not None, (field, "accepted but not a valid 16-column Fortran real")
        entry, factor = table_entry(table, name, row, col, part)
        assert entry == pytest.approx(value * factor, rel=1e-15, abs=0)
    for array in (table.Q, table.modal_mass, table.modal_stiffness, table.natural_frequencies_hz):
        assert np.all(np.isfinite(array))
    w2 = scipy.linalg.eigh(table.modal_stiffness, table.modal_mass, eigvals_only=True)
    # the table keeps the modes in the file's order; eigh returns them ascending
    np.testing.assert_allclose(np.sort(table.natural_frequencies_hz),
                               np.sqrt(np.clip(w2, 0, None)) / (2 * np.pi), rtol=1e-9, atol=1e-9)
