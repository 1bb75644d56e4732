"""Nastran OUTPUT4 matrices read exactly, or the file refused (ASCII and binary).

Not pyNastran's reader (1.4.1), measured on mutations of the shipped HA145B file: its ASCII
reader finds the numbers of a line by counting the letters ``E`` in it, so a ``NaN`` or a
Fortran number without the letter (``1.000000000+300``, valid Fortran output) is left at 0.0
and the rest of the line skipped, and it slices each field at the format's width without
looking at what is left, so ``1.000000000E+999`` in a 16-column field became 1e99; its binary
writer writes files its own binary reader cannot read. Here every field is read with the strict
reader (:mod:`solver_core.numtext`) at the width the file's own format line gives, and the
record structure is checked to the last word.

Layout (MSC Nastran DMAP OUTPUT4; it is also the one pyyeti's ``nastran.op4`` reads):

- Header: NCOL, NROW, NF (form), NTYPE (1 real single, 2 real double, 3 complex single,
  4 complex double), NAME. ASCII: four 8-column integers, the name in columns 33-40, then the
  number format, e.g. ``1P,5E16.9`` (5 fields of 16 columns a line) or ``1P,3D23.16``.
  NROW < 0 (or >= 65536) means the BIGMAT sparse layout with |NROW| rows.
- Each non-null column: ICOL, IROW, NW (ASCII: three 8-column integers), then either
  dense (IROW > 0): the entries from row IROW down, NW numbers in ASCII (NW words in binary,
  where a double is 2 words), or sparse (IROW = 0): NW words of strings, each a run of
  consecutive rows with its own header: IS = IROW + 65536·(L + 1) then L words
  (non-BIGMAT), or L, IROW then L − 1 words (BIGMAT); in ASCII the header is a line of its
  own and the run's numbers start on the next line. Complex entries are (real, imaginary)
  pairs. Columns not written are zero.
- A column record with ICOL > NCOL ends the matrix (its numbers are read and dropped).
- Binary: Fortran unformatted records (a 4-byte length before and after each), 4-byte
  integers, either byte order. 8-byte-integer files are refused.

Refused with a message naming the file, line (or byte), matrix, row, column and the text:
a field that is not a real number with a decimal point and an exponent (``NaN``, ``Infinity``,
``1.5`` — an E-format field without exponent is scaled by the format's P factor on input —,
blanks inside), a value beyond the double range, a line longer than its fields, an entry
outside the declared size or given twice, word counts that do not add up, a file that ends
inside a matrix. Sizes are checked before anything is allocated (:data:`MAX_ENTRIES`).
"""
from __future__ import annotations

import os
import re
import struct
from pathlib import Path

import numpy as np

from solver_core.input_file import InputFileError, require_regular_file
from solver_core.numtext import NumberTextError, read_fortran_real
from solver_core.tables.qtable import TableError

__all__ = ["read_op4", "MAX_ENTRIES", "MAX_MATRICES"]

#: Entries (rows × columns, over all matrices of a file) read at most: 2e7 complex entries
#: are 320 MB. A flutter model's KHH, MHH and QHH of 100 modes at 200 (Mach, k) pairs hold
#: 2e6; the bound stops a header that claims a 1e6 × 1e6 matrix before it is allocated.
MAX_ENTRIES = 20_000_000
#: Matrices in one file at most (Nastran writes a handful).
MAX_MATRICES = 1000
#: Longest ASCII line accepted: a format's fields are at most 1000 columns a line.
MAX_LINE = 1024
#: Row count from which the non-BIGMAT string header IS = IROW + 65536 (L + 1) cannot hold a row.
_BIGMAT_ROWS = 65536
_FORMS = {1: "square", 2: "rectangular", 4: "lower triangular", 5: "upper triangular",
          6: "symmetric"}
_INT8 = re.compile(r" *[+-]?[0-9]+")
_FORMAT = re.compile(r"\(?(?:[+-]?[0-9]+P,)?([0-9]+)([EeDd])([0-9]+)\.([0-9]+)\)?")


def read_op4(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """Every matrix of the OUTPUT4 file ``path`` by name (upper case): float64 arrays for
    real types, complex128 for complex ones, each (NROW, NCOL). Raises :class:`TableError`."""
    try:
        require_regular_file(path, what="Nastran OUTPUT4 file")   # a FIFO is never opened
    except InputFileError as exc:
        raise TableError(str(exc)) from None
    path = Path(path)
    label = f"OUTPUT4 file {str(path)!r}"
    with open(path, "rb") as fh:
        start = fh.read(4)
    if len(start) == 4 and 24 in (struct.unpack("<i", start)[0], struct.unpack(">i", start)[0]):
        endian = "<" if struct.unpack("<i", start)[0] == 24 else ">"
        return _Binary(path, label, endian).read()
    if len(start) == 4 and 48 in (struct.unpack("<i", start)[0], struct.unpack(">i", start)[0]):
        raise TableError(f"{label}: a binary OUTPUT4 file with 8-byte integers: not supported "
                         "(write it with 4-byte integers or FORMATTED)")
    return _Ascii(path, label).read()


class _Matrix:
    """One matrix being filled: its header, the array, and which entries were given."""

    def __init__(self, label: str, where: str, ncols: int, nrows: int, form: int, ntype: int,
                 name: str, budget: int) -> None:
        if not name or not name.isprintable():
            raise TableError(f"{label}, {where}: matrix name {name!r}: not a name")
        if ntype not in (1, 2, 3, 4):
            raise TableError(f"{label}, {where}: matrix {name}: type = {ntype}: must be 1-4 "
                             "(real/complex, single/double)")
        if form not in _FORMS:
            raise TableError(f"{label}, {where}: matrix {name}: form = {form}: not supported "
                             f"(forms {sorted(_FORMS)} are stored in full; others are not expanded)")
        rows = abs(nrows)
        if ncols < 1 or rows < 1:
            raise TableError(f"{label}, {where}: matrix {name}: {rows} × {ncols}: a matrix has "
                             ">= 1 row and column")
        if rows * ncols > budget:
            raise TableError(f"{label}, {where}: matrix {name}: {rows} × {ncols} entries: more than "
                             f"the {budget} left of the {MAX_ENTRIES} this reader holds in memory")
        self.name, self.ncols, self.nrows, self.ntype = name, ncols, rows, ntype
        self.bigmat = nrows < 0 or rows >= _BIGMAT_ROWS
        self.complex = ntype in (3, 4)
        self.words_per_number = 2 if ntype in (2, 4) else 1
        self.data = np.zeros((rows, ncols), dtype=complex if self.complex else float)
        self.given = np.zeros((rows, ncols), dtype=bool)
        self.last_col = 0

    def entries(self, numbers: int, where: str, label: str) -> int:
        """Entries held by ``numbers`` numbers (pairs for a complex matrix)."""
        if self.complex and numbers % 2:
            raise TableError(f"{label}, {where}: matrix {self.name}: {numbers} numbers: a complex "
                             "matrix needs (real, imaginary) pairs")
        return numbers // 2 if self.complex else numbers

    def column(self, icol: int, where: str, label: str) -> None:
        if icol < 1 or icol < self.last_col:
            raise TableError(f"{label}, {where}: matrix {self.name}: column {icol} after column "
                             f"{self.last_col}: columns must come in order, from 1")
        self.last_col = icol

    def rows(self, first: int, count: int, icol: int, where: str, label: str) -> None:
        """Check that rows first..first+count-1 of column icol exist and are new."""
        if first < 1 or first + count - 1 > self.nrows:
            raise TableError(f"{label}, {where}: matrix {self.name} column {icol}: rows {first} to "
                             f"{first + count - 1}: outside its {self.nrows} rows")
        block = self.given[first - 1:first - 1 + count, icol - 1]
        if block.any():
            row = first + int(np.argmax(block))
            raise TableError(f"{label}, {where}: matrix {self.name} row {row} column {icol}: "
                             "given twice")
        block[:] = True


class _Ascii:
    """The FORMATTED (ASCII) layout, line by line."""

    def __init__(self, path: Path, label: str) -> None:
        self.path, self.label, self.line_no = path, label, 0

    def read(self) -> dict[str, np.ndarray]:
        out: dict[str, np.ndarray] = {}
        budget = MAX_ENTRIES
        with open(self.path, "rb") as self.fh:
            while True:
                line = self._line(None)
                if line is None:
                    break
                if not line.strip():
                    continue
                matrix, width, per_line = self._header(line, budget)
                self._body(matrix, width, per_line)
                if matrix.name in out:
                    raise TableError(f"{self.label}: matrix {matrix.name} appears twice")
                if len(out) >= MAX_MATRICES:
                    raise TableError(f"{self.label}: more than {MAX_MATRICES} matrices")
                out[matrix.name] = matrix.data
                budget -= matrix.data.size
        if not out:
            raise TableError(f"{self.label}: empty: no OUTPUT4 matrix in it")
        return out

    # --- lines ---------------------------------------------------------------------------
    def _line(self, inside: str | None) -> str | None:
        """The next line without its end; None at the end of the file when ``inside`` is None."""
        raw = self.fh.readline(MAX_LINE + 1)
        if raw == b"":
            if inside is None:
                return None
            raise TableError(f"{self.label}: ends after line {self.line_no}, inside {inside}")
        self.line_no += 1
        if len(raw) > MAX_LINE and not raw.endswith(b"\n"):
            raise TableError(f"{self.label}, line {self.line_no}: longer than {MAX_LINE} characters")
        try:
            # decoded line by line (not by a text-mode reader, which decodes ahead) so a bad
            # byte is reported on its own line
            return raw.rstrip(b"\r\n").decode("ascii")
        except UnicodeDecodeError:
            raise TableError(f"{self.label}, line {self.line_no}: not ASCII text (a binary "
                             "OUTPUT4 file starts with a 24-byte header record)") from None

    def _where(self) -> str:
        return f"line {self.line_no}"

    def _integers(self, line: str, count: int, what: str) -> list[int]:
        """``count`` 8-column integers at the start of ``line`` (nothing after them)."""
        fields = [line[8 * k:8 * k + 8] for k in range(count)]
        if not all(_INT8.fullmatch(f) for f in fields) or line[8 * count:].strip():
            raise TableError(f"{self.label}, {self._where()}: not {what} ({count} integers in "
                             f"8-column fields)")
        return [int(f) for f in fields]

    # --- a matrix ------------------------------------------------------------------------
    def _header(self, line: str, budget: int) -> tuple[_Matrix, int, int]:
        fields = [line[8 * k:8 * k + 8] for k in range(4)]
        if not all(_INT8.fullmatch(f) for f in fields):
            raise TableError(f"{self.label}, {self._where()}: not an OUTPUT4 matrix header (NCOL, "
                             "NROW, FORM, TYPE in four 8-column fields, the name in columns "
                             "33-40, then the number format)")
        ncols, nrows, form, ntype = (int(f) for f in fields)
        name = line[32:40].strip().upper()
        fmt = line[40:].strip()
        match = _FORMAT.fullmatch(fmt.replace(" ", ""))
        if not match:
            raise TableError(f"{self.label}, {self._where()}: matrix {name}: number format "
                             f"{fmt or '(none)'}: not a Fortran E or D format such as 1P,5E16.9")
        per_line, width = int(match.group(1)), int(match.group(3))
        if not (1 <= per_line and 1 <= width and per_line * width <= MAX_LINE):
            raise TableError(f"{self.label}, {self._where()}: matrix {name}: number format {fmt}: "
                             f"{per_line} fields of {width} columns do not fit a line")
        return (_Matrix(self.label, self._where(), ncols, nrows, form, ntype, name, budget),
                width, per_line)

    def _body(self, m: _Matrix, width: int, per_line: int) -> None:
        inside = f"matrix {m.name}"
        while True:
            self._line_or_fail(inside)
            icol, irow, nw = self._integers(self.current, 3, "a column header ICOL, IROW, NW")
            if nw < 0:
                raise TableError(f"{self.label}, {self._where()}: matrix {m.name} column {icol}: "
                                 f"NW = {nw}: must be >= 0")
            if icol > m.ncols:               # the record that ends the matrix
                self._numbers(nw, width, per_line, m, None, 1, inside)
                return
            m.column(icol, self._where(), self.label)
            if irow > 0:                     # dense: NW numbers from row IROW down
                count = m.entries(nw, self._where(), self.label)
                m.rows(irow, count, icol, self._where(), self.label)
                self._numbers(nw, width, per_line, m, icol, irow, inside)
            elif irow == 0:
                self._strings(m, icol, nw, width, per_line, inside)
            else:
                raise TableError(f"{self.label}, {self._where()}: matrix {m.name} column {icol}: "
                                 f"IROW = {irow}: must be >= 0")

    def _line_or_fail(self, inside: str) -> None:
        self.current = self._line(inside)

    def _strings(self, m: _Matrix, icol: int, nw: int, width: int, per_line: int,
                 inside: str) -> None:
        left = nw
        while left > 0:
            self._line_or_fail(inside)
            if m.bigmat:
                length, first = self._integers(self.current.ljust(16), 2,
                                               "a BIGMAT string header L, IROW")
                data_words, used = length - 1, length + 1
            else:
                parts = self.current.split()
                if len(parts) != 1 or not _INT8.fullmatch(parts[0]):
                    raise TableError(f"{self.label}, {self._where()}: matrix {m.name} column {icol}: "
                                     "not a string header IS = IROW + 65536 (L + 1)")
                packed = int(parts[0])
                data_words = packed // 65536 - 1
                first = packed - 65536 * (data_words + 1)
                used = data_words + 1
            if data_words < 1 or used > left or data_words % m.words_per_number:
                raise TableError(f"{self.label}, {self._where()}: matrix {m.name} column {icol}: a "
                                 f"string of {data_words} words in the {left} left of NW = {nw}: "
                                 "the counts do not add up")
            numbers = data_words // m.words_per_number
            count = m.entries(numbers, self._where(), self.label)
            m.rows(first, count, icol, self._where(), self.label)
            self._numbers(numbers, width, per_line, m, icol, first, inside)
            left -= used
        if left != 0:
            raise TableError(f"{self.label}, {self._where()}: matrix {m.name} column {icol}: strings "
                             f"of more words than NW = {nw}")

    def _numbers(self, count: int, width: int, per_line: int, m: _Matrix, icol: int | None,
                 first_row: int, inside: str) -> None:
        """Read ``count`` numbers, ``per_line`` fields of ``width`` a line, into column ``icol``
        from ``first_row`` down (``icol`` None: read and drop)."""
        index = 0
        while index < count:
            self._line_or_fail(inside)
            fields = min(per_line, count - index)
            text = self.current.rstrip(" ")
            if not (fields - 1) * width < len(text) <= fields * width:
                due = f"{fields} fields" if fields > 1 else "1 field"
                raise TableError(f"{self.label}, {self._where()}: {len(text)} characters where "
                                 f"{due} of {width} columns are due (matrix {m.name})")
            for k in range(fields):
                field = text[k * width:(k + 1) * width]
                entry, part = divmod(index, 2) if m.complex else (index, 0)
                row = first_row + entry
                try:
                    value = read_fortran_real(field, exponent_required=True)
                except NumberTextError as exc:
                    place = (f"matrix {m.name} row {row} column {icol}" if icol is not None
                             else f"matrix {m.name} end record")
                    if m.complex:
                        place += " (imaginary part)" if part else " (real part)"
                    raise TableError(f"{self.label}, {self._where()}: {place} = "
                                     f"{field.strip() or '(blank)'}: {exc}") from None
                if icol is not None:
                    if part:
                        m.data[row - 1, icol - 1] += 1j * float(value)
                    else:
                        m.data[row - 1, icol - 1] = float(value)
                index += 1


class _Binary:
    """The binary layout, record by record."""

    def __init__(self, path: Path, label: str, endian: str) -> None:
        self.path, self.label, self.endian = path, label, endian
        self.size = path.stat().st_size

    def _record(self, fh, inside: str | None) -> bytes | None:
        """The next record's bytes; None at the end of the file when ``inside`` is None."""
        start = fh.tell()
        head = fh.read(4)
        if not head:
            if inside is None:
                return None
            raise TableError(f"{self.label}: ends at byte {start}, inside {inside}")
        if len(head) < 4:
            raise TableError(f"{self.label}, byte {start}: a cut record length")
        (length,) = struct.unpack(self.endian + "i", head)
        if length < 0 or start + 8 + length > self.size:
            raise TableError(f"{self.label}, byte {start}: record length {length}: beyond the end "
                             f"of the file ({self.size} bytes)")
        body = fh.read(length)
        (tail,) = struct.unpack(self.endian + "i", fh.read(4))
        if tail != length:
            raise TableError(f"{self.label}, byte {start}: record length {length} at its start and "
                             f"{tail} at its end: not a Fortran record")
        self.where = f"byte {start}"
        return body

    def read(self) -> dict[str, np.ndarray]:
        out: dict[str, np.ndarray] = {}
        budget = MAX_ENTRIES
        with open(self.path, "rb") as fh:
            while True:
                head = self._record(fh, None)
                if head is None:
                    break
                if len(head) != 24:
                    raise TableError(f"{self.label}, {self.where}: a {len(head)}-byte record where a "
                                     "24-byte matrix header is due")
                ncols, nrows, form, ntype = struct.unpack(self.endian + "4i", head[:16])
                name = head[16:24].decode("ascii", errors="replace").strip(" \0").upper()
                m = _Matrix(self.label, self.where, ncols, nrows, form, ntype, name, budget)
                self._body(fh, m)
                if m.name in out:
                    raise TableError(f"{self.label}: matrix {m.name} appears twice")
                if len(out) >= MAX_MATRICES:
                    raise TableError(f"{self.label}: more than {MAX_MATRICES} matrices")
                out[m.name] = m.data
                budget -= m.data.size
        if not out:
            raise TableError(f"{self.label}: empty: no OUTPUT4 matrix in it")
        return out

    def _body(self, fh, m: _Matrix) -> None:
        word = 4
        number = np.dtype(self.endian + ("f8" if m.words_per_number == 2 else "f4"))
        while True:
            rec = self._record(fh, f"matrix {m.name}")
            if len(rec) < 12:
                raise TableError(f"{self.label}, {self.where}: matrix {m.name}: a {len(rec)}-byte "
                                 "record where a column (ICOL, IROW, NW, data) is due")
            icol, irow, nw = struct.unpack(self.endian + "3i", rec[:12])
            data = rec[12:]
            if nw < 0 or len(data) != nw * word:
                raise TableError(f"{self.label}, {self.where}: matrix {m.name} column {icol}: NW = "
                                 f"{nw} words but {len(data)} bytes of data")
            if icol > m.ncols:
                return
            m.column(icol, self.where, self.label)
            if irow > 0:
                self._values(m, icol, irow, data, number)
                continue
            if irow < 0:
                raise TableError(f"{self.label}, {self.where}: matrix {m.name} column {icol}: "
                                 f"IROW = {irow}: must be >= 0")
            at = 0
            while at < len(data):
                if m.bigmat:
                    if at + 8 > len(data):
                        raise TableError(f"{self.label}, {self.where}: matrix {m.name} column "
                                         f"{icol}: a cut BIGMAT string header")
                    length, first = struct.unpack(self.endian + "2i", data[at:at + 8])
                    data_words, at = length - 1, at + 8
                else:
                    (packed,) = struct.unpack(self.endian + "i", data[at:at + 4])
                    data_words = packed // 65536 - 1
                    first, at = packed - 65536 * (data_words + 1), at + 4
                end = at + data_words * word
                if data_words < 1 or end > len(data) or data_words % m.words_per_number:
                    raise TableError(f"{self.label}, {self.where}: matrix {m.name} column {icol}: a "
                                     f"string of {data_words} words: the counts do not add up")
                self._values(m, icol, first, data[at:end], number)
                at = end

    def _values(self, m: _Matrix, icol: int, first: int, data: bytes, number: np.dtype) -> None:
        if len(data) % number.itemsize:
            raise TableError(f"{self.label}, {self.where}: matrix {m.name} column {icol}: "
                             f"{len(data)} bytes: not whole {number.itemsize}-byte numbers")
        values = np.frombuffer(data, dtype=number).astype(float)
        count = m.entries(values.size, self.where, self.label)
        m.rows(first, count, icol, self.where, self.label)
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            entry, part = divmod(int(bad[0]), 2) if m.complex else (int(bad[0]), 0)
            side = (" (imaginary part)" if part else " (real part)") if m.complex else ""
            raise TableError(f"{self.label}, {self.where}: matrix {m.name} row {first + entry} column "
                             f"{icol}{side} = {values[bad[0]]}: not finite")
        if m.complex:
            values = values[0::2] + 1j * values[1::2]
        m.data[first - 1:first - 1 + count, icol - 1] = values
