"""2D Voronoi cells of a packing, clipped to the box and to the free surface.

The cells are scipy's Voronoi regions of the grain centres with the centres mirrored across both
side walls, the floor and a line above the surface: then every original cell is finite and lies
inside the box, and the cells tile it. Each cell is then intersected (shapely) with the domain:
the box below the free surface, a polyline through the highest disk top in each column of width D.
The clipped areas sum to the domain area.
"""

import numpy as np
import shapely
from scipy.spatial import Voronoi, cKDTree


def free_surface(x, h, r, x_min, x_max, column_width):
    """Polyline (xs, zs) of the free surface: highest disk top per column, ends on the walls."""
    n_cols = max(1, int(np.ceil((x_max - x_min) / column_width)))
    edges = np.linspace(x_min, x_max, n_cols + 1)
    col = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, n_cols - 1)
    top = np.full(n_cols, -np.inf)
    np.maximum.at(top, col, h + r)
    filled = np.isfinite(top)
    centres = 0.5 * (edges[:-1] + edges[1:])
    top = np.interp(centres, centres[filled], top[filled])
    xs = np.concatenate([[x_min], centres, [x_max]])
    zs = np.concatenate([[top[0]], top, [top[-1]]])
    return xs, zs


def domain_polygon(x_min, x_max, floor_h, surface_xs, surface_zs):
    ring = [(x_min, floor_h), (x_max, floor_h)] + list(zip(surface_xs[::-1], surface_zs[::-1], strict=True))
    return shapely.Polygon(ring)


def clipped_cell_areas(x, h, domain, x_min, x_max, floor_h):
    """Area of each grain's Voronoi cell inside `domain` (same order as x, h)."""
    n = len(x)
    ceiling = domain.bounds[3] + 1.0
    xs = np.concatenate([x, 2 * x_min - x, 2 * x_max - x, x, x])
    zs = np.concatenate([h, h, h, 2 * floor_h - h, 2 * ceiling - h])
    vor = Voronoi(np.column_stack([xs, zs]))
    rings = []
    for i in range(n):
        region = vor.regions[vor.point_region[i]]
        if -1 in region or len(region) < 3:
            raise ValueError(f"grain {i}: unbounded Voronoi cell (mirroring failed)")
        rings.append(shapely.Polygon(vor.vertices[region]))
    cells = np.array(rings, dtype=object)
    shapely.prepare(domain)
    inside = shapely.contains(domain, cells)
    areas = shapely.area(cells)
    cut = ~inside
    areas[cut] = shapely.area(shapely.intersection(cells[cut], domain))
    return areas


def packing_cells(x, h, r, box, column_width):
    """The cells of one packing in its box (run file `meta["box"]`): the free surface's heights (one
    per column of `column_width`, plus the two wall ends), the domain polygon and the clipped cell
    area of each grain."""
    x_min, x_max, floor_h = box["x_min"], box["x_max"], box["floor_h"]
    xs, zs = free_surface(x, h, r, x_min, x_max, column_width)
    domain = domain_polygon(x_min, x_max, floor_h, xs, zs)
    return zs, domain, clipped_cell_areas(x, h, domain, x_min, x_max, floor_h)


def cell_containing(x, h, px, ph):
    """Index of the grain whose (unclipped) Voronoi cell contains point (px, ph): the nearest centre."""
    tree = cKDTree(np.column_stack([x, h]))
    _, idx = tree.query(np.column_stack([np.atleast_1d(px), np.atleast_1d(ph)]))
    return idx
