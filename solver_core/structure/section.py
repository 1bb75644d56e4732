"""Plate section properties of one element from its corner thicknesses.

pyfe3d's shell elements take one :class:`pyfe3d.shellprop.ShellProp` per element,
i.e. properties that are constant over the element. The wings here are bevelled
plates whose thickness goes to zero at the leading and trailing edges, so an element
of a bevel has corner thicknesses like (0, 0, t, t) as in Nastran's CQUAD4 T1..T4.
The element is then given the *area averages of the thickness integrals themselves*:

- membrane stiffness and transverse shear stiffness ∝ ⟨t⟩,
- bending stiffness D ∝ ⟨t³⟩ / 12,
- translational mass ρ⟨t⟩ and rotary inertia ρ⟨t³⟩ / 12,

with t(ξ, η) the bilinear (quad) or linear (triangle) interpolation of the corner
values, as Nastran interpolates T1..T4. Cubing the mean thickness instead would
under-estimate D of a bevel element by a factor ⟨t⟩³/⟨t³⟩ = 1/2 for a (0, 0, t, t)
element, making the bevelled edges too flexible; the averages above are exact for
the energy of a uniform curvature over the element.
"""
from __future__ import annotations

import numpy as np

from solver_core.structure.errors import StructureInputError

__all__ = ["thickness_moments", "quad_thickness_moments", "shell_property"]

# Three-point Gauss rule on [-1, 1]: exact for the bilinear t³ (degree 3 per
# direction) times a bilinear Jacobian (degree 1), i.e. degree 4 per direction.
_GAUSS3_POINTS = np.array([-np.sqrt(0.6), 0.0, np.sqrt(0.6)])
_GAUSS3_WEIGHTS = np.array([5.0, 8.0, 5.0]) / 9.0


def _quad_moments(xy: np.ndarray, t: np.ndarray) -> tuple[float, float]:
    xi, eta = np.meshgrid(_GAUSS3_POINTS, _GAUSS3_POINTS, indexing="ij")
    w = np.outer(_GAUSS3_WEIGHTS, _GAUSS3_WEIGHTS)
    # bilinear shape functions N_i(ξ, η) of the corner order 1-2-3-4 (counter-clockwise)
    sx = np.array([-1.0, 1.0, 1.0, -1.0])
    se = np.array([-1.0, -1.0, 1.0, 1.0])
    shape = 0.25 * (1 + sx[:, None, None] * xi) * (1 + se[:, None, None] * eta)
    dshape_dxi = 0.25 * sx[:, None, None] * (1 + se[:, None, None] * eta)
    dshape_deta = 0.25 * se[:, None, None] * (1 + sx[:, None, None] * xi)
    jac = (np.tensordot(xy[:, 0], dshape_dxi, 1) * np.tensordot(xy[:, 1], dshape_deta, 1)
           - np.tensordot(xy[:, 1], dshape_dxi, 1) * np.tensordot(xy[:, 0], dshape_deta, 1))
    weight = w * np.abs(jac)
    area = weight.sum()
    t_gauss = np.tensordot(t, shape, 1)
    return float((weight * t_gauss).sum() / area), float((weight * t_gauss**3).sum() / area)


def quad_thickness_moments(corner_xyz: np.ndarray, corner_thickness: np.ndarray):
    """Vectorised :func:`thickness_moments` for e quadrilaterals.

    ``corner_xyz`` (e, 4, 3) m (any orientation: the area element is |x,ξ × x,η|),
    ``corner_thickness`` (e, 4) m. Returns (⟨t⟩ (e,), ⟨t³⟩ (e,)).
    """
    xyz = np.asarray(corner_xyz, dtype=float)
    t = np.asarray(corner_thickness, dtype=float)
    xi, eta = np.meshgrid(_GAUSS3_POINTS, _GAUSS3_POINTS, indexing="ij")
    w = np.outer(_GAUSS3_WEIGHTS, _GAUSS3_WEIGHTS)
    sx = np.array([-1.0, 1.0, 1.0, -1.0])[:, None, None]
    se = np.array([-1.0, -1.0, 1.0, 1.0])[:, None, None]
    shape = 0.25 * (1 + sx * xi) * (1 + se * eta)                       # (4, 3, 3)
    d_xi = 0.25 * sx * (1 + se * eta)
    d_eta = 0.25 * se * (1 + sx * xi)
    tangent_xi = np.einsum("eic,ipq->epqc", xyz, d_xi)
    tangent_eta = np.einsum("eic,ipq->epqc", xyz, d_eta)
    weight = w * np.linalg.norm(np.cross(tangent_xi, tangent_eta), axis=-1)   # (e, 3, 3)
    t_gauss = np.einsum("ei,ipq->epq", t, shape)
    area = weight.sum(axis=(1, 2))
    return ((weight * t_gauss).sum(axis=(1, 2)) / area,
            (weight * t_gauss**3).sum(axis=(1, 2)) / area)


def _triangle_moments(t: np.ndarray) -> tuple[float, float]:
    # ∫ L1^a L2^b L3^c dA = 2A a! b! c! / (a+b+c+2)!  gives, for linear t,
    # ⟨t³⟩ = (Σ t_i³ + Σ_{i≠j} t_i² t_j + t1 t2 t3) / 10.
    t1, t2, t3 = t
    cubic = (t1**3 + t2**3 + t3**3
             + t1**2 * (t2 + t3) + t2**2 * (t1 + t3) + t3**2 * (t1 + t2)
             + t1 * t2 * t3) / 10.0
    return float(t.mean()), float(cubic)


def thickness_moments(corner_xy: np.ndarray, corner_thickness: np.ndarray) -> tuple[float, float]:
    """Area averages ⟨t⟩ (m) and ⟨t³⟩ (m³) of an element's interpolated thickness.

    ``corner_xy`` (n, 2) corner coordinates in the element plane (m), n = 4 (bilinear
    quadrilateral, corners in connectivity order) or 3 (linear triangle);
    ``corner_thickness`` (n,) m.
    """
    xy = np.asarray(corner_xy, dtype=float)
    t = np.asarray(corner_thickness, dtype=float)
    if t.shape[0] == 4:
        return _quad_moments(xy, t)
    if t.shape[0] == 3:
        return _triangle_moments(t)
    raise ValueError(f"element with {t.shape[0]} corners: expected 3 or 4")


def shell_property(mean_t: float, mean_t3: float, youngs_modulus: float,
                   poisson_ratio: float, density: float, *,
                   bending_factor: float = 1.0, nonstructural_mass: float = 0.0,
                   element: str = "element"):
    """A pyfe3d ShellProp with the integrated properties of a variable-thickness element.

    ``mean_t`` ⟨t⟩ (m), ``mean_t3`` ⟨t³⟩ (m³) from :func:`thickness_moments`; E (Pa),
    ν, ρ (kg/m³); ``bending_factor`` multiplies the bending stiffness (Nastran's
    PSHELL 12I/T³); ``nonstructural_mass`` (kg/m²) adds to the translational mass.
    Membrane A and shear A44 = A55 = 5/6·G⟨t⟩ scale with ⟨t⟩, D with ⟨t³⟩/12,
    intrho = ρ⟨t⟩ + nsm, intrhoz2 = ρ⟨t³⟩/12 (see the module docstring for why).
    """
    from pyfe3d.shellprop_utils import isotropic_plate

    if not (mean_t > 0.0 and mean_t3 > 0.0):
        raise StructureInputError(f"{element}: mean thickness = {mean_t!r} m: must be > 0")
    if not (youngs_modulus > 0.0):
        raise StructureInputError(f"{element}: Young's modulus = {youngs_modulus!r} Pa: must be > 0")
    if not (-1.0 < poisson_ratio < 0.5):
        raise StructureInputError(f"{element}: Poisson ratio = {poisson_ratio!r}: must be in (-1, 0.5)")
    if not (density >= 0.0):
        raise StructureInputError(f"{element}: density = {density!r} kg/m^3: must be >= 0")
    prop = isotropic_plate(thickness=mean_t, E=youngs_modulus, nu=poisson_ratio, rho=density)
    # isotropic_plate sets D = E h³/(12(1-ν²)) and intrhoz2 = ρ h³/12 with h = ⟨t⟩;
    # rescale both to ⟨t³⟩.
    bending_scale = bending_factor * mean_t3 / mean_t**3
    for name in ("D11", "D12", "D16", "D22", "D26", "D66"):
        setattr(prop, name, getattr(prop, name) * bending_scale)
    prop.intrhoz2 = prop.intrhoz2 * mean_t3 / mean_t**3
    prop.intrho = prop.intrho + nonstructural_mass
    return prop
