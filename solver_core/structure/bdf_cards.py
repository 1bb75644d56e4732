"""Which Nastran bulk-data cards the structural import understands, ignores or refuses.

Kept apart from the reader so the policy is readable in one place.
"""
from __future__ import annotations

__all__ = ["SUPPORTED_CARDS", "IGNORED_CARDS", "IGNORED_PARAMS", "card_id"]

#: Cards that build the structural model.
SUPPORTED_CARDS = frozenset({
    "GRID", "CQUAD4", "CTRIA3", "PSHELL", "MAT1", "SPC1", "SPC", "SPCADD", "CONM2",
    "ASET1", "ASET", "PARAM",
})

#: Cards without effect on stiffness, mass or constraints of the structure
#: (solution control, aerodynamics, output requests).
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

_CONTAINERS = ("elements", "rigid_elements", "masses", "properties", "properties_mass",
               "materials", "mpcs", "spcs", "coords", "nodes", "loads", "plotels")


def card_id(model, card_name: str) -> str:
    """The id of the first card ``card_name`` in ``model`` (pyNastran BDF), or '?'."""
    for attr in _CONTAINERS:
        container = getattr(model, attr, None)
        if not isinstance(container, dict):
            continue
        for key, value in container.items():
            items = value if isinstance(value, list) else [value]
            for item in items:
                if getattr(item, "type", None) == card_name:
                    return str(key)
    for attr in ("asets", "omits", "bsets", "csets", "qsets", "suport"):
        for item in getattr(model, attr, []) or []:
            if getattr(item, "type", None) == card_name:
                return str(getattr(item, "node_ids", ["?"])[0])
    return "?"
