"""Sparse stiffness and mass matrices of a :class:`PlateModel` with pyfe3d elements.

Quadrilaterals are pyfe3d ``Quad4`` (Nastran-CQUAD4-like first-order shear
deformation plate, 6 DOF per node, physics-based Allman/Hughes-Brezzi drilling
stiffness, so the drilling rotation has no spurious zero-energy mode) for membrane,
bending and drilling, with the transverse shear by MITC4 assumed strains
(:mod:`.mitc4_shear`, which says why) unless ``quad_shear="pyfe3d"``; triangles are ``Tria3DSG`` (discrete shear gap, the triangle
pyfe3d recommends). Each element gets a ShellProp built by
:func:`solver_core.structure.section.shell_property` from its own corner thicknesses.
Concentrated masses are added to the mass matrix as (6, 6) node blocks.
"""
from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix, csc_matrix

from solver_core.structure.errors import StructureInputError
from solver_core.structure.mitc4_shear import shear_stiffness
from solver_core.structure.plate_model import DOF_PER_NODE, PlateModel
from solver_core.structure.section import (quad_thickness_moments, shell_property,
                                           thickness_moments)

__all__ = ["assemble", "QUAD_SHEAR_MODELS"]


def _element_label(model: PlateModel, e: int) -> str:
    kind = "CTRIA3" if model.elements[e, 3] < 0 else "CQUAD4"
    return f"{kind} {int(model.element_ids[e])}"


def _rotation(elem) -> np.ndarray:
    """(3, 3) element-to-global rotation, columns = element axes."""
    return np.array([[elem.r11, elem.r12, elem.r13],
                     [elem.r21, elem.r22, elem.r23],
                     [elem.r31, elem.r32, elem.r33]])


_TRANSVERSE_LOCAL = np.ravel([[6 * i + 2, 6 * i + 3, 6 * i + 4] for i in range(4)])
_SIGNIFICANT = 12      # digits of a section key: equal sections share one ShellProp


def _mitc4_global(elem, local_xy: np.ndarray, shear_rigidity: float) -> np.ndarray:
    """(24, 24) global-axes MITC4 shear stiffness of one quadrilateral: T K Tᵀ with T
    block-diagonal of the element rotation (8 blocks of 3 × 3, as pyfe3d rotates)."""
    k_local = np.zeros((24, 24))
    k_local[np.ix_(_TRANSVERSE_LOCAL, _TRANSVERSE_LOCAL)] = shear_stiffness(local_xy, shear_rigidity)
    rotation = _rotation(elem)
    blocks = k_local.reshape(8, 3, 8, 3)
    return np.einsum("ia,AaBb,jb->AiBj", rotation, blocks, rotation).reshape(24, 24)


QUAD_SHEAR_MODELS = ("mitc4", "pyfe3d")


def assemble(model: PlateModel, *, quad_shear: str = "mitc4") -> tuple[csc_matrix, csc_matrix]:
    """Global stiffness K (N/m, N, N·m blocks) and mass M (kg, kg·m, kg·m²), both
    (6·n_nodes, 6·n_nodes) sparse symmetric, unconstrained; DOF order node-major
    (u, v, w, r_x, r_y, r_z). ``quad_shear``: "mitc4" (default) or "pyfe3d" (Quad4's
    own one-point shear, kept for comparison)."""
    if quad_shear not in QUAD_SHEAR_MODELS:
        raise StructureInputError(f"quad_shear = {quad_shear!r}: must be one of {QUAD_SHEAR_MODELS}")
    from pyfe3d import INT, Quad4, Quad4Data, Quad4Probe, Tria3DSG, Tria3DSGData, Tria3DSGProbe

    n_dof = DOF_PER_NODE * model.n_nodes
    coords = np.ascontiguousarray(model.node_xyz, dtype=float).ravel()
    quad_data, tria_data = Quad4Data(), Tria3DSGData()
    quad_probe, tria_probe = Quad4Probe(), Tria3DSGProbe()
    triangles = model.is_triangle
    n_tri = int(triangles.sum())
    n_quad = len(triangles) - n_tri
    k_size = n_quad * quad_data.KC0_SPARSE_SIZE + n_tri * tria_data.KC0_SPARSE_SIZE
    m_size = n_quad * quad_data.M_SPARSE_SIZE + n_tri * tria_data.M_SPARSE_SIZE
    k_rows, k_cols = np.zeros(k_size, dtype=INT), np.zeros(k_size, dtype=INT)
    m_rows, m_cols = np.zeros(m_size, dtype=INT), np.zeros(m_size, dtype=INT)
    k_vals, m_vals = np.zeros(k_size), np.zeros(m_size)
    mass_type = 0 if model.consistent_mass else 1

    quad_moments = np.zeros((len(triangles), 2))
    if n_quad:
        corners = model.node_xyz[model.elements[~triangles]]
        quad_moments[~triangles] = np.column_stack(
            quad_thickness_moments(corners, model.corner_thickness[~triangles]))
    k_at = m_at = 0
    extra_rows, extra_cols, extra_vals = [], [], []
    properties: dict = {}
    for e, nodes in enumerate(model.elements):
        if triangles[e]:
            elem, data, n_corner = Tria3DSG(tria_probe), tria_data, 3
        else:
            elem, data, n_corner = Quad4(quad_probe), quad_data, 4
        corner = [int(i) for i in nodes[:n_corner]]
        elem.eid = int(model.element_ids[e])
        elem.n1, elem.n2, elem.n3 = corner[0], corner[1], corner[2]
        elem.c1, elem.c2, elem.c3 = (DOF_PER_NODE * i for i in corner[:3])
        if n_corner == 4:
            elem.n4 = corner[3]
            elem.c4 = DOF_PER_NODE * corner[3]
        elem.init_k_KC0, elem.init_k_M = k_at, m_at
        elem.update_rotation_matrix(coords)
        elem.update_probe_xe(coords)
        elem.update_area()
        if not elem.area > 0.0:
            raise StructureInputError(f"{_element_label(model, e)}: area = {elem.area!r} m^2: degenerate element")
        local_xy = np.asarray(elem.probe.xe).reshape(-1, 3)[:n_corner, :2]
        if n_corner == 4:
            mean_t, mean_t3 = quad_moments[e]
        else:
            mean_t, mean_t3 = thickness_moments(local_xy, model.corner_thickness[e, :3])
        mean_t, mean_t3 = (float(f"{v:.{_SIGNIFICANT}g}") for v in (mean_t, mean_t3))
        if model.bending_thickness == "mean":
            mean_t3 = mean_t**3
        mitc4 = n_corner == 4 and quad_shear == "mitc4"
        key = (mean_t, mean_t3, float(model.youngs_modulus[e]), float(model.poisson_ratio[e]),
               float(model.density[e]), float(model.bending_factor[e]),
               float(model.nonstructural_mass[e]), mitc4)
        if key not in properties:    # elements of equal section share one ShellProp
            prop = shell_property(*key[:5], bending_factor=key[5], nonstructural_mass=key[6],
                                  element=_element_label(model, e))
            shear_rigidity = prop.A55
            if mitc4:                # the MITC4 term below replaces Quad4's own shear
                prop.A44 = prop.A45 = prop.A55 = 0.0
            properties[key] = (prop, shear_rigidity)
        prop, shear_rigidity = properties[key]
        if mitc4:
            dof = np.ravel([[DOF_PER_NODE * i + d for d in range(DOF_PER_NODE)] for i in corner])
            block = _mitc4_global(elem, local_xy, shear_rigidity)
            extra_rows.append(np.repeat(dof, 24))
            extra_cols.append(np.tile(dof, 24))
            extra_vals.append(block.ravel())
        elem.update_KC0(k_rows, k_cols, k_vals, prop)
        elem.update_M(m_rows, m_cols, m_vals, prop, mass_type)
        k_at += data.KC0_SPARSE_SIZE
        m_at += data.M_SPARSE_SIZE

    if extra_vals:
        k_rows = np.concatenate([k_rows] + extra_rows)
        k_cols = np.concatenate([k_cols] + extra_cols)
        k_vals = np.concatenate([k_vals] + extra_vals)
    stiffness = coo_matrix((k_vals, (k_rows, k_cols)), shape=(n_dof, n_dof)).tocsc()
    mass = coo_matrix((m_vals, (m_rows, m_cols)), shape=(n_dof, n_dof)).tolil()
    for point in model.point_masses:
        block = slice(DOF_PER_NODE * point.node, DOF_PER_NODE * (point.node + 1))
        mass[block, block] = mass[block, block].toarray() + point.matrix()
    return stiffness, mass.tocsc()
