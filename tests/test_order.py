"""The hexatic order parameter (src/granular/physics/crystal_order.py) on hand-made lattices."""

import numpy as np
import pytest

from granular.physics import crystal_order

pytestmark = pytest.mark.quick  # starts neither YADE nor Snakemake (tests/README.md)

R = 0.005


def triangular(rows=20, cols=30, angle=0.0):
    """Disks of radius R touching on a triangular lattice, rows r√3 apart, on the floor."""
    x = np.array([(-cols + 2 * c + (row % 2)) * R for row in range(rows) for c in range(cols)])
    h = np.array([R + row * np.sqrt(3) * R for row in range(rows) for c in range(cols)])
    c, s = np.cos(angle), np.sin(angle)
    return c * x - s * h, s * x + c * h


def square(rows=20, cols=30):
    x = np.array([(-cols + 1 + 2 * c) * R for row in range(rows) for c in range(cols)])
    h = np.array([R + 2 * row * R for row in range(rows) for c in range(cols)])
    return x, h


def test_triangular_lattice_is_perfectly_hexatic_at_any_orientation():
    for angle in (0.0, 0.3, np.pi / 7):
        x, h = triangular(angle=angle)
        psi = crystal_order.bond_order(x, h)
        inner = np.isfinite(psi)
        assert inner.sum() > 400  # all but the hull
        assert np.allclose(np.abs(psi[inner]), 1.0, atol=1e-9)
        assert np.allclose(np.angle(psi[inner]), np.angle(psi[inner][0]), atol=1e-6)  # one orientation
    x, h = triangular()
    value, n = crystal_order.hexatic_order(x, h, np.full(x.size, R), -0.15, 0.15)
    assert value == pytest.approx(1.0, abs=1e-9) and n > 200


def test_square_lattice_has_no_hexatic_order():
    # Delaunay of a square lattice is degenerate; the edge-length weights make the diagonals count 0
    x, h = square()
    psi = crystal_order.bond_order(x, h)
    inner = np.isfinite(psi)
    assert inner.sum() > 400
    assert np.abs(psi[inner]).max() < 1e-6
    value, _ = crystal_order.hexatic_order(x, h, np.full(x.size, R), -0.15, 0.15)
    assert value < 1e-6


def test_disorder_lowers_the_order_and_the_boundary_is_left_out():
    rng = np.random.default_rng(0)
    x, h = triangular()
    value, n = crystal_order.hexatic_order(
        x + 0.3 * R * rng.standard_normal(x.size),
        h + 0.3 * R * rng.standard_normal(x.size),
        np.full(x.size, R),
        -0.15,
        0.15,
    )
    assert 0.3 < value < 0.9
    xr, hr = rng.uniform(-0.15, 0.15, 600), rng.uniform(0, 0.17, 600)  # ideal gas
    gas, _ = crystal_order.hexatic_order(xr, hr, np.full(600, R), -0.15, 0.15)
    assert gas < 0.5
    # the interior excludes two diameters at the walls, the floor and the surface
    inside = crystal_order.interior(x, h, np.full(x.size, R), -0.15, 0.15, 0.0, 4 * R)
    assert (h[inside] > 4 * R).all() and (np.abs(x[inside]) < 0.15 - 4 * R).all()
    assert (h[inside] < h.max() + R - 4 * R).all()
