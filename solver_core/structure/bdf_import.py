"""Import of a Nastran bulk-data structural deck into a PlateModel.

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

The deck is read by :mod:`.bdf_deck` (INCLUDEs, every field's text, file and line; the
fields' kinds); here every value the import uses is read from its text exactly and checked
against its physical range in SI (:data:`.bdf_cards.RANGES`), and each element's geometry is
checked (:data:`.bdf_cards.MIN_ELEMENT_SIZE_M`, :data:`.bdf_cards.MIN_AREA_RATIO`, convex
corners): a value out of range is refused naming file, line, card, id, field and the text as
written, never computed with (PSHELL T = 1.+300 overflowed, PARAM WTMASS 0.0 gave infinite
frequencies, a CONM2 of 1e300 a 0 Hz mode, a negative corner thickness was taken).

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

import os
from pathlib import Path

import numpy as np

from solver_core import units
from solver_core.structure.bdf_cards import MIN_AREA_RATIO, MIN_ELEMENT_SIZE_M, RANGES
from solver_core.structure.bdf_deck import Card, Deck, read_deck
from solver_core.structure.errors import BdfImportError
from solver_core.structure.modal import file_digest
from solver_core.structure.plate_model import DOF_PER_NODE, PlateModel, PointMass

__all__ = ["load_bdf", "UNIT_SYSTEMS"]

#: (length m, force N) of one unit of each supported unit system.
UNIT_SYSTEMS = {"lbf-in-s": (units.INCH, units.LBF), "SI": (1.0, 1.0)}


class _Units:
    """SI sizes of the deck's units — length (m), pressure (Pa), mass (kg, WTMASS included) —
    and the note that names WTMASS in a message about a mass."""

    def __init__(self, length: float, force: float) -> None:
        self.length, self.force = length, force
        self.pressure = force / length**2
        self.mass, self.wtmass_note = force / length, ""

    def read_wtmass(self, deck: Deck) -> None:
        """Apply PARAM WTMASS (default 1) to the mass unit, after checking its range."""
        if not any(card.id.upper() == "WTMASS" for card in deck.cards["PARAM"]):
            return
        card = deck.card("PARAM", "WTMASS")
        if not card.text(2):
            card.fail("V1", "", "required (the mass scale)")
        wtmass = card.check(2, "V1", card.real(2),
                            RANGES[("PARAM", "WTMASS")])
        self.mass = wtmass * self.force / self.length
        self.wtmass_note = f" (× PARAM WTMASS {card.text(2)})"


def _check_values(deck: Deck, si: _Units) -> None:
    """Every value the import reads lies in its physical range (SI), every element's geometry
    is sound: called on the cards before pyNastran builds objects from them."""
    si.read_wtmass(deck)
    xyz = {}
    for card in deck.cards["GRID"]:
        xyz[int(card.id)] = np.array([card.check(3 + k, f"X{k + 1}",
                                                 card.real(3 + k, 0.0) * si.length,
                                                 RANGES[("GRID", "X")]) for k in range(3)])
    shells = {int(card.id): _check_shell(card, si) for card in deck.cards["PSHELL"]}
    for card in deck.cards["MAT1"]:
        _check_material(card, si)
    for name in ("CQUAD4", "CTRIA3"):
        n_corner = 4 if name == "CQUAD4" else 3
        # a missing GRID is named when the model is built
        placed = [c for c in deck.cards[name] if all(int(c.text(3 + k)) in xyz for k in range(n_corner))]
        if placed:
            grids = np.array([[int(c.text(3 + k)) for k in range(n_corner)] for c in placed])
            corners = np.array([[xyz[g] for g in row] for row in grids])
            for e in np.flatnonzero(_geometry(corners, grids)[0]):
                _check_geometry(placed[e], corners[e], grids[e])
        for card in deck.cards[name]:
            offset = card.real(8 if n_corner == 4 else 7, 0.0)
            if offset != 0.0:
                card.fail("ZOFFS", card.text(8 if n_corner == 4 else 7), "offsets are not supported")
            if int(card.text(2)) in shells:        # a missing PSHELL is named when the model is built
                _corner_thickness(card, shells[int(card.text(2))][0], n_corner, si)
    for card in deck.cards["CONM2"]:
        _conm2(card, si)


def load_bdf(path: str | os.PathLike, *, units_system: str = "lbf-in-s",
             bending_thickness: str = "mean") -> PlateModel:
    """Read a Nastran bulk-data deck into a :class:`PlateModel` (SI units).

    ``units_system``: "lbf-in-s" (default, lengths in, forces lbf, mass
    lbf·s²/in after WTMASS) or "SI". ``bending_thickness``: "mean" (Nastran's convention,
    module docstring) or "integrated". Raises :class:`BdfImportError` for a file that is
    not a deck, unsupported or missing cards, a value outside its physical range, a
    degenerate element, zero thickness everywhere, etc.
    """
    path = Path(path)
    if units_system not in UNIT_SYSTEMS:
        raise BdfImportError(f"units_system = {units_system!r}: must be one of {sorted(UNIT_SYSTEMS)}")
    si = _Units(*UNIT_SYSTEMS[units_system])
    deck = read_deck(path, check=lambda cards: _check_values(cards, si))
    model, label = deck.model, deck.label
    if not model.nodes and not model.elements:
        raise BdfImportError(f"{label}: not a Nastran bulk-data deck: no GRID and no element cards")
    if not model.nodes:
        raise BdfImportError(f"{label}: no GRID cards")
    if not model.elements:
        raise BdfImportError(f"{label}: no CQUAD4 or CTRIA3 elements")
    coupmass = model.params.get("COUPMASS")
    consistent = coupmass is not None and int(coupmass.values[0]) > 0

    grid_ids = np.array(sorted(model.nodes), dtype=int)
    index = {int(g): i for i, g in enumerate(grid_ids)}
    xyz = np.zeros((len(grid_ids), 3))
    constrained = np.zeros((len(grid_ids), DOF_PER_NODE), dtype=bool)
    for g, i in index.items():
        node, card = model.nodes[g], deck.card("GRID", g)
        if (node.cp or 0) != 0 or (node.cd or 0) != 0:
            raise BdfImportError(f"{card.where}: GRID {g}: CP = {node.cp}, CD = "
                                 f"{node.cd}: only the basic coordinate system (0) is supported")
        xyz[i] = [card.real(3 + k, 0.0) * si.length for k in range(3)]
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
    shells: dict[int, tuple] = {}
    for e, eid in enumerate(element_ids):
        elem = model.elements[eid]
        owner = f"{elem.type} {eid}"
        card = deck.card(elem.type, eid)
        n_corner = 4 if elem.type == "CQUAD4" else 3
        elements[e, :n_corner] = [node_index(g, f"{card.where}: {owner}") for g in elem.nodes[:n_corner]]
        prop = model.properties.get(elem.pid)
        if prop is None or prop.type != "PSHELL":
            kind = "missing" if prop is None else f"a {prop.type}, not a PSHELL"
            raise BdfImportError(f"{card.where}: {owner}: property {elem.pid} is {kind}")
        if prop.pid not in shells:
            shells[prop.pid] = (_check_shell(deck.card("PSHELL", prop.pid), si),
                                _shell_material(deck, prop, si))
        (nominal_t, bending[e], nsm[e]), material[e] = shells[prop.pid]
        corner_t[e, :n_corner] = _corner_thickness(card, nominal_t, n_corner, si)
    if not (corner_t > 0).any():
        raise BdfImportError(f"{label}: element thickness is zero everywhere (PSHELL T, CQUAD4/CTRIA3 T1..T4)")
    for e in range(n_elem):
        if not (corner_t[e] > 0).any():
            card = deck.card(model.elements[element_ids[e]].type, element_ids[e])
            raise BdfImportError(f"{card.where}: {card.name} {card.id}: zero thickness at every corner")

    spc_cards = _spc_cards(model, label)
    for spc in spc_cards:
        if spc.type == "SPC":
            for g, comps, enforced in zip(spc.node_ids, spc.components, spc.enforced):
                if enforced not in (None, 0.0):
                    raise BdfImportError(f"{label}: SPC {spc.conid}: GRID {g} enforced "
                                         f"displacement {enforced}: not allowed in a modal model")
                constrained[node_index(g, f"SPC {spc.conid}"), _components(comps)] = True
        else:
            for g in spc.node_ids:
                constrained[node_index(g, f"SPC1 {spc.conid}"), _components(spc.components)] = True
    _check_constraints_hold(label, spc_cards, constrained, elements, grid_ids)

    return PlateModel(
        node_ids=grid_ids, node_xyz=xyz, elements=elements, element_ids=element_ids,
        corner_thickness=corner_t,
        youngs_modulus=material[:, 0], poisson_ratio=material[:, 1], density=material[:, 2],
        bending_factor=bending, nonstructural_mass=nsm, constrained=constrained,
        point_masses=tuple(_point_masses(deck, index, si)),
        consistent_mass=consistent, analysis_set=_analysis_set(model, index, label),
        bending_thickness=bending_thickness,
        source=f"{Path(path).name} (sha256 {file_digest(path)})",
    )


def _check_constraints_hold(label: str, spc_cards, constrained, elements, grid_ids) -> None:
    """Refuse an applied SPC set none of whose GRIDs any element connects: such a set holds
    nothing, and the plate would be solved free (rigid-body modes at 0 Hz, exit 0) although the
    deck asks for it to be held; a deck cut or damaged so that its elements at the root are
    gone reads so (issue 15's fuzz campaign). Nastran, too, would solve it free."""
    if not spc_cards or not constrained.any():
        return
    connected = np.zeros(len(grid_ids), dtype=bool)
    connected[elements[elements >= 0]] = True
    held = constrained.any(axis=1)
    if (held & connected).any():
        return
    sets = sorted({int(spc.conid) for spc in spc_cards})
    grids = [int(g) for g in grid_ids[held]]
    shown = ", ".join(map(str, grids[:8])) + (f", … ({len(grids)} in all)" if len(grids) > 8 else "")
    raise BdfImportError(f"{label}: SPC set {', '.join(map(str, sets))} constrains only GRIDs no "
                         f"element connects ({shown}): it holds nothing, and the structure "
                         "would be solved free")


def _components(text) -> list[int]:
    """Nastran component string like '12345' → DOF indices [0, 1, 2, 3, 4]."""
    digits = str(text if text is not None else "").strip()
    if digits in ("", "0"):
        return []
    return [int(d) - 1 for d in digits]


def _spc_cards(model, label: str) -> list:
    spc_id = None
    deck = model.case_control_deck
    if deck is not None:
        for subcase in deck.subcases.values():
            if "SPC" in getattr(subcase, "params", {}):
                try:
                    spc_id = int(subcase.get_int_parameter("SPC")[0])
                except (TypeError, ValueError):
                    # pyNastran keeps case control text it cannot read and raises on access
                    given = subcase.params["SPC"][0]
                    raise BdfImportError(f"{label}: case control SPC = {given!r}: must be an SPC "
                                         "set id (an integer)") from None
                break
    ids = sorted(set(model.spcs) | set(model.spcadds))
    if not ids and spc_id is None:
        return []                        # no supports asked for and none given: free
    if spc_id is None:
        if len(ids) > 1:
            raise BdfImportError(f"{label}: SPC sets {ids}: several sets and no case control SPC = n")
        spc_id = ids[0]
    if spc_id not in ids:
        raise BdfImportError(f"{label}: case control SPC = {spc_id}: no such SPC/SPC1/SPCADD set")
    return model.get_reduced_spcs(spc_id, consider_spcadd=True)


def _geometry(corners: np.ndarray, grids: np.ndarray):
    """Per element of ``corners`` (e, k, 3) m with GRID ids ``grids`` (e, k): (bad, repeated,
    longest edge m, area m², folded), each (e,): distinct corners, a longest edge of at least
    MIN_ELEMENT_SIZE_M, an area of at least MIN_AREA_RATIO × longest², corners in convex order."""
    k = corners.shape[1]
    pairs = [(a, b) for a in range(k) for b in range(a + 1, k)]
    repeated = np.zeros(len(corners), dtype=bool)
    for a, b in pairs:
        repeated |= (grids[:, a] == grids[:, b]) | np.all(corners[:, a] == corners[:, b], axis=1)
    edges = np.roll(corners, -1, axis=1) - corners
    longest = np.sqrt((edges**2).sum(axis=2)).max(axis=1)
    if k == 4:
        normal = np.cross(corners[:, 2] - corners[:, 0], corners[:, 3] - corners[:, 1])
    else:
        normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    area = 0.5 * np.sqrt((normal**2).sum(axis=1))
    turns = np.einsum("ekc,ec->ek", np.cross(edges, np.roll(edges, -1, axis=1)), normal)
    folded = (turns <= 0).any(axis=1)
    bad = repeated | (longest < MIN_ELEMENT_SIZE_M) | (area < MIN_AREA_RATIO * longest**2) | folded
    return bad, repeated, longest, area, folded


def _check_geometry(card: Card, corners: np.ndarray, grids: np.ndarray) -> None:
    """Refuse the element ``card`` (corners (k, 3) m, GRID ids (k,)) if :func:`_geometry` finds
    it unsound, naming the fault."""
    bad, repeated, longest, area, folded = (v[0] for v in _geometry(corners[None], grids[None]))
    if not bad:
        return
    names = "G1..G4" if len(corners) == 4 else "G1..G3"
    given = " ".join(card.text(3 + k) for k in range(len(corners)))
    if repeated:
        card.fail(names, given, "a GRID repeats (or two GRIDs coincide): the corners must be "
                                "distinct", fields=True)
    if longest < MIN_ELEMENT_SIZE_M:
        card.fail(names, given, f"longest edge {longest:.3g} m: smaller than "
                                f"{MIN_ELEMENT_SIZE_M:g} m, not a plate element of a wing", fields=True)
    if area < MIN_AREA_RATIO * longest**2:
        card.fail(names, given, f"area {area:.3g} m² for a longest edge of {longest:.3g} m: "
                                "degenerate (corners collinear or coincident)", fields=True)
    card.fail(names, given, "corners not in convex order (the element folds over itself)", fields=True)


def _corner_thickness(card: Card, nominal: float | None, n_corner: int,
                      si: _Units) -> np.ndarray:
    """Corner thicknesses (m) of an element card: Ti, Ti × PSHELL T (TFLAG = 1), or T (blank);
    ``nominal`` PSHELL T in m (None: blank)."""
    tflag_text = card.text(10)
    tflag = int(tflag_text) if tflag_text else 0
    if tflag not in (0, 1):
        card.fail("TFLAG", tflag_text, "must be 0 (thicknesses) or 1 (factors of PSHELL T)")
    pid = card.text(2)
    out = np.zeros(n_corner)
    for k in range(n_corner):
        text = card.text(11 + k)
        if not text:
            if nominal is None:
                raise BdfImportError(f"{card.where}: {card.name} {card.id}: T{k + 1} blank and "
                                     f"PSHELL {pid} T blank")
            out[k] = nominal
            continue
        value = card.real(11 + k)
        if tflag == 1:
            if nominal is None:
                card.fail(f"T{k + 1}", text, f"TFLAG = 1 makes it a factor of PSHELL {pid} T, "
                                             "which is blank")
            value, note = value * nominal, f" (× PSHELL {pid} T)"
        else:
            value, note = value * si.length, ""
        out[k] = card.check(11 + k, f"T{k + 1}", value, RANGES[(card.name, "T")],
                            note=note)
    return out


def _check_shell(card: Card, si: _Units) -> tuple[float | None, float, float]:
    """(T m or None, 12I/T³, NSM kg/m²) of a PSHELL card, each in its range."""
    t = card.real(3)
    if t is not None:
        t = card.check(3, "T", t * si.length, RANGES[("PSHELL", "T")])
    ratio = card.check(5, "12I/T**3", card.real(5, 1.0),
                       RANGES[("PSHELL", "12I/T**3")])
    nsm = card.check(8, "NSM", card.real(8, 0.0) * si.mass / si.length**2,
                     RANGES[("PSHELL", "NSM")], note=si.wtmass_note)
    return t, ratio, nsm


def _check_material(card: Card, si: _Units) -> tuple[float, float, float]:
    """(E Pa, ν, ρ kg/m³) of a MAT1 card, each in its range (a blank ν from E and G)."""
    E, G, nu = (card.real(i) for i in (2, 3, 4))
    if E is None:
        card.fail("E", "", "required (a plate needs Young's modulus)")
    E_si = card.check(2, "E", E * si.pressure, RANGES[("MAT1", "E")])
    if G is not None:
        card.check(3, "G", G * si.pressure, RANGES[("MAT1", "G")])
    if nu is None:
        if G is None:
            card.fail("NU", "", "blank, and G blank too: give one of them")
        nu = E / (2.0 * G) - 1.0
        if not (-1.0 < nu < 0.5):
            card.fail("G", card.text(3), f"gives NU = E/(2G) - 1 = {nu:.6g}: must be in (-1, 0.5)")
    elif not (-1.0 < nu < 0.5):
        card.fail("NU", card.text(4), "must be in (-1, 0.5)")
    elif G is not None and abs(G * 2.0 * (1.0 + nu) / E - 1.0) > 1e-4:
        card.fail("G", card.text(3), f"differs from E/(2(1+NU)) = {E / (2.0 * (1.0 + nu)):.6g}: "
                                     "an independent G is not supported")
    rho = card.real(5)
    if rho is None:
        card.fail("RHO", "", "required for modes")
    rho_si = card.check(5, "RHO", rho * si.mass / si.length**3, RANGES[("MAT1", "RHO")],
                        note=si.wtmass_note)
    return E_si, float(nu), rho_si


def _shell_material(deck: Deck, prop, si: _Units) -> tuple[float, float, float]:
    """(E Pa, ν, ρ kg/m³) of the MAT1 that a PSHELL with MID1 = MID2 (or MID1 blank) names."""
    card = deck.card("PSHELL", prop.pid)
    if prop.mid2 is None or prop.mid2 <= 0:
        card.fail("MID2", card.text(4), "a plate needs bending stiffness (MID2)")
    if prop.mid1 not in (None, 0, prop.mid2):
        card.fail("MID1", card.text(2), f"differs from MID2 = {prop.mid2}: unsupported")
    mat = deck.model.materials.get(prop.mid2)
    if mat is None:
        raise BdfImportError(f"{card.where}: PSHELL {prop.pid}: MAT1 {prop.mid2} is missing")
    if mat.type != "MAT1":
        raise BdfImportError(f"{card.where}: PSHELL {prop.pid}: material {prop.mid2} is a {mat.type}, "
                             "only MAT1 is supported")
    return _check_material(deck.card("MAT1", mat.mid), si)


def _conm2(card: Card, si: _Units) -> tuple[float, np.ndarray, np.ndarray]:
    """(mass kg, offset m, inertia kg·m² about the mass centre) of a CONM2 card, in range."""
    if card.text(3) and int(card.text(3)) != 0:
        card.fail("CID", card.text(3), "only 0 (the basic system) is supported")
    m = card.check(4, "M", card.real(4, 0.0) * si.mass,
                   RANGES[("CONM2", "M")], note=si.wtmass_note)
    offset = np.array([card.check(5 + k, f"X{k + 1}",
                                  card.real(5 + k, 0.0) * si.length,
                                  RANGES[("CONM2", "X")]) for k in range(3)])
    names = ("I11", "I21", "I22", "I31", "I32", "I33")
    i11, i21, i22, i31, i32, i33 = (
        card.check(9 + k, names[k],
                   card.real(9 + k, 0.0) * si.mass * si.length**2,
                   RANGES[("CONM2", "I")], note=si.wtmass_note) for k in range(6))
    # Nastran CONM2 stores I11, -I21, I22, -I31, -I32, I33 conventionally as the
    # inertia tensor entries with the products' signs already negative.
    inertia = np.array([[i11, -i21, -i31], [-i21, i22, -i32], [-i31, -i32, i33]])
    lowest = float(np.linalg.eigvalsh(inertia)[0])
    if lowest < -1e-9 * float(np.abs(inertia).max()):
        card.fail("I11..I33", " ".join(card.text(9 + k) or "(blank)" for k in range(6)),
                  f"not an inertia: a principal moment of {lowest:.4g} kg·m² < 0", fields=True)
    return m, offset, inertia


def _point_masses(deck: Deck, index, si: _Units):
    for eid, mass in sorted(deck.model.masses.items()):
        if mass.type != "CONM2":
            raise BdfImportError(f"{deck.label}: {mass.type} {eid}: unsupported mass element")
        card = deck.card("CONM2", eid)
        if mass.nid not in index:
            raise BdfImportError(f"{card.where}: CONM2 {eid}: GRID {mass.nid} is not defined")
        m, offset, inertia = _conm2(card, si)
        yield PointMass(node=index[mass.nid], mass=m, offset=offset, inertia=inertia)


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
