"""Crystalline order of a 2D packing: the hexatic bond-orientational order parameter ψ₆.

For grain j, ψ₆(j) = Σ_k w_jk exp(6i θ_jk) over its Voronoi neighbours k, θ_jk the direction of the
bond j→k and w_jk the length of the Voronoi edge j and k share divided by the perimeter of j's cell
(Mickel et al., J. Chem. Phys. 138, 044501, 2013). The edge-length weights make ψ₆ continuous in the
positions: the two diagonal neighbours that a square lattice's degenerate Delaunay triangulation
adds by chance share an edge of length zero and count nothing. |ψ₆(j)| = 1 on a perfect triangular
lattice (six equal edges 60° apart), 0 on a square lattice; the packing's single number is the mean
of |ψ₆(j)| over its interior grains, away from the walls, the floor and the free surface."""

import numpy as np
from scipy.spatial import Voronoi

from granular.physics.cells import free_surface


def bond_order(x, h, m=6):
    """Complex ψ_m of every point (edge-length weighted Voronoi neighbours); NaN for points whose
    Voronoi cell is unbounded (the convex hull)."""
    pts = np.column_stack([np.asarray(x, float), np.asarray(h, float)])
    n = len(pts)
    vor = Voronoi(pts)
    pairs = np.asarray(vor.ridge_points)
    verts = np.asarray(vor.ridge_vertices)
    finite = (verts >= 0).all(axis=1)
    unbounded = np.zeros(n, bool)
    unbounded[pairs[~finite].ravel()] = True
    p, q = pairs[finite, 0], pairs[finite, 1]
    ends = vor.vertices[verts[finite]]
    w = np.hypot(ends[:, 0, 0] - ends[:, 1, 0], ends[:, 0, 1] - ends[:, 1, 1])
    bond = pts[q] - pts[p]
    z = np.exp(1j * m * np.arctan2(bond[:, 1], bond[:, 0]))  # seen from p; from q: (−1)^m z
    zq = z if m % 2 == 0 else -z
    perimeter = np.bincount(p, w, n) + np.bincount(q, w, n)
    total = (
        np.bincount(p, w * z.real, n)
        + np.bincount(q, w * zq.real, n)
        + 1j * (np.bincount(p, w * z.imag, n) + np.bincount(q, w * zq.imag, n))
    )
    with np.errstate(invalid="ignore", divide="ignore"):
        psi = total / perimeter
    psi[unbounded | (perimeter <= 0)] = np.nan
    return psi


def interior(x, h, r, x_min, x_max, floor_h, margin):
    """Grains at least `margin` from both walls, the floor and the free surface above them."""
    x, h = np.asarray(x, float), np.asarray(h, float)
    column = 2 * float(np.mean(r))
    xs, zs = free_surface(x, h, r, x_min, x_max, column)
    surface = np.interp(x, xs, zs)
    return (x > x_min + margin) & (x < x_max - margin) & (h > floor_h + margin) & (h < surface - margin)


def hexatic_order(x, h, r, x_min, x_max, floor_h=0.0, margin_diameters=2.0):
    """Mean |ψ₆| over the interior grains (margin in mean diameters), and how many were averaged."""
    psi = np.abs(bond_order(x, h))
    inside = interior(x, h, r, x_min, x_max, floor_h, margin_diameters * 2 * float(np.mean(r)))
    inside &= np.isfinite(psi)
    return (float(np.mean(psi[inside])) if inside.any() else float("nan")), int(inside.sum())


def shared_order(x, h, r, x_min, x_max, floor_h=0.0, margin_diameters=2.0):
    """(|⟨ψ₆⟩|, lattice angle arg⟨ψ₆⟩/6 in degrees) over the interior grains: 1 and the rows'
    angle to the floor for one crystal of one orientation, near 0 for domains of many."""
    psi = bond_order(x, h)
    inside = interior(x, h, r, x_min, x_max, floor_h, margin_diameters * 2 * float(np.mean(r)))
    inside &= np.isfinite(psi)
    if not inside.any():
        return float("nan"), float("nan")
    shared = np.mean(psi[inside])
    return float(abs(shared)), float(np.degrees(np.angle(shared)) / 6)
