"""VTK files of one recorded state of a run, for ParaView (README, "Looking at a packing").

Three unstructured grids (.vtu, written by meshio) per state, in YADE's own frame (x horizontal,
z = h up, y = 0 the out-of-plane axis, as YADE's VTKExporter writes it):
- grains: one vertex per grain centre; point data radius (m), velocity (m/s), Sigma (the extensive
  stress Σ^m, J/m) and sigma (the cell stress Σ^m / V^m, Pa) as 3×3 tensors with the y row and column
  zero (compression positive, branch index first, yade/FORMAT.md), cell_area V^m (m²),
  n_contacts, id;
- contacts: one line per contact, the branch segment from grain centre to grain centre (to the
  contact point where one body is a boundary); cell data normal_force and shear_force (N/m, on
  body id2 by body id1, as the run file), force_magnitude |F| (N/m), id1, id2, boundary (1 where
  one body is a wall or the footing);
- boundaries: the floor and the side walls as lines, the footing (Case 2, final state) as a quad;
  cell data boundary_id (YADE body id, as id1/id2 of the contacts).
"""

import meshio
import numpy as np

from granular.io.outputs import atomic_path

PARTS = ("grains", "contacts", "boundaries")


def _xyz(a, b):
    """(x, h) columns → YADE's (x, y = 0, z) points."""
    return np.column_stack([a, np.zeros_like(a), b])


def tensor_3d(t):
    """(N, 2, 2) tensors in (x, z) → (N, 9) row-major 3×3 tensors in (x, y, z)."""
    out = np.zeros((len(t), 3, 3))
    out[:, ::2, ::2] = t
    return out.reshape(-1, 9)


def grains_mesh(state, cell_area):
    """The grains of one state (a runfile.Run: the run, or its preload) with V^m per grain."""
    n = len(state.id)
    velocity = state.velocity if state.velocity is not None else np.full((n, 2), np.nan)
    return meshio.Mesh(
        _xyz(state.x, state.h),
        [("vertex", np.arange(n).reshape(-1, 1))],
        point_data={
            "id": state.id,
            "radius": state.r,
            "velocity": _xyz(velocity[:, 0], velocity[:, 1]),
            "Sigma": tensor_3d(state.stress),
            "sigma": tensor_3d(state.stress / cell_area[:, None, None]),
            "cell_area": cell_area,
            "n_contacts": state.n_contacts,
        },
    )


def contacts_mesh(state):
    """The contacts of one state as branch segments."""
    c = state.contacts
    index = {int(b): k for k, b in enumerate(state.id)}
    centres = np.column_stack([state.x, state.h])

    def end(ids):
        k = np.array([index.get(int(b), -1) for b in ids])
        return np.where((k >= 0)[:, None], centres[np.maximum(k, 0)], c.point), k < 0

    start, start_boundary = end(c.id[:, 0])
    stop, stop_boundary = end(c.id[:, 1])
    n = len(c.id)
    points = _xyz(np.concatenate([start[:, 0], stop[:, 0]]), np.concatenate([start[:, 1], stop[:, 1]]))
    lines = np.column_stack([np.arange(n), n + np.arange(n)])
    data = {
        "normal_force": _xyz(c.normal_force[:, 0], c.normal_force[:, 1]),
        "shear_force": _xyz(c.shear_force[:, 0], c.shear_force[:, 1]),
        "force_magnitude": np.linalg.norm(c.force, axis=1),
        "id1": c.id[:, 0],
        "id2": c.id[:, 1],
        "boundary": (start_boundary | stop_boundary).astype(np.int32),
    }
    return meshio.Mesh(points, [("line", lines)], cell_data={k: [v] for k, v in data.items()})


def boundaries_mesh(meta, top, footing=True):
    """Floor and side walls up to `top` (m) as lines; the footing as a quad if `footing` and the run
    has one (the pre-load state has none)."""
    box, ids = meta["box"], meta["boundary_ids"]
    x0, x1, floor = box["x_min"], box["x_max"], box["floor_h"]
    corners = [(x0, floor), (x1, floor), (x0, top), (x1, top)]
    lines = [[0, 1], [0, 2], [1, 3]]
    line_ids = [ids["floor"], ids["left_wall"], ids["right_wall"]]
    cells, data = [("line", np.array(lines))], [np.array(line_ids)]
    f = meta.get("footing") if footing else None
    if f is not None:
        half, base = f["width"] / 2, f["bottom_h"]
        xc, thick = f["x_center"], f["thickness"]
        corners += [(xc - half, base), (xc + half, base), (xc + half, base + thick), (xc - half, base + thick)]
        cells.append(("quad", np.array([[4, 5, 6, 7]])))
        data.append(np.array([ids["footing"]]))
    pts = np.array(corners, dtype=float)
    return meshio.Mesh(_xyz(pts[:, 0], pts[:, 1]), cells, cell_data={"boundary_id": data})


def write_empty(paths):
    """The three files with no points or cells (a failed run has no state to show)."""
    for part in PARTS:
        with atomic_path(paths[part]) as tmp:
            meshio.Mesh(np.zeros((0, 3)), []).write(tmp, file_format="vtu")


def write_state(run, state_name, cell_area, paths):
    """Write the three files of one state: `paths` {part: path}; state_name "final" or "preload"."""
    state = run if state_name == "final" else run.preload
    if state.contacts is None:
        raise ValueError(
            f"run file of seed {run.meta.get('seed')} has no contact arrays (format_version "
            f"{run.meta.get('format_version')}, yade/FORMAT.md): rerun the scene for VTK output "
            "(e.g. snakemake --forcerun simulate), or set vtk: {seeds: none}"
        )
    top = float(np.max(state.h + state.r))
    meshes = {
        "grains": grains_mesh(state, cell_area),
        "contacts": contacts_mesh(state),
        "boundaries": boundaries_mesh(run.meta, top, footing=state_name == "final"),
    }
    for part, mesh in meshes.items():
        with atomic_path(paths[part]) as tmp:
            mesh.write(tmp, file_format="vtu")
