"""The paper's error study (section 3.1, Tables 1–3) with this package's integrators.

The paper's element has corners (2,0,0), (2,1,0), (2,1,1), (2,0,1) and the collocation
point at the origin, so the element lies in the *aft* cone of the origin. R' is even in
ΔX, so the reflection X → −X maps it onto the fore-cone problem used here, element at
X = −2, collocation point at the origin, same corner order (ξ1 along +Y, ξ2 along +Z).
The doublet numerator R·a1×a2 changes sign under the reflection (a1×a2 = +X stays,
R_X flips). The paper's I2, I3 signs additionally correspond to ξ1, ξ2 running the
other way (their I2 < 0 < I1 needs the kernel, which grows towards the corner Y = Z = 1,
to be weighted by −Y). Both together: I(paper orientation) = (−I1, I2, I3, −I4)(here),
the map :data:`PAPER_ORIENTATION` applied to every printed value.

Regions. The paper's Fig. 2 is not in the text we have, only its captions: Arrangement 1
and 2 split the element into two regions, "such that all of the possible forms of
intersection of the element by the Mach cone can be generated", Arrangement 2 with a
gap ε = 1 % of d, Arrangement 3 into three. The split curves chosen here are Mach-cone
intersections themselves: the fore-cone of an auxiliary apex meets the plane X = −2 in
a circle, and each region is the part of the element inside or outside such circles —
exactly the cut patterns the method must handle:

* Arrangement 1: circle centred on corner (−1,−1) cutting the two adjacent edges
  (a corner cut off), region I inside, region II outside; radius chosen so that region I
  carries the paper's Region-I share of I1 (0.19607 of 0.33984).
* Arrangement 2: circle crossing the two opposite edges ξ2 = ±1 at ξ1 = −1 + 2ε
  (ε = 1 % of the side d) from the corners (−1, ±1): a thin lens along the edge ξ1 = −1,
  the cone curve grazing past two corners.
* Arrangement 3: two concentric circles about corner (−1,−1), radii 0.35 and 1.1 (side 1):
  region I inside the inner one (a small corner cut), II the ring between them (a region
  bounded by two cone curves and four edge pieces), III outside the outer one (the
  opposite corner cut off by a curve crossing edges ξ1 = +1 and ξ2 = +1).
See :data:`ARRANGEMENTS` for the auxiliary apexes.

Each region integral is computed with the cone-aware line quadrature (region boundaries
are extra cut points of the lines and extra breakpoints of the outer rule), the whole
element both by quadrature and by the corner formula (eq. 17 and the J relations).
"""
from __future__ import annotations

import numpy as np

from solver_core.aero.bem.reference.element_integrals import (
    bilinear_coefficients, integrate_element,
)
from solver_core.aero.bem.reference.finite_part import steady_doublet_moments

__all__ = ["PAPER_CORNERS", "CORNERS", "COLLOCATION", "ARRANGEMENTS", "PAPER_TABLES",
           "doublet_moments", "error_study"]

PAPER_CORNERS = np.array([(2.0, 0.0, 0.0), (2.0, 1.0, 0.0), (2.0, 1.0, 1.0), (2.0, 0.0, 1.0)])
#: The reflected element used here (fore-cone of the origin).
CORNERS = PAPER_CORNERS * np.array([-1.0, 1.0, 1.0])
COLLOCATION = np.zeros(3)
_PLANE_X = -2.0
#: Sign map from the fore-cone values computed here to the paper's orientation.
PAPER_ORIENTATION = np.array([-1.0, 1.0, 1.0, -1.0])


def _apex(y, z, radius):
    """Apex whose fore-cone meets the plane X = −2 in the circle (centre (y, z), radius)."""
    return np.array([_PLANE_X + radius, y, z])


# radius of the arrangement-1 circle: fitted once so that region I carries the paper's
# Region-I value of I1 (a geometric choice, the figure being unavailable)
_R1 = 0.9157
_EPS = 0.01
ARRANGEMENTS = {
    1: [("I", [(_apex(0.0, 0.0, _R1), True)]),
        ("II", [(_apex(0.0, 0.0, _R1), False)])],
    2: [("I", [(_apex(-1.0, 0.5, np.hypot(1.0 + _EPS, 0.5)), True)]),
        ("II", [(_apex(-1.0, 0.5, np.hypot(1.0 + _EPS, 0.5)), False)])],
    3: [("I", [(_apex(0.0, 0.0, 0.35), True)]),
        ("II", [(_apex(0.0, 0.0, 0.35), False), (_apex(0.0, 0.0, 1.1), True)]),
        ("III", [(_apex(0.0, 0.0, 1.1), False)])],
}

#: The paper's printed values (Tables 1–3): region values, sum, "exact", error %.
PAPER_TABLES = {
    1: {"regions": {"I": [1.9607e-1, 3.0673e-2, 5.7799e-2, -4.3045e-3],
                    "II": [1.4376e-1, -5.8328e-2, -8.5463e-2, 8.0583e-3]},
        "sum": [3.3984e-1, -2.7655e-2, -2.7664e-2, 3.7539e-3],
        "exact": [3.3984e-1, -2.7655e-2, -2.7655e-2, 3.8890e-3],
        "error_percent": [0.00, 0.00, 0.03, 3.47]},
    2: {"regions": {"I": [1.4333e-1, 4.5032e-2, 4.5224e-2, -4.0853e-3],
                    "II": [1.9647e-1, -7.2687e-2, -7.2889e-2, 7.8444e-3]},
        "sum": [3.3980e-1, -2.7655e-2, -2.7665e-2, 3.7591e-3],
        "exact": [3.3984e-1, -2.7655e-2, -2.7655e-2, 3.8890e-3],
        "error_percent": [0.01, 0.00, 0.04, 3.34]},
    3: {"regions": {"I": [3.6163e-2, -2.5969e-3, 3.1638e-2, -2.2717e-3],
                    "II": [1.4660e-1, 4.5409e-2, 1.0970e-2, -1.3857e-2],
                    "III": [1.5706e-1, -7.0276e-2, -7.0462e-2, 1.9879e-2]},
        "sum": [3.3982e-1, -2.7463e-2, -2.7855e-2, 3.7508e-3],
        "exact": [3.3984e-1, -2.7655e-2, -2.7655e-2, 3.8890e-3],
        "error_percent": [0.01, 0.69, 0.72, 3.55]},
}


def doublet_moments(corners, collocation, regions=(), order=(20, 20)):
    """(I1, I2, I3, I4) = FP∫ (1, ξ1, ξ2, ξ1ξ2) ∂/∂N'(H/R') dΣ (eqs. 15–16), steady.

    ``regions``: (apex, inside) pairs restricting the domain (see
    :func:`solver_core.aero.bem.reference.element_integrals.integrate_element`). Shape (4,) floats.
    """
    coeffs = bilinear_coefficients(corners)

    def integrand(t, v, R, n, W1, W3):
        Rn = np.einsum("ij,ij->i", R, n)
        base = W3 * Rn
        return np.array([base.sum(), (base * t).sum(), v * base.sum(), v * (base * t).sum()])

    total = integrate_element(coeffs, np.asarray(collocation, float), integrand, order,
                              regions=regions)
    return np.zeros(4) if total is None else np.asarray(total, float)


def error_study(order=(20, 20)) -> dict:
    """Tables 1–3 recomputed: per arrangement the region values of I1..I4, their sum, the
    whole element (quadrature and corner formula), the relative error of the sum, and
    the paper's printed values beside them (in the paper's orientation, see module doc)."""
    sgn = PAPER_ORIENTATION
    whole_quad = sgn * doublet_moments(CORNERS, COLLOCATION, order=order)
    whole_corner = sgn * steady_doublet_moments(CORNERS, COLLOCATION)
    out = {"element_corners_paper": PAPER_CORNERS, "collocation_paper": np.zeros(3),
           "orientation": "paper orientation: (I1..I4) = (-I1, I2, I3, -I4) of the fore-cone "
                          "values of the X-reflected element (normal and local axes reversed)",
           "whole_element": {"quadrature": whole_quad, "corner_formula": whole_corner},
           "arrangements": []}
    for number, regions in ARRANGEMENTS.items():
        values = {name: sgn * doublet_moments(CORNERS, COLLOCATION, regions=reg, order=order)
                  for name, reg in regions}
        total = sum(values.values())
        rel = np.abs(total - whole_quad) / np.abs(whole_quad)
        out["arrangements"].append({
            "arrangement": number,
            "regions": {name: {"I1": v[0], "I2": v[1], "I3": v[2], "I4": v[3],
                               "split": [{"apex": a, "inside": bool(i)} for a, i in
                                         dict(regions)[name]]}
                        for name, v in values.items()},
            "sum": total, "whole": whole_quad, "relative_error": rel,
            "paper": PAPER_TABLES[number],
        })
    return out
