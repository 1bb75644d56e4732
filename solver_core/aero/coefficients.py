"""Rigid-body aerodynamic coefficients of a wing from any AeroModel (steady and oscillatory).

Conventions (docs/NOTATION.md, issue 3 contract): time dependence e^{iωt}; k = ω b/U with
b = c_ref/2; plunge z = h e^{iωt}, h = one reference chord, positive up; pitch about the line
x_p(y) = x_le(y) + XC·c(y) (XC a fraction of the local chord), 1 rad, nose up, so that
z = −(x − x_p(y)) θ. C_L positive up; C_M positive nose up about the pivot of the root chord
x_p(0); both on q·S (and q·S·c_ref), S the planform area of the half wing modelled. Sectional
c_l, c_m on the local chord at each span station η = y/s of the model's force points, from
the nodal forces of the station (their sum is the load of the station's hat-shaped strip).
"""
from __future__ import annotations

import math

import numpy as np

from solver_core.errors import InputError
from solver_core.numtext import given

__all__ = ["rigid_motion", "oscillatory_coefficients", "steady_derivatives",
           "thickness_drag_coefficient", "MOTIONS", "CoefficientInputError"]

MOTIONS = ("plunge", "pitch")
#: Pitch axes (chord fractions from the leading edge) a rigid pitch may take: ten chords
#: ahead of the wing to ten behind (a pivot of 1e270 chords overflowed the motion).
PIVOT_RANGE = (-10.0, 10.0)


class CoefficientInputError(InputError):
    """Invalid motion or pivot for the rigid-body coefficients."""


def rigid_motion(wing, points: np.ndarray, motion: str, pivot: float = 0.0):
    """(w, ∂w/∂x) at the points (n,) for ``motion`` "plunge" (h = c_ref) or "pitch" (1 rad)."""
    if motion not in MOTIONS:
        raise CoefficientInputError(f"motion = {motion!r}: must be one of {', '.join(MOTIONS)}")
    if isinstance(pivot, bool) or not isinstance(pivot, (int, float)) or not (
            math.isfinite(pivot) and PIVOT_RANGE[0] <= pivot <= PIVOT_RANGE[1]):
        raise CoefficientInputError(f"pivot = {given(pivot)}: must be a chord fraction from "
                                    f"{PIVOT_RANGE[0]:g} to {PIVOT_RANGE[1]:g}")
    x, y = points[:, 0], points[:, 1]
    if motion == "plunge":
        return np.full(x.shape, wing.reference_chord), np.zeros_like(x)
    x_p = wing.planform.leading_edge_x(y) + pivot * wing.planform.chord(y)
    return -(x - x_p), -np.ones_like(x)


def _stations(points: np.ndarray, semispan: float):
    y = points[:, 1]
    ys = np.unique(np.round(y, 12))
    station = np.searchsorted(ys, np.round(y, 12))
    edges = np.concatenate([[ys[0]], 0.5 * (ys[1:] + ys[:-1]), [ys[-1]]])
    width = np.diff(edges)
    return ys, station, width


def oscillatory_coefficients(model, wing, mach: float, k: float, motion: str,
                             pivot: float = 0.0) -> dict:
    """{"CL", "CM", "sections"} complex, for one rigid motion at (M, k) (module conventions)."""
    pts = model.points
    w, wx = rigid_motion(wing, pts, motion, pivot)
    b = 0.5 * wing.reference_chord
    f = np.asarray(model.force_per_dynamic_pressure(mach, k, b, w[:, None], wx[:, None]))[:, 0]
    plan = wing.planform
    area, c_ref = plan.area, wing.reference_chord
    x = pts[:, 0]
    x_root = float(plan.leading_edge_x(0.0) + pivot * plan.chord(0.0))
    out = {"CL": complex(f.sum() / area),
           "CM": complex(-(f * (x - x_root)).sum() / (area * c_ref))}
    ys, station, width = _stations(pts, plan.semispan)
    sections = []
    for j, yj in enumerate(ys):
        sel = station == j
        c = float(plan.chord(yj))
        if c <= 1e-9 * plan.root_chord or width[j] <= 0.0:
            continue
        x_p = float(plan.leading_edge_x(yj) + pivot * c)
        lift = f[sel].sum() / width[j]
        moment = -(f[sel] * (x[sel] - x_p)).sum() / width[j]
        sections.append({"eta": float(yj / plan.semispan), "cl": complex(lift / c),
                         "cm": complex(moment / c ** 2)})
    out["sections"] = sections
    return out


def thickness_drag_coefficient(model, wing, mach: float) -> float:
    """Wave drag of the thickness at zero lift / (q S), linear theory, both surfaces.

    BEM: the source solution of the thickness (eq. 9 symmetric part, no eq. 23 factor).
    Piston theory: first-order piston pressure C_p = (2 C1/M) dz_t/dx on each surface, so
    C_D = (4 C1/(M S)) ∫ (dz_t/dx)² dA, C1 = 1 or M/β (Van Dyke).
    """
    area = wing.planform.area
    if getattr(model, "method", None) == "bem":
        return model.thickness_drag_per_dynamic_pressure(mach) / area
    from solver_core.aero.bem.common.forces import planform_gauss_points
    from solver_core.aero.bem.common.planform import build_surface_mesh

    mesh = build_surface_mesh(wing, max(wing.aero_mesh.n_chord, 24), wing.aero_mesh.n_span)
    gx, gy, jw, _, _ = planform_gauss_points(mesh)
    g2 = float(np.sum(np.asarray(wing.half_thickness_slope_x(gx, gy)) ** 2 * jw))
    c1 = mach / math.sqrt(mach * mach - 1.0) if getattr(model, "van_dyke", False) else 1.0
    return 4.0 * c1 * g2 / (mach * area)


def steady_derivatives(model, wing, mach: float) -> dict:
    """{"CL_alpha", "CM_alpha" (about the root leading edge), "CD_thickness"} per rad."""
    res = oscillatory_coefficients(model, wing, mach, 0.0, "pitch", 0.0)
    return {"CL_alpha": res["CL"].real, "CM_alpha": res["CM"].real,
            "CD_thickness": thickness_drag_coefficient(model, wing, mach),
            "sections": [{"eta": s["eta"], "cl_alpha": s["cl"].real,
                          "cm_alpha": s["cm"].real} for s in res["sections"]]}
