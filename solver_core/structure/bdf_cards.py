"""Which Nastran bulk-data cards the structural import understands, ignores or refuses, the
fields of each card it reads, and the physical range of every value.

Kept apart from the reader so the policy is readable in one place. Field numbers are those
of the Nastran Quick Reference Guide: field 1 follows the card name, a continuation line's
first field is field 9 (small field) — the positions pyNastran's ``to_fields`` gives.
"""
from __future__ import annotations

from solver_core.physical_range import PhysicalRange

__all__ = ["SUPPORTED_CARDS", "IGNORED_CARDS", "IGNORED_PARAMS", "FIELDS", "RANGES",
           "ID_SPACES", "MAX_DECK_BYTES", "MAX_INCLUDE_DEPTH", "MIN_ELEMENT_SIZE_M",
           "MIN_AREA_RATIO", "MAX_THRU_SPAN"]

#: Cards that build the structural model.
SUPPORTED_CARDS = frozenset({
    "GRID", "CQUAD4", "CTRIA3", "PSHELL", "MAT1", "SPC1", "SPC", "SPCADD", "CONM2",
    "ASET1", "ASET", "PARAM",
})

#: Cards without effect on stiffness, mass or constraints of the structure
#: (solution control, aerodynamics, output requests): dropped before pyNastran parses them.
IGNORED_CARDS = frozenset({
    "ENDDATA", "EIGR", "EIGRL", "EIGRD", "AERO", "AEROS", "CAERO1", "PAERO1", "SPLINE1",
    "SPLINE2", "SET1", "SET2", "MKAERO1", "MKAERO2", "FLUTTER", "FLFACT", "AEFACT",
    "TABDMP1", "DMI",
})

#: PARAM names read: WTMASS (mass scale), COUPMASS (>0 consistent mass). Others are
#: accepted and ignored when they cannot change the natural modes of this model
#: (e.g. GRDPNT output, AUTOSPC, K6ROT: the plate's drilling stiffness is physical).
IGNORED_PARAMS = frozenset({"GRDPNT", "AUTOSPC", "K6ROT", "POST", "PRTMAXIM", "OUGCORD",
                            "MAXRATIO", "BAILOUT", "NOCOMPS", "PRGPST", "SNORM"})

#: Field kinds: "id" an integer 1..99999999 (required), "id?" the same or blank, "int?" any
#: integer or blank, "real?" a Nastran real (decimal point required) or blank, "int|real?"
#: either or blank (THETA/MCID), "components?" digits 1-6 each at most once (or 0, blank),
#: "dofs" digits 1-6 each at most once, required: the degrees of freedom of a GRID an SPC,
#: SPC1 or ASET1 names (blank or 0 is Nastran's component of a scalar point, which this
#: import does not read; a blank SPC1 C fixed nothing and the plate was solved free),
#: "ids+" the rest of the card: ids and THRU, "pairs+" the rest: (id, components) pairs,
#: "param" PARAM N and its value (kind by name). Fields not listed must be blank.
FIELDS: dict[str, tuple[tuple[int, str, str], ...]] = {
    "GRID": ((1, "ID", "id"), (2, "CP", "int?"), (3, "X1", "real?"), (4, "X2", "real?"),
             (5, "X3", "real?"), (6, "CD", "int?"), (7, "PS", "components?"), (8, "SEID", "int?")),
    "CQUAD4": ((1, "EID", "id"), (2, "PID", "id"), (3, "G1", "id"), (4, "G2", "id"),
               (5, "G3", "id"), (6, "G4", "id"), (7, "THETA/MCID", "int|real?"),
               (8, "ZOFFS", "real?"), (10, "TFLAG", "int?"), (11, "T1", "real?"),
               (12, "T2", "real?"), (13, "T3", "real?"), (14, "T4", "real?")),
    "CTRIA3": ((1, "EID", "id"), (2, "PID", "id"), (3, "G1", "id"), (4, "G2", "id"),
               (5, "G3", "id"), (6, "THETA/MCID", "int|real?"), (7, "ZOFFS", "real?"),
               (10, "TFLAG", "int?"), (11, "T1", "real?"), (12, "T2", "real?"),
               (13, "T3", "real?")),
    "PSHELL": ((1, "PID", "id"), (2, "MID1", "id?"), (3, "T", "real?"), (4, "MID2", "int?"),
               (5, "12I/T**3", "real?"), (6, "MID3", "id?"), (7, "TS/T", "real?"),
               (8, "NSM", "real?"), (9, "Z1", "real?"), (10, "Z2", "real?"), (11, "MID4", "id?")),
    "MAT1": ((1, "MID", "id"), (2, "E", "real?"), (3, "G", "real?"), (4, "NU", "real?"),
             (5, "RHO", "real?"), (6, "A", "real?"), (7, "TREF", "real?"), (8, "GE", "real?"),
             (9, "ST", "real?"), (10, "SC", "real?"), (11, "SS", "real?"), (12, "MCSID", "id?")),
    "CONM2": ((1, "EID", "id"), (2, "G", "id"), (3, "CID", "int?"), (4, "M", "real?"),
              (5, "X1", "real?"), (6, "X2", "real?"), (7, "X3", "real?"), (9, "I11", "real?"),
              (10, "I21", "real?"), (11, "I22", "real?"), (12, "I31", "real?"),
              (13, "I32", "real?"), (14, "I33", "real?")),
    "SPC": ((1, "SID", "id"), (2, "G1", "id"), (3, "C1", "dofs"), (4, "D1", "real?"),
            (5, "G2", "id?"), (6, "C2", "components?"), (7, "D2", "real?")),
    "SPC1": ((1, "SID", "id"), (2, "C", "dofs"), (3, "G", "ids+")),
    "SPCADD": ((1, "SID", "id"), (2, "S", "ids+")),
    "ASET": ((1, "ID/C", "pairs+"),),
    "ASET1": ((1, "C", "dofs"), (2, "G", "ids+")),
    "PARAM": ((1, "N", "param"),),
}

#: Cards whose ids share one name space in Nastran (a repeated id is a different card).
ID_SPACES = {"GRID": "GRID", "CQUAD4": "element", "CTRIA3": "element", "CONM2": "element",
             "PSHELL": "property", "MAT1": "material"}


_LENGTH = PhysicalRange(-1e3, 1e3, "m", "a wing lies within 1 km of its deck's origin")
_THICKNESS = PhysicalRange(1e-6, 1.0, "m", "a plate from 1 µm to 1 m thick; 0 at a bevelled "
                           "edge", zero_allowed=True)
_MODULUS = PhysicalRange(1e3, 1e13, "Pa", "from gels (1e3 Pa) to above diamond (1.2e12 Pa)")
_INERTIA = PhysicalRange(-1e9, 1e9, "kg·m²", "1e6 kg at 30 m")

#: Physical range of every value the import reads, in SI after the deck's units and WTMASS.
RANGES: dict[tuple[str, str], PhysicalRange] = {
    ("GRID", "X"): _LENGTH,
    ("CQUAD4", "T"): _THICKNESS, ("CTRIA3", "T"): _THICKNESS, ("PSHELL", "T"): _THICKNESS,
    ("PSHELL", "12I/T**3"): PhysicalRange(
        1e-3, 1e3, "", "the ratio of a plate's bending inertia to a solid plate's: 1 solid, up "
        "to a few hundred for sandwiches"),
    ("PSHELL", "NSM"): PhysicalRange(0.0, 1e4, "kg/m²", "10 t of fuel or equipment on each m²"),
    ("MAT1", "E"): _MODULUS, ("MAT1", "G"): _MODULUS,
    ("MAT1", "RHO"): PhysicalRange(0.1, 1e5, "kg/m³", "from the lightest aerogels to above "
                                   "osmium (22.6e3 kg/m³)"),
    ("CONM2", "M"): PhysicalRange(0.0, 1e6, "kg", "up to 1000 t on one grid"),
    ("CONM2", "X"): _LENGTH,
    ("CONM2", "I"): _INERTIA,
    ("PARAM", "WTMASS"): PhysicalRange(1e-6, 1e6, "", "1, 1/g in in/s² (0.00259), ft/s², m/s², "
                                       "mm/s²"),
}

#: Largest deck accepted (with its INCLUDE files), bytes. Measured: a 300 × 300 plate deck
#: (90 601 GRIDs, 90 000 CQUAD4, 9.1 MB) takes 30 s and 550 MB to read; 16 MiB (about 1.6e5
#: elements, a minute, 1 GB) is far more than a wing's plate model needs, and a bigger file is
#: refused before it is read rather than read for minutes into gigabytes.
MAX_DECK_BYTES = 16 * 2**20
#: INCLUDE files nested at most this deep (a deck including itself is refused on its own).
MAX_INCLUDE_DEPTH = 20
#: An element's longest edge at least this long, m (10 µm: below, a wing's plate model has no
#: meaning and its stiffness terms, ~E·t³/L², leave the range the solvers are accurate in).
MIN_ELEMENT_SIZE_M = 1e-5
#: An element's area at least this fraction of its longest edge squared (1 for a square, 0.43
#: for an equilateral triangle, 1e-6 for a 1e6:1 sliver): below, it is degenerate (collinear
#: or coincident corners), and its Jacobian is zero or of no sign.
MIN_AREA_RATIO = 1e-6
#: Ids one ``a THRU b`` of SPC1/ASET1 may span at most: pyNastran expands the range into a list
#: (1 THRU 99999999 took 2.5 GB and 15 minutes before it was stopped); a plate wing's deck has
#: far fewer grids than 1e6.
MAX_THRU_SPAN = 1_000_000
