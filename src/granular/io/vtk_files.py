"""VTK files of a run's recorded states and of its snapshots, for ParaView (docs/running.md, "Looking at a
packing", which also has the macro that opens them).

Every picture is one multiblock file (.vtm, VTK's XML multiblock) of three polydata pieces (.vtp,
written by VTK's own vtkXMLPolyDataWriter), in YADE's own frame (x horizontal, z = h up, y = 0 the
out-of-plane axis, as YADE's VTKRecorder writes it):
- grains: one vertex per grain centre; point data radius (m, and YADE's name radii), velocity
  (m/s, and YADE's linVelVec, linVelLen), n_contacts, id, and for a recorded state (from the run
  file) Sigma (the extensive stress Σ^m, J/m), sigma (Σ^m / V^m, Pa), cell_area V^m (m²);
- contacts: one line per contact, the branch segment from grain centre to grain centre (to the
  contact point where one body is a boundary), two points of its own per line; YADE's forceN
  (|normal force|, N/m) and absForceT (|shear force|) as cell data and, so that ParaView's Tube
  filter can vary the radius by them (it takes point scalars only), as point data on both ends;
  cell data normal_force and shear_force (vectors, on body id2 by body id1, as the run file),
  force_magnitude |F|, id1, id2, boundary (1 where one body is a wall or the footing);
- boundaries: the floor and the side walls as lines, the footing (where there is one) as a quad;
  cell data boundary_id (YADE body id, as id1/id2 of the contacts).
A packing's states (Case 2: preload, final) are listed in time order by one .pvd (VTK's XML
collection, ParaView's time series); a run's snapshots (yade/FORMAT.md, "Snapshots") by one .pvd per
stage. Every .vtm and .vtp carries field data: scene, seed, state, workflow_version,
workflow_commit, config_hash, yade_version, iteration, TimeValue (s of simulated time); the .pvd,
whose format has no field data, carries the same in an XML comment.
"""

import os
import xml.etree.ElementTree as ET
from xml.sax.saxutils import quoteattr

import numpy as np

from granular.io.outputs import atomic_path
from granular.version import __version__, source_commit

PARTS = ("grains", "contacts", "boundaries")
STATES = ("preload", "final")  # in time order


def _xyz(a, b):
    """(x, h) columns → YADE's (x, y = 0, z) points."""
    a = np.asarray(a, dtype=float)
    return np.column_stack([a, np.zeros_like(a), np.asarray(b, dtype=float)])


def tensor_3d(t):
    """(N, 2, 2) tensors in (x, z) → (N, 9) row-major 3×3 tensors in (x, y, z)."""
    out = np.zeros((len(t), 3, 3))
    out[:, ::2, ::2] = t
    return out.reshape(-1, 9)


def _array(values, name):
    from vtkmodules.util.numpy_support import numpy_to_vtk  # VTK (~1 s to import) only when writing

    values = np.ascontiguousarray(values)
    if values.dtype == np.bool_:
        values = values.astype(np.int32)
    array = numpy_to_vtk(values, deep=True)
    array.SetName(name)
    return array


def _cells(connectivity):
    """vtkCellArray from an (n, k) int array, or a list of cells of any sizes (polylines)."""
    from vtkmodules.util.numpy_support import numpy_to_vtkIdTypeArray
    from vtkmodules.vtkCommonDataModel import vtkCellArray

    sizes = [len(cell) for cell in connectivity] if isinstance(connectivity, list) else None
    if sizes is not None and len(set(sizes)) > 1:
        flat = np.concatenate([np.asarray(cell, dtype=np.int64) for cell in connectivity])
        offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    else:
        connectivity = np.asarray(connectivity, dtype=np.int64).reshape(len(connectivity), -1)
        flat = connectivity.ravel()
        offsets = np.arange(0, connectivity.size + 1, max(connectivity.shape[1], 1), dtype=np.int64)
        if not len(connectivity):
            offsets = np.zeros(1, dtype=np.int64)
    cells = vtkCellArray()
    cells.SetData(numpy_to_vtkIdTypeArray(offsets, deep=True), numpy_to_vtkIdTypeArray(flat, deep=True))
    return cells


def polydata(points, point_data=None, cell_data=None, verts=None, lines=None, polys=None):
    """vtkPolyData from numpy arrays: points (n, 3), {name: (n,) or (n, k)} point and cell data (cells
    in VTK's order: verts, lines, polys), and the connectivity of each kind of cell."""
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkPolyData

    data = vtkPolyData()
    vtk_points = vtkPoints()
    vtk_points.SetData(_array(np.asarray(points, dtype=float).reshape(-1, 3), "Points"))
    data.SetPoints(vtk_points)
    for kind, setter in ((verts, data.SetVerts), (lines, data.SetLines), (polys, data.SetPolys)):
        if kind is not None:
            setter(_cells(kind))
    for name, values in (point_data or {}).items():
        data.GetPointData().AddArray(_array(values, name))
    for name, values in (cell_data or {}).items():
        data.GetCellData().AddArray(_array(values, name))
    return data


def grains_polydata(x, h, r, ids, velocity, n_contacts, extra=None):
    """The grains as vertices with their point data; `extra` more point arrays (the state's stresses)."""
    n = len(ids)
    velocity = np.full((n, 2), np.nan) if velocity is None else np.asarray(velocity, dtype=float)
    vel = _xyz(velocity[:, 0], velocity[:, 1])
    point_data = {
        "id": np.asarray(ids, dtype=np.int64),
        "radius": np.asarray(r, dtype=float),
        "radii": np.asarray(r, dtype=float),  # YADE VTKRecorder's name
        "velocity": vel,
        "linVelVec": vel,  # YADE's
        "linVelLen": np.linalg.norm(vel, axis=1),  # YADE's
        "n_contacts": np.asarray(n_contacts, dtype=np.int32),
        **(extra or {}),
    }
    return polydata(_xyz(x, h), point_data, verts=np.arange(n).reshape(-1, 1))


def contacts_polydata(grain_ids, x, h, contact_id, point, normal_force, shear_force):
    """The contacts as branch segments, each line with two points of its own (so forceN can be
    point data of both ends without averaging neighbours)."""
    contact_id = np.asarray(contact_id, dtype=np.int64).reshape(-1, 2)
    point = np.asarray(point, dtype=float).reshape(-1, 2)
    normal_force = np.asarray(normal_force, dtype=float).reshape(-1, 2)
    shear_force = np.asarray(shear_force, dtype=float).reshape(-1, 2)
    index = {int(b): k for k, b in enumerate(grain_ids)}
    centres = np.column_stack([x, h])

    def end(ids):
        k = np.array([index.get(int(b), -1) for b in ids], dtype=np.int64)
        if not len(centres):
            return point, k < 0
        return np.where((k >= 0)[:, None], centres[np.maximum(k, 0)], point), k < 0

    start, start_boundary = end(contact_id[:, 0])
    stop, stop_boundary = end(contact_id[:, 1])
    n = len(contact_id)
    points = _xyz(np.concatenate([start[:, 0], stop[:, 0]]), np.concatenate([start[:, 1], stop[:, 1]]))
    lines = np.column_stack([np.arange(n), n + np.arange(n)])
    force_n = np.linalg.norm(normal_force, axis=1)
    force_t = np.linalg.norm(shear_force, axis=1)
    cell_data = {
        "forceN": force_n,  # YADE VTKRecorder's names: |normal force|, |shear force| (N/m)
        "absForceT": force_t,
        "normal_force": _xyz(normal_force[:, 0], normal_force[:, 1]),
        "shear_force": _xyz(shear_force[:, 0], shear_force[:, 1]),
        "force_magnitude": np.linalg.norm(normal_force + shear_force, axis=1),
        "id1": contact_id[:, 0],
        "id2": contact_id[:, 1],
        "boundary": (start_boundary | stop_boundary).astype(np.int32),
    }
    point_data = {"forceN": np.concatenate([force_n, force_n]), "absForceT": np.concatenate([force_t, force_t])}
    return polydata(points, point_data, cell_data, lines=lines)


FLOOR_DISK_SEGMENTS = 24  # a rough floor's fixed disk drawn as a closed polyline of this many sides


def boundaries_polydata(box, ids, top, footing=None, floor=None):
    """Floor and side walls up to `top` (m) as lines; `footing` {x_center, width, bottom_h,
    thickness} as a quad, or None; a rough floor's disks (meta `floor`: id, x, h, r) as closed
    polylines, each with its own body id."""
    x0, x1, floor_h = box["x_min"], box["x_max"], box["floor_h"]
    corners = [(x0, floor_h), (x1, floor_h), (x0, top), (x1, top)]
    lines = [[0, 1], [0, 2], [1, 3]]
    boundary_id = [ids["floor"], ids["left_wall"], ids["right_wall"]]
    if floor:
        angle = np.linspace(0.0, 2 * np.pi, FLOOR_DISK_SEGMENTS, endpoint=False)
        for xc, hc, rc in zip(floor["x"], floor["h"], floor["r"], strict=True):
            first = len(corners)
            corners += list(zip(xc + rc * np.cos(angle), hc + rc * np.sin(angle), strict=True))
            lines.append(list(range(first, first + FLOOR_DISK_SEGMENTS)) + [first])
        boundary_id += list(floor["id"])
    polys = None
    if footing is not None:
        half, base = footing["width"] / 2, footing["bottom_h"]
        xc, thick = footing["x_center"], footing["thickness"]
        corners += [(xc - half, base), (xc + half, base), (xc + half, base + thick), (xc - half, base + thick)]
        polys = [[4, 5, 6, 7]]
        boundary_id.append(ids["footing"])
    pts = np.array(corners, dtype=float)
    return polydata(
        _xyz(pts[:, 0], pts[:, 1]),
        cell_data={"boundary_id": np.array(boundary_id, dtype=np.int64)},
        lines=lines,
        polys=polys,
    )


def provenance(meta, state, iteration, time):
    """The field data of every file of one picture: what it shows and what made it."""
    return {
        "scene": str(meta.get("scene")),
        "seed": int(meta.get("seed", -1)),
        "state": state,
        "workflow_version": __version__,
        "workflow_commit": source_commit(),
        "config_hash": str(meta.get("config_hash")),
        "yade_version": str(meta.get("yade_version")),
        "iteration": int(iteration),
        "TimeValue": float(time),
    }


def _add_field_data(data, fields):
    from vtkmodules.vtkCommonCore import vtkDoubleArray, vtkStringArray

    for name, value in fields.items():
        if isinstance(value, str):
            array = vtkStringArray()
            array.InsertNextValue(value)
        else:
            array = vtkDoubleArray()
            array.InsertNextValue(float(value))
        array.SetName(name)
        data.GetFieldData().AddArray(array)


def write_polydata(data, path, fields):
    """One .vtp (VTK's XML polydata, binary, zlib-compressed), written atomically, with field data."""
    from vtkmodules.vtkIOXML import vtkXMLPolyDataWriter

    _add_field_data(data, fields)
    with atomic_path(path) as tmp:
        writer = vtkXMLPolyDataWriter()
        writer.SetFileName(tmp)
        writer.SetInputData(data)
        if not writer.Write():
            raise OSError(f"VTK could not write {path}")


def _string_codes(text):
    """A string as VTK's XML ascii format writes it: its UTF-8 bytes as signed chars, then 0."""
    return " ".join(str(b if b < 128 else b - 256) for b in text.encode()) + " 0"


def _field_data_xml(fields, indent="  "):
    rows = [f"{indent}<FieldData>"]
    for name, value in fields.items():
        if isinstance(value, str):
            rows.append(
                f'{indent}  <Array type="String" Name={quoteattr(name)} NumberOfTuples="1" format="ascii">'
                f"{_string_codes(value)}</Array>"
            )
        else:
            rows.append(
                f'{indent}  <DataArray type="Float64" Name={quoteattr(name)} NumberOfTuples="1" format="ascii">'
                f"{float(value)!r}</DataArray>"
            )
    rows.append(f"{indent}</FieldData>")
    return rows


def _write_text(path, text):
    with atomic_path(path) as tmp, open(tmp, "w") as f:
        f.write(text)


def write_picture(path, parts, fields):
    """`path` (.vtm) and its pieces <stem>/<part>.vtp beside it: {part: vtkPolyData}. The pieces
    first, the .vtm last, each atomically: a .vtm on disk always names complete pieces."""
    stem = os.path.splitext(os.path.basename(path))[0]
    directory = os.path.join(os.path.dirname(path), stem)
    os.makedirs(directory, exist_ok=True)
    rows = [
        '<?xml version="1.0"?>',
        '<VTKFile type="vtkMultiBlockDataSet" version="1.0" byte_order="LittleEndian" header_type="UInt64">',
        "  <vtkMultiBlockDataSet>",
    ]
    for index, (part, data) in enumerate(parts.items()):
        write_polydata(data, os.path.join(directory, f"{part}.vtp"), fields)
        rows.append(f'    <DataSet index="{index}" name={quoteattr(part)} file={quoteattr(f"{stem}/{part}.vtp")}/>')
    rows += ["  </vtkMultiBlockDataSet>", *_field_data_xml(fields), "</VTKFile>", ""]
    _write_text(path, "\n".join(rows))


def write_collection(path, entries, fields):
    """`path` (.pvd): [(time, name, file relative to the .pvd)] in time order, ParaView's time series."""
    comment = ", ".join(f"{k} {v}" for k, v in fields.items() if k not in ("state", "iteration", "TimeValue"))
    rows = [
        '<?xml version="1.0"?>',
        f"<!-- {comment.replace('--', '- -')} -->",
        '<VTKFile type="Collection" version="1.0" byte_order="LittleEndian" header_type="UInt64">',
        "  <Collection>",
    ]
    for time, name, file in entries:
        rows.append(
            f'    <DataSet timestep="{float(time)!r}" group="" part="0" name={quoteattr(name)} file={quoteattr(file)}/>'
        )
    rows += ["  </Collection>", "</VTKFile>", ""]
    _write_text(path, "\n".join(rows))


def read_collection(path):
    """[(time, name, absolute file)] of a .pvd, as ParaView's PVD reader resolves them."""
    root = ET.parse(path).getroot()
    base = os.path.dirname(os.path.abspath(path))
    return [(float(d.get("timestep")), d.get("name"), os.path.join(base, d.get("file"))) for d in root.iter("DataSet")]


# --- the recorded states of a run file ---------------------------------------------------------


def state_clock(meta, state_name):
    """(iteration, simulated time in s) of a recorded state: the pre-load record's own, or the sum
    over every stage of the run (the final state is the run's end)."""
    if state_name == "preload":
        return meta["preload"]["iter"], meta["preload"]["time"]
    stages = meta.get("stages", [])
    return sum(s["iterations"] for s in stages), sum(s["sim_time"] for s in stages)


def state_parts(run, state_name, cell_area):
    """{part: vtkPolyData} of one state of a run (a runfile.Run), V^m per grain given."""
    state = run if state_name == "final" else run.preload
    if state.contacts is None:
        raise ValueError(
            f"run file of seed {run.meta.get('seed')} has no contact arrays (format_version "
            f"{run.meta.get('format_version')}, yade/FORMAT.md): rerun the scene for VTK output "
            "(e.g. snakemake --forcerun simulate), or set vtk: {seeds: none}"
        )
    c = state.contacts
    extra = {
        "Sigma": tensor_3d(state.stress),
        "sigma": tensor_3d(state.stress / cell_area[:, None, None]),
        "cell_area": cell_area,
    }
    top = float(np.max(state.h + state.r))
    footing = run.meta.get("footing") if state_name == "final" else None  # no footing before the load
    return {
        "grains": grains_polydata(state.x, state.h, run.r, run.id, state.velocity, state.n_contacts, extra),
        "contacts": contacts_polydata(run.id, state.x, state.h, c.id, c.point, c.normal_force, c.shear_force),
        "boundaries": boundaries_polydata(
            run.meta["box"], run.meta["boundary_ids"], top, footing, run.meta.get("floor")
        ),
    }


def write_state(run, state_name, cell_area, path):
    """The .vtm (and pieces) of one recorded state: state_name "final" or "preload"."""
    iteration, time = state_clock(run.meta, state_name)
    write_picture(path, state_parts(run, state_name, cell_area), provenance(run.meta, state_name, iteration, time))


def empty_parts():
    return {part: polydata(np.zeros((0, 3))) for part in PARTS}


def write_empty(meta, state_name, path):
    """A .vtm whose pieces have no points or cells (a failed run has no state to show)."""
    write_picture(path, empty_parts(), provenance(meta, state_name, 0, 0.0))


def write_states_collection(meta, states, path):
    """The packing's .pvd: its recorded states in time order, each <seed>_<state>.vtm beside it."""
    stem = os.path.splitext(os.path.basename(path))[0]
    entries = []
    for name in states:
        _, time = state_clock(meta, name) if meta.get("status") == "ok" else (0, float(len(entries)))
        entries.append((time, name, f"{stem}_{name}.vtm"))
    write_collection(path, sorted(entries, key=lambda e: e[0]), provenance(meta, "states", 0, 0.0))


# --- the snapshots of a run (granular.io.snapshots) ------------------------------------------------


def frame_parts(snapshots, frame):
    """{part: vtkPolyData} of one snapshot frame: the grains (n_contacts counted from the frame's
    contacts), their contacts, and the boundaries with the footing where it was at that step."""
    meta, c = snapshots.meta, frame.contacts
    ids = snapshots.id
    grain = np.isin(c.id, ids)
    position = {int(b): k for k, b in enumerate(ids)}
    n_contacts = np.zeros(len(ids), dtype=np.int32)
    np.add.at(n_contacts, [position[int(b)] for b in c.id[grain]], 1)
    footing = None
    if meta.get("footing") is not None and np.isfinite(frame.footing_bottom_h):
        footing = dict(meta["footing"], bottom_h=frame.footing_bottom_h)
    top = float(np.max(frame.h + snapshots.r)) if len(ids) else 0.0
    return {
        "grains": grains_polydata(frame.x, frame.h, snapshots.r, ids, frame.velocity, n_contacts),
        "contacts": contacts_polydata(ids, frame.x, frame.h, c.id, c.point, c.normal_force, c.shear_force),
        "boundaries": boundaries_polydata(meta["box"], meta["boundary_ids"], top, footing, meta.get("floor")),
    }


def write_frames(snapshots, run_meta, stage_group, path):
    """The stage group's frames as <stem>/frame_<k>.vtm (with their pieces) and the .pvd `path` that
    lists them in time order, ParaView's time series. Returns the number of frames."""
    stem = os.path.splitext(os.path.basename(path))[0]
    directory = os.path.join(os.path.dirname(path), stem)
    os.makedirs(directory, exist_ok=True)
    frames = snapshots.frames(stage_group)
    entries = []
    for k, frame in enumerate(frames):
        fields = provenance(run_meta, f"{stage_group} frame {k}", frame.iteration, frame.time)
        fields["stage"] = frame.stage
        name = f"frame_{k:04d}"
        write_picture(os.path.join(directory, f"{name}.vtm"), frame_parts(snapshots, frame), fields)
        entries.append((frame.time, name, f"{stem}/{name}.vtm"))
    write_collection(path, entries, provenance(run_meta, stage_group, 0, 0.0))
    return len(frames)
