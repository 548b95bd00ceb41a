"""An independent k quadrature for the fixed-frame kernels (tests of pip_tunnel.moving_frame.lattice and
pip_tunnel.ground.fixed_frame): composite 8-point Gauss-Legendre on panels of 0.01 rad/m over (0, K), graded down
to the distance |Im z| of each near-real pole z from the real axis (panel edges at Re z ± s|Im z|, s = 0, 1, 2,
4, …, 64), so that the integrand's sharp peaks are resolved without any pole subtraction."""
from __future__ import annotations

import numpy as np


def graded_nodes(K: float, poles) -> tuple[np.ndarray, np.ndarray]:
    """Nodes k [rad/m] and weights of the quadrature of ∫_0^K f(k) dk (module docstring), both shape (n,)."""
    edges = set(np.linspace(0, K, int(K / 0.01) + 1))
    for z in poles:
        for s in (0, 1, 2, 4, 8, 16, 32, 64):
            for sg in (-1, 1):
                e = z.real + sg * s * abs(z.imag)
                if 0 < e < K:
                    edges.add(e)
    edges = np.array(sorted(edges))
    gx, gw = np.polynomial.legendre.leggauss(8)
    h = 0.5 * (edges[1:] - edges[:-1])
    kq = (((edges[1:] + edges[:-1]) / 2)[:, None] + h[:, None] * gx[None]).ravel()
    return kq, (h[:, None] * gw[None]).ravel()
