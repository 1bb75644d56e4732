"""Import of a Nastran bulk-data structural deck (via pyNastran) into a PlateModel.

Read: GRID (basic coordinates; PS permanent constraints), CQUAD4 and CTRIA3 (corner
thicknesses T1..T4 / T1..T3, TFLAG), PSHELL (T, MID1 = MID2, 12I/T³, NSM), MAT1
(E, ν, ρ; a blank ν follows from E and G as in Nastran; the shear modulus used is
E/(2(1 + ν))), SPC1, SPC,
SPCADD (the set named by the case control's SPC, or the only set), CONM2, ASET1 and
ASET (analysis set for a Guyan reduction), PARAM WTMASS and COUPMASS. The deck is
assumed to be in lbf-in-s (or consistent SI with ``units_system="SI"``); everything is
converted to SI here. Any other card that could change the structure (other
elements, rigid elements, MPCs, other materials or properties, coordinate systems)
raises :class:`BdfImportError` naming the card and its id rather than being dropped.

Bending stiffness of tapered elements (``bending_thickness``): by default the deck is
read with Nastran's convention as measured on the HA145 decks, D from the element's
mean thickness cubed, ⟨t⟩³ ("mean"). With it the recorded Nastran frequencies of
both decks are reproduced to 0.1-0.9 % on modes 1-3 and 2.8-3.4 % on mode 4; with the
plate's actual integrated ⟨t³⟩ ("integrated", the YAML path's choice) the coarse
bevel elements (corner thicknesses 0, 0, t, t: ⟨t³⟩ = 2⟨t⟩³) are stiffer and modes 1-4
come out 1.5-6.4 % high. This is an inference from those results, not from Nastran's
documentation; "integrated" is there for the physically resolved plate.

Transverse shear: PSHELL MID3 blank means Kirchhoff (shear-rigid) plates in Nastran;
pyfe3d's plate is first-order shear deformable with 5/6·G·t. For the thin wings here
(t/element size ~ 0.05) the difference in the frequencies is far below 0.1 %.
"""
from __future__ import annotations

import io
import logging
import os
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import numpy as np

from solver_core import units
from solver_core.structure.bdf_cards import (IGNORED_CARDS, IGNORED_PARAMS,
                                             SUPPORTED_CARDS, card_id)
from solver_core.structure.errors import BdfImportError
from solver_core.structure.modal import file_digest
from solver_core.structure.plate_model import DOF_PER_NODE, PlateModel, PointMass

__all__ = ["load_bdf", "UNIT_SYSTEMS"]

#: (length m, force N) of one unit of each supported unit system.
UNIT_SYSTEMS = {"lbf-in-s": (units.INCH, units.LBF), "SI": (1.0, 1.0)}


def _read(path: Path):
    from pyNastran.bdf.bdf import read_bdf

    if not path.is_file():
        raise BdfImportError(f"Nastran deck {str(path)!r}: file not found")
    text = path.read_text(errors="replace")
    # bulk data without executive and case control is read in pyNastran's "punch"
    # mode, which refuses a BEGIN BULK line: drop it
    punch = "CEND" not in text.upper()
    if punch:
        text = "\n".join(line for line in text.splitlines()
                         if not line.strip().upper().startswith("BEGIN BULK")) + "\n"
    log = logging.getLogger("solver_core.structure.pyNastran")
    log.setLevel(logging.CRITICAL)
    try:
        with redirect_stdout(io.StringIO()), redirect_stderr(io.StringIO()):
            source = io.StringIO(text) if punch else str(path)
            model = read_bdf(source, xref=False, punch=punch, log=log, validate=True)
    except Exception as exc:  # pyNastran raises many types for malformed input
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise BdfImportError(f"Nastran deck {str(path)!r}: not a readable bulk-data file ({first})") from None
    return model


def _check_cards(model, label: str) -> None:
    if not model.nodes and not model.elements:
        names = [n for n in model.card_count if n not in IGNORED_CARDS]
        first = f" (first entry read: {names[0]!r})" if names else ""
        raise BdfImportError(f"{label}: not a Nastran bulk-data deck: no GRID and no element "
                             f"cards{first}")
    rejected = getattr(model, "reject_cards", []) or []
    if rejected:
        name = str(rejected[0][0] if isinstance(rejected[0], (list, tuple)) else rejected[0]).split()[0]
        raise BdfImportError(f"{label}: card {name}: not understood")
    for name, count in model.card_count.items():
        if name in SUPPORTED_CARDS or name in IGNORED_CARDS or count == 0:
            continue
        raise BdfImportError(f"{label}: card {name} {card_id(model, name)}: unsupported "
                             "(structure import reads GRID, CQUAD4, CTRIA3, PSHELL, MAT1, "
                             "SPC/SPC1/SPCADD, CONM2, ASET/ASET1, PARAM)")
    for name, param in model.params.items():
        if name not in ("WTMASS", "COUPMASS") and name not in IGNORED_PARAMS:
            raise BdfImportError(f"{label}: PARAM {name}: unsupported")
    if not model.nodes:
        raise BdfImportError(f"{label}: no GRID cards")
    if not model.elements:
        raise BdfImportError(f"{label}: no CQUAD4 or CTRIA3 elements")


def _components(text) -> list[int]:
    """Nastran component string like '12345' → DOF indices [0, 1, 2, 3, 4]."""
    digits = str(text if text is not None else "").strip()
    if digits in ("", "0"):
        return []
    return [int(d) - 1 for d in digits]


def _param(model, name: str, default: float) -> float:
    param = model.params.get(name)
    return float(param.values[0]) if param is not None else default


def _spc_cards(model, label: str) -> list:
    if not model.spcs and not model.spcadds:
        return []
    spc_id = None
    deck = model.case_control_deck
    if deck is not None:
        for subcase in deck.subcases.values():
            if "SPC" in getattr(subcase, "params", {}):
                spc_id = int(subcase.get_int_parameter("SPC")[0])
                break
    ids = sorted(set(model.spcs) | set(model.spcadds))
    if spc_id is None:
        if len(ids) > 1:
            raise BdfImportError(f"{label}: SPC sets {ids}: several sets and no case control SPC = n")
        spc_id = ids[0]
    if spc_id not in ids:
        raise BdfImportError(f"{label}: case control SPC = {spc_id}: no such SPC/SPC1/SPCADD set")
    return model.get_reduced_spcs(spc_id, consider_spcadd=True)


def load_bdf(path: str | os.PathLike, *, units_system: str = "lbf-in-s",
             bending_thickness: str = "mean") -> PlateModel:
    """Read a Nastran bulk-data deck into a :class:`PlateModel` (SI units).

    ``units_system``: "lbf-in-s" (default, lengths in, forces lbf, mass
    lbf·s²/in after WTMASS) or "SI". ``bending_thickness``: "mean" (Nastran's convention,
    module docstring) or "integrated". Raises :class:`BdfImportError` for a file that is
    not a deck, unsupported or missing cards, zero thickness everywhere, etc.
    """
    path = Path(path)
    label = path.name
    if units_system not in UNIT_SYSTEMS:
        raise BdfImportError(f"units_system = {units_system!r}: must be one of {sorted(UNIT_SYSTEMS)}")
    length, force = UNIT_SYSTEMS[units_system]
    pressure, mass_unit = force / length**2, force / length          # Pa, kg
    model = _read(path)
    _check_cards(model, label)
    wtmass = _param(model, "WTMASS", 1.0)
    consistent = _param(model, "COUPMASS", -1.0) > 0

    grid_ids = np.array(sorted(model.nodes), dtype=int)
    index = {int(g): i for i, g in enumerate(grid_ids)}
    xyz = np.zeros((len(grid_ids), 3))
    constrained = np.zeros((len(grid_ids), DOF_PER_NODE), dtype=bool)
    for g, i in index.items():
        node = model.nodes[g]
        if (node.cp or 0) != 0 or (node.cd or 0) != 0:
            raise BdfImportError(f"{label}: GRID {g}: CP = {node.cp}, CD = {node.cd}: only the basic "
                                 "coordinate system (0) is supported")
        xyz[i] = np.asarray(node.xyz, dtype=float) * length
        constrained[i, _components(node.ps)] = True

    def node_index(g: int, owner: str) -> int:
        if int(g) not in index:
            raise BdfImportError(f"{label}: {owner}: GRID {g} is not defined")
        return index[int(g)]

    element_ids = np.array(sorted(model.elements), dtype=int)
    n_elem = len(element_ids)
    elements = -np.ones((n_elem, 4), dtype=int)
    corner_t = np.zeros((n_elem, 4))
    material = np.zeros((n_elem, 3))
    bending = np.ones(n_elem)
    nsm = np.zeros(n_elem)
    for e, eid in enumerate(element_ids):
        elem = model.elements[eid]
        owner = f"{elem.type} {eid}"
        n_corner = 4 if elem.type == "CQUAD4" else 3
        elements[e, :n_corner] = [node_index(g, owner) for g in elem.nodes[:n_corner]]
        if abs(float(elem.zoffset or 0.0)) > 0.0:
            raise BdfImportError(f"{label}: {owner}: ZOFFS = {elem.zoffset}: offsets are not supported")
        prop = model.properties.get(elem.pid)
        if prop is None or prop.type != "PSHELL":
            kind = "missing" if prop is None else f"a {prop.type}, not a PSHELL"
            raise BdfImportError(f"{label}: {owner}: property {elem.pid} is {kind}")
        corner_t[e, :n_corner] = _corner_thickness(elem, prop, n_corner, label) * length
        material[e], bending[e] = _shell_material(model, prop, label)
        nsm[e] = float(prop.nsm or 0.0) * wtmass * mass_unit / length**2
    if not (corner_t > 0).any():
        raise BdfImportError(f"{label}: element thickness is zero everywhere (PSHELL T, CQUAD4/CTRIA3 T1..T4)")
    for e in range(n_elem):
        if not (corner_t[e] > 0).any():
            raise BdfImportError(f"{label}: {model.elements[element_ids[e]].type} {element_ids[e]}: "
                                 "zero thickness at every corner")

    for spc in _spc_cards(model, label):
        if spc.type == "SPC":
            for g, comps, enforced in zip(spc.node_ids, spc.components, spc.enforced):
                if enforced not in (None, 0.0):
                    raise BdfImportError(f"{label}: SPC {spc.conid}: GRID {g} enforced "
                                         f"displacement {enforced}: not allowed in a modal model")
                constrained[node_index(g, f"SPC {spc.conid}"), _components(comps)] = True
        else:
            for g in spc.node_ids:
                constrained[node_index(g, f"SPC1 {spc.conid}"), _components(spc.components)] = True

    return PlateModel(
        node_ids=grid_ids, node_xyz=xyz, elements=elements, element_ids=element_ids,
        corner_thickness=corner_t,
        youngs_modulus=material[:, 0] * pressure, poisson_ratio=material[:, 1],
        density=material[:, 2] * wtmass * mass_unit / length**3,
        bending_factor=bending, nonstructural_mass=nsm, constrained=constrained,
        point_masses=tuple(_point_masses(model, index, label, wtmass, mass_unit, length)),
        consistent_mass=consistent, analysis_set=_analysis_set(model, index, label),
        bending_thickness=bending_thickness,
        source=f"{Path(path).name} (sha256 {file_digest(path)})",
    )


def _corner_thickness(elem, prop, n_corner: int, label: str) -> np.ndarray:
    values = [getattr(elem, f"T{k}") for k in range(1, n_corner + 1)]
    nominal = prop.t
    out = np.zeros(n_corner)
    for k, value in enumerate(values):
        if value is None or (isinstance(value, float) and value < 0):  # blank: PSHELL T
            if nominal is None:
                raise BdfImportError(f"{label}: {elem.type} {elem.eid}: T{k + 1} blank and PSHELL "
                                     f"{prop.pid} T blank")
            out[k] = nominal
        else:
            out[k] = value * nominal if int(elem.tflag or 0) == 1 else value
    if (out < 0).any():
        raise BdfImportError(f"{label}: {elem.type} {elem.eid}: thickness {out.tolist()}: must be >= 0")
    return out


def _shell_material(model, prop, label: str) -> tuple[tuple[float, float, float], float]:
    """((E, ν, ρ) in deck units, 12I/T³) of a PSHELL with MID1 = MID2 (or MID1 blank)."""
    if prop.mid2 is None or prop.mid2 <= 0:
        raise BdfImportError(f"{label}: PSHELL {prop.pid}: MID2 = {prop.mid2}: a plate needs bending "
                             "stiffness (MID2)")
    if prop.mid1 not in (None, 0, prop.mid2):
        raise BdfImportError(f"{label}: PSHELL {prop.pid}: MID1 = {prop.mid1} differs from MID2 = "
                             f"{prop.mid2}: unsupported")
    mat = model.materials.get(prop.mid2)
    if mat is None:
        raise BdfImportError(f"{label}: PSHELL {prop.pid}: MAT1 {prop.mid2} is missing")
    if mat.type != "MAT1":
        raise BdfImportError(f"{label}: PSHELL {prop.pid}: material {prop.mid2} is a {mat.type}, "
                             "only MAT1 is supported")
    if not (mat.e and mat.e > 0):
        raise BdfImportError(f"{label}: MAT1 {mat.mid}: E = {mat.e}: must be > 0")
    nu = mat.nu if mat.nu is not None else mat.e / (2.0 * mat.g) - 1.0
    if mat.g and mat.nu is not None and abs(mat.g * 2.0 * (1.0 + nu) / mat.e - 1.0) > 1e-4:
        raise BdfImportError(f"{label}: MAT1 {mat.mid}: G = {mat.g} differs from E/(2(1+NU)) = "
                             f"{mat.e / (2.0 * (1.0 + nu)):.6g}: an independent G is not supported")
    if not (-1.0 < nu < 0.5):
        raise BdfImportError(f"{label}: MAT1 {mat.mid}: NU = {nu}: must be in (-1, 0.5)")
    if not (mat.rho and mat.rho > 0):
        raise BdfImportError(f"{label}: MAT1 {mat.mid}: RHO = {mat.rho}: must be > 0 for modes")
    return (float(mat.e), float(nu), float(mat.rho)), float(prop.twelveIt3 or 1.0)


def _point_masses(model, index, label, wtmass, mass_unit, length):
    for eid, mass in sorted(model.masses.items()):
        if mass.type != "CONM2":
            raise BdfImportError(f"{label}: {mass.type} {eid}: unsupported mass element")
        if (mass.cid or 0) not in (0,):
            raise BdfImportError(f"{label}: CONM2 {eid}: CID = {mass.cid}: only 0 is supported")
        if mass.nid not in index:
            raise BdfImportError(f"{label}: CONM2 {eid}: GRID {mass.nid} is not defined")
        i11, i21, i22, i31, i32, i33 = (float(v) for v in mass.I)
        # Nastran CONM2 stores I11, -I21, I22, -I31, -I32, I33 conventionally as the
        # inertia tensor entries with the products' signs already negative.
        inertia = np.array([[i11, -i21, -i31], [-i21, i22, -i32], [-i31, -i32, i33]])
        yield PointMass(node=index[mass.nid], mass=float(mass.mass) * wtmass * mass_unit,
                        offset=np.asarray(mass.X, dtype=float) * length,
                        inertia=inertia * wtmass * mass_unit * length**2)


def _analysis_set(model, index, label):
    if not model.asets:
        return None
    if model.omits if hasattr(model, "omits") else False:
        raise BdfImportError(f"{label}: OMIT with ASET: unsupported")
    kept = np.zeros((len(index), DOF_PER_NODE), dtype=bool)
    for card in model.asets:
        comps = card.components
        if isinstance(comps, (list, tuple)):      # ASET: one component string per grid
            pairs = zip(card.node_ids, comps)
        else:                                    # ASET1: one string for all grids
            pairs = ((g, comps) for g in card.node_ids)
        for g, c in pairs:
            if int(g) not in index:
                raise BdfImportError(f"{label}: {card.type}: GRID {g} is not defined")
            kept[index[int(g)], _components(c)] = True
    return kept
