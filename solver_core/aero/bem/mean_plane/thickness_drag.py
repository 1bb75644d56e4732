"""Thickness wave drag of the mean-plane BEM from its symmetric (source) potential."""
from __future__ import annotations

import numpy as np

__all__ = ["thickness_drag"]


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
