"""Pressures and nodal forces from the BEM potential (eqs. 19, 23–28).

With Φ = φ/U (m) bilinear on the planform elements (eq. 24), time dependence e^{iωt} and
ω/U = k/b, the linearized Bernoulli relation (eq. 19) gives on each surface

    C_p = −2 (i (k/b) Φ + ∂Φ/∂x),

and the lifting pressure of the antisymmetric (motion) part Φ_a = Φ_upper = −Φ_lower is

    ΔC_p = C_p,lower − C_p,upper = 4 F (i (k/b) Φ_a + ∂Φ_a/∂x),   F the eq. 23 factor (or 1).

Nodal forces (eq. 26) F_n = ∫ N_n Δp dA, assembled (eqs. 27–28) as
F/q = 4 (i (k/b) C + D) Φ_a with C_mn = ∫ N_m F N_n dA, D_mn = ∫ N_m F ∂N_n/∂x dA (m², m),
integrated by 3×3 Gauss on each planform quadrilateral (two sides of constant y, so
y is linear in η and x is linear in ξ along each row).
"""
from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp

__all__ = ["force_matrices", "row_lifting_pressure", "thickness_drag"]

_G = np.array([-math.sqrt(0.6), 0.0, math.sqrt(0.6)])
_W = np.array([5.0, 8.0, 5.0]) / 9.0


def _gauss_points(mesh):
    """Per element and Gauss point: x, y (m), |J| w (m²), shape N (4,), ∂N/∂x (4,) (1/m)."""
    y1, y2, xf1, xa1, xf2, xa2 = (np.asarray(a, float) for a in mesh.element_geometry())
    s = 0.5 * (_G + 1.0)
    w = 0.5 * _W
    S, T = np.meshgrid(s, s, indexing="ij")
    WW = np.outer(w, w)
    S, T, WW = S.ravel(), T.ravel(), WW.ravel()
    xf = xf1[:, None] + T[None, :] * (xf2 - xf1)[:, None]
    xa = xa1[:, None] + T[None, :] * (xa2 - xa1)[:, None]
    width = xa - xf
    x = xf + S[None, :] * width
    y = y1[:, None] + T[None, :] * (y2 - y1)[:, None]
    jw = width * (y2 - y1)[:, None] * WW[None, :]
    N = np.stack([(1 - S) * (1 - T), S * (1 - T), S * T, (1 - S) * T], axis=-1)  # (9, 4)
    dNds = np.stack([-(1 - T), (1 - T), T, -T], axis=-1)
    safe = np.where(width > 0.0, width, 1.0)
    dNdx = dNds[None, :, :] / safe[:, :, None]
    return x, y, jw, N, dNdx


def force_matrices(mesh, factor=None):
    """(C, D) sparse (n_nodes, n_nodes): C = ∫ N F Nᵀ dA (m²), D = ∫ N F ∂Nᵀ/∂x dA (m).

    ``factor`` is None (F = 1) or a callable F(x, y) of arrays (the eq. 23 bracket).
    """
    x, y, jw, N, dNdx = _gauss_points(mesh)
    f = np.ones_like(x) if factor is None else np.asarray(factor(x, y), float)
    wf = jw * f                                            # (n_el, 9)
    c_loc = np.einsum("eg,ga,gb->eab", wf, N, N)
    d_loc = np.einsum("eg,ga,egb->eab", wf, N, dNdx)
    q = mesh.quads
    rows = np.repeat(q, 4, axis=1).ravel()
    cols = np.tile(q, (1, 4)).ravel()
    n = mesh.n_nodes
    C = sp.csr_matrix((c_loc.ravel(), (rows, cols)), shape=(n, n))
    D = sp.csr_matrix((d_loc.ravel(), (rows, cols)), shape=(n, n))
    return C, D


def row_lifting_pressure(mesh, phi, k_over_b: float, factor=None):
    """ΔC_p along each span row of the grid at the midpoints of its chord segments.

    ``phi`` (n_nodes,) complex Φ_a. Returns (y (n_rows,), x_mid (n_rows, n_chord),
    dcp (n_rows, n_chord) complex); ``factor`` as in :func:`force_matrices`.
    """
    node_of = mesh.node_of
    gx = mesh.grid_x
    p = np.asarray(phi)[node_of]
    dx = np.diff(gx, axis=1)
    safe = np.where(dx > 0.0, dx, 1.0)
    dphidx = np.diff(p, axis=1) / safe
    x_mid = 0.5 * (gx[:, 1:] + gx[:, :-1])
    p_mid = 0.5 * (p[:, 1:] + p[:, :-1])
    y = mesh.grid_y[:, 0]
    f = 1.0 if factor is None else factor(x_mid, np.broadcast_to(y[:, None], x_mid.shape))
    return y, x_mid, 4.0 * f * (1j * k_over_b * p_mid + dphidx)


def thickness_drag(mesh, potential_at, slope, *, n_gauss: int = 4, n_inner: int = 3) -> float:
    """Wave drag / q of the thickness (m²), both surfaces: D/q = 2∫C_p,s σ dA = −4∫σ ∂Φ_s/∂x dA.

    Inside each element (y1 ≤ y ≤ y2, fore edge x_f(y) to aft edge x_a(y)) the x-integral is
    taken by parts, ∫σ ∂Φ/∂x dx = σΦ|_{x_f+}^{x_a−} − ∫Φ ∂σ/∂x dx, and the y-integral by
    ``n_gauss``-point Gauss; the last term (zero for straight-facet sections) by ``n_inner``
    points. ``potential_at(x, y)`` gives Φ_s (m) at planform points (arrays, m); ``slope`` is
    dz_t/dx (x, y), evaluated just inside the element so a ridge on a grid line is seen from
    each side.
    """
    y1, y2, xf1, xa1, xf2, xa2 = (np.asarray(a, float) for a in mesh.element_geometry())
    tg, wg = np.polynomial.legendre.leggauss(n_gauss)
    tg, wg = 0.5 * (tg + 1.0), 0.5 * wg
    sg, ws = np.polynomial.legendre.leggauss(n_inner)
    sg, ws = 0.5 * (sg + 1.0), 0.5 * ws
    h = (y2 - y1)[:, None]
    y = y1[:, None] + tg[None, :] * h
    x_f = xf1[:, None] + tg[None, :] * (xf2 - xf1)[:, None]
    x_a = xa1[:, None] + tg[None, :] * (xa2 - xa1)[:, None]
    width = x_a - x_f
    eps = 1e-3 * np.maximum(width, 1e-300)      # clear of the wing's kink tolerance
    sig_f = np.asarray(slope(x_f + eps, y), float)
    sig_a = np.asarray(slope(x_a - eps, y), float)
    # Interior term only where σ varies inside the element.
    xs = x_f[..., None] + sg * width[..., None]
    ys = np.broadcast_to(y[..., None], xs.shape)
    step = 1e-6 * np.maximum(width, 1e-300)[..., None]
    dsig = (np.asarray(slope(xs + step, ys), float) - np.asarray(slope(xs - step, ys), float)) \
        / (2.0 * step)
    varies = np.abs(dsig * width[..., None]).max(axis=(1, 2)) > 1e-9 * (
        np.abs(sig_f).max() + np.abs(sig_a).max() + 1e-300)
    px = [x_f.ravel(), x_a.ravel(), xs[varies].ravel()]
    py = [y.ravel(), y.ravel(), ys[varies].ravel()]
    key = np.round(np.column_stack([np.concatenate(px), np.concatenate(py)]) / 1e-12).astype(np.int64)
    uniq, inverse = np.unique(key, axis=0, return_inverse=True)
    first = np.zeros(len(uniq), np.int64)
    first[inverse.ravel()] = np.arange(inverse.size)
    allx, ally = np.concatenate(px), np.concatenate(py)
    phi_u = np.asarray(potential_at(allx[first], ally[first]), float)
    phi = phi_u[inverse.ravel()]
    n = x_f.size
    phi_f = phi[:n].reshape(x_f.shape)
    phi_a = phi[n:2 * n].reshape(x_f.shape)
    edge = sig_a * phi_a - sig_f * phi_f
    inner = np.zeros_like(edge)
    if varies.any():
        phi_in = phi[2 * n:].reshape(xs[varies].shape)
        inner[varies] = np.einsum("etk,k->et", phi_in * dsig[varies] * width[varies][..., None], ws)
    per_element = np.einsum("et,t->e", (edge - inner) * h, wg)
    return float(-4.0 * per_element.sum())
