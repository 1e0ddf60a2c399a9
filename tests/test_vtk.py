"""The VTK files of the smoke run, read back with VTK's own XML readers (the ones ParaView uses),
against the run files they come from, YADE's force container and equilibrium; and the README's
ParaView recipe (tools/paraview/open_packing.py) built with VTK's own filters on them.

PARAVIEW_STUDY=<results/<study> directory> runs the recipe tests on another study's files (e.g. a
finished `./run.sh`'s results/default) instead of the smoke run's."""

import importlib.util
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from matplotlib.collections import LineCollection
from matplotlib.patches import Rectangle
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonDataModel import vtkCompositeDataSet, vtkDataObject
from vtkmodules.vtkFiltersCore import vtkGlyph3D, vtkTubeFilter
from vtkmodules.vtkFiltersSources import vtkSphereSource
from vtkmodules.vtkIOXML import vtkXMLMultiBlockDataReader, vtkXMLPolyDataReader

from granular import figures
from granular.figures import style
from granular.io.runfile import RunFileError, read_run
from granular.io.snapshots import read_snapshots
from granular.io.vtk_files import read_collection
from granular.physics.extraction import cell_areas
from granular.version import __version__

REPO = Path(__file__).resolve().parents[1]
DISK_DENSITY = 2600.0  # config/smoke.yaml's ρ_s
PARTS = ("grains", "contacts", "boundaries")


def macro():
    """tools/paraview/open_packing.py as a module (it imports ParaView only when run)."""
    spec = importlib.util.spec_from_file_location("open_packing", REPO / "tools" / "paraview" / "open_packing.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def arrays(attributes):
    return {
        attributes.GetArrayName(i): vtk_to_numpy(attributes.GetArray(i)) for i in range(attributes.GetNumberOfArrays())
    }


def field_data(data):
    """{name: value} of a data object's field data (one tuple each: a string or a number)."""
    fields = data.GetFieldData()
    out = {}
    for i in range(fields.GetNumberOfArrays()):
        array = fields.GetAbstractArray(i)
        out[array.GetName()] = array.GetValue(0) if array.IsA("vtkStringArray") else array.GetTuple1(0)
    return out


class Piece:
    """One polydata block: points, point/cell data, cells (point ids), field data."""

    def __init__(self, data):
        self.data = data
        self.points = vtk_to_numpy(data.GetPoints().GetData()) if data.GetNumberOfPoints() else np.zeros((0, 3))
        self.point_data = arrays(data.GetPointData())
        self.cell_data = arrays(data.GetCellData())
        self.cells = [
            [data.GetCell(c).GetPointId(k) for k in range(data.GetCell(c).GetNumberOfPoints())]
            for c in range(data.GetNumberOfCells())
        ]
        self.fields = field_data(data)


def read_vtm(path):
    """({block name: vtkPolyData}, the multiblock's field data), by VTK's multiblock reader."""
    reader = vtkXMLMultiBlockDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    output = reader.GetOutput()
    blocks = {}
    for k in range(output.GetNumberOfBlocks()):
        blocks[output.GetMetaData(k).Get(vtkCompositeDataSet.NAME())] = output.GetBlock(k)
    return blocks, field_data(output)


def read_state(directory, seed, state):
    blocks, _ = read_vtm(directory / f"{seed}_{state}.vtm")
    assert sorted(blocks) == sorted(PARTS)
    return {name: Piece(data) for name, data in blocks.items()}


def vtk_dir(smoke_run, scene):
    workdir, _ = smoke_run
    return workdir / "results" / "smoke" / scene / "vtk"


def footing_force_from_contacts(cell_data, footing_id):
    force = cell_data["normal_force"] + cell_data["shear_force"]
    on_id2 = cell_data["id2"] == footing_id
    on_id1 = cell_data["id1"] == footing_id
    assert on_id1.sum() + on_id2.sum() > 0, "no contact touches the footing"
    return force[on_id2].sum(axis=0) - force[on_id1].sum(axis=0)


@pytest.mark.parametrize(("scene", "states"), [("case1", ["final"]), ("case2", ["preload", "final"])])
def test_only_the_first_seed_gets_vtk_files_by_default(smoke_run, scene, states):
    directory = vtk_dir(smoke_run, scene)
    assert sorted(p.name for p in directory.glob("*.pvd")) == ["1.pvd"]
    assert sorted(p.name for p in directory.glob("*.vtm")) == sorted(f"1_{s}.vtm" for s in states)
    for state in states:
        assert sorted(p.name for p in (directory / f"1_{state}").iterdir()) == sorted(f"{p}.vtp" for p in PARTS)


@pytest.mark.parametrize(("scene", "state"), [("case1", "final"), ("case2", "preload"), ("case2", "final")])
def test_grains_match_the_run_file(smoke_run, scene, state):
    workdir, _ = smoke_run
    run = read_run(workdir / "results" / "smoke" / scene / "runs" / "1.npz")
    rec = run if state == "final" else run.preload
    grains = read_state(vtk_dir(smoke_run, scene), 1, state)["grains"]
    points, data = grains.points, grains.point_data
    assert len(points) == len(grains.cells) == len(rec.id) == run.meta["n_particles"]
    assert np.array_equal(data["id"], rec.id)
    assert np.array_equal(points[:, 0], rec.x) and np.array_equal(points[:, 2], rec.h) and not points[:, 1].any()
    assert np.array_equal(data["radius"], rec.r) and np.array_equal(data["radii"], rec.r)  # ours and YADE's name
    # the most loaded grain's tensor, component by component: (x, z) of the run file in (x, y, z)
    k = int(np.argmax(rec.stress[:, 1, 1]))
    tensor = data["Sigma"][k].reshape(3, 3)
    assert tensor[0, 0] == rec.stress[k, 0, 0] and tensor[0, 2] == rec.stress[k, 0, 1]
    assert tensor[2, 0] == rec.stress[k, 1, 0] and tensor[2, 2] == rec.stress[k, 1, 1]
    assert not tensor[1].any() and not tensor[:, 1].any()
    assert np.allclose(data["sigma"][k].reshape(3, 3), tensor / data["cell_area"][k], rtol=1e-14)
    assert np.array_equal(data["n_contacts"], rec.n_contacts)
    assert np.array_equal(data["velocity"][:, [0, 2]], rec.velocity)
    assert np.array_equal(data["linVelVec"], data["velocity"])
    assert np.allclose(data["linVelLen"], np.hypot(rec.velocity[:, 0], rec.velocity[:, 1]), rtol=1e-14)


def test_contacts_carry_yades_names_as_cell_and_point_data(smoke_run):
    """forceN and absForceT (YADE VTKRecorder's intrs: |normal force|, |shear force|) per contact,
    and the same on both end points of its line, where ParaView's Tube filter looks for scalars."""
    workdir, _ = smoke_run
    run = read_run(workdir / "results" / "smoke" / "case2" / "runs" / "1.npz")
    contacts = read_state(vtk_dir(smoke_run, "case2"), 1, "final")["contacts"]
    n = len(run.contacts.id)
    fn, ft = run.contacts.normal_force, run.contacts.shear_force
    assert np.allclose(contacts.cell_data["forceN"], np.hypot(fn[:, 0], fn[:, 1]), rtol=1e-14, atol=0)
    assert np.allclose(contacts.cell_data["absForceT"], np.hypot(ft[:, 0], ft[:, 1]), rtol=1e-14, atol=0)
    ends = np.array(contacts.cells)
    assert ends.shape == (n, 2) and len(np.unique(ends)) == 2 * n  # no point shared by two lines
    for name in ("forceN", "absForceT"):
        on_points = contacts.point_data[name]
        assert np.array_equal(on_points[ends[:, 0]], contacts.cell_data[name])
        assert np.array_equal(on_points[ends[:, 1]], contacts.cell_data[name])


def test_cell_areas_are_the_grain_datasets(smoke_run):
    """V^m of the loaded Case 2 state equals grains.nc's, which the gather_grains job computed."""
    workdir, _ = smoke_run
    data = read_state(vtk_dir(smoke_run, "case2"), 1, "final")["grains"].point_data
    grains = xr.open_dataset(workdir / "results" / "smoke" / "case2" / "grains.nc")
    count = int(grains["count"].values[0])
    assert count == len(data["cell_area"])
    assert np.array_equal(grains["cell_area"].values[:count], data["cell_area"])


def test_contacts_on_the_footing_sum_to_yades_footing_force(smoke_run):
    """The footing force of the run file is YADE's force container O.forces.f(footing) (yade/footing.py),
    not the contact loop that the VTK contacts come from."""
    workdir, _ = smoke_run
    run = read_run(workdir / "results" / "smoke" / "case2" / "runs" / "1.npz")
    contacts = read_state(vtk_dir(smoke_run, "case2"), 1, "final")["contacts"]
    assert len(contacts.cells) == len(run.contacts.id) and all(len(c) == 2 for c in contacts.cells)
    total = footing_force_from_contacts(contacts.cell_data, run.meta["boundary_ids"]["footing"])
    fx, fz = run.meta["footing"]["force"]
    assert total[2] == pytest.approx(fz, rel=1e-9)
    assert total[0] == pytest.approx(fx, rel=1e-9, abs=1e-9 * abs(fz))


@pytest.mark.parametrize(("scene", "state"), [("case1", "final"), ("case2", "preload")])
def test_boundary_contacts_carry_the_weight_at_rest(smoke_run, scene, state):
    """At rest the floor and walls carry the grains' weight: the vertical sum of the boundary contacts'
    forces is −Σ m g (by the grains on the boundaries, downwards) within the unbalanced force."""
    workdir, _ = smoke_run
    run = read_run(workdir / "results" / "smoke" / scene / "runs" / "1.npz")
    rec = run if state == "final" else run.preload
    cell_data = read_state(vtk_dir(smoke_run, scene), 1, state)["contacts"].cell_data
    ids = run.meta["boundary_ids"]
    carried = sum(footing_force_from_contacts(cell_data, ids[w])[2] for w in ("floor", "left_wall", "right_wall"))
    weight = float(np.sum(DISK_DENSITY * np.pi * rec.r**2) * 9.81)
    assert weight == pytest.approx(run.meta["total_weight"], rel=1e-12)
    assert -carried == pytest.approx(weight, rel=0.02)


def test_boundaries_outline_the_box_and_the_footing(smoke_run):
    workdir, _ = smoke_run
    run = read_run(workdir / "results" / "smoke" / "case2" / "runs" / "1.npz")
    boundaries = read_state(vtk_dir(smoke_run, "case2"), 1, "final")["boundaries"]
    ids = run.meta["boundary_ids"]
    assert sorted(boundaries.cell_data["boundary_id"].tolist()) == sorted(ids.values())
    quad = boundaries.points[boundaries.cells[list(boundaries.cell_data["boundary_id"]).index(ids["footing"])]]
    footing = run.meta["footing"]
    assert quad[:, 2].min() == pytest.approx(footing["bottom_h"], abs=1e-12)
    assert quad[:, 0].max() - quad[:, 0].min() == pytest.approx(footing["width"], rel=1e-12)
    before = read_state(vtk_dir(smoke_run, "case2"), 1, "preload")["boundaries"]
    assert ids["footing"] not in before.cell_data["boundary_id"]  # no footing before the load


def test_translational_energy_of_the_velocities_is_within_yades_kinetic_energy(smoke_run):
    """½ Σ m v² from the recorded velocities (disk masses ρπr²) cannot exceed YADE's kineticEnergy()
    at that step, which adds the rotational part; at the footing's stop the grains move."""
    workdir, _ = smoke_run
    run = read_run(workdir / "results" / "smoke" / "case2" / "runs" / "1.npz")
    data = read_state(vtk_dir(smoke_run, "case2"), 1, "final")["grains"].point_data
    mass = DISK_DENSITY * np.pi * data["radius"] ** 2
    translational = 0.5 * float(np.sum(mass * np.sum(data["velocity"] ** 2, axis=1)))
    assert 0 < translational <= run.meta["kinetic_energy"] * (1 + 1e-9)


def is_a_commit_of_this_checkout(commit):
    """`commit` (-dirty stripped) names a commit that HEAD descends from (git, asked here; the files
    were written at some commit up to HEAD, which others may have moved on since)."""
    sha = commit.removesuffix("-dirty")
    ancestor = subprocess.run(["git", "-C", str(REPO), "merge-base", "--is-ancestor", sha, "HEAD"], capture_output=True)
    return len(sha) == 40 and ancestor.returncode == 0


@pytest.mark.parametrize(("scene", "state"), [("case1", "final"), ("case2", "preload"), ("case2", "final")])
def test_every_file_says_what_it_shows_and_what_made_it(smoke_run, scene, state):
    """Field data of the .vtm and of each .vtp: scene, seed, state, the workflow's version and the
    checkout's commit (one HEAD descends from, git asked here), the run's config hash and YADE version, and the state's
    step and simulated time, which for the pre-load state is the deposition's end (its stages'
    own counts summed) and for the final state the run's end."""
    workdir, _ = smoke_run
    run = read_run(workdir / "results" / "smoke" / scene / "runs" / "1.npz")
    directory = vtk_dir(smoke_run, scene)
    stages = run.meta["stages"]
    if state == "preload":
        stages = stages[: [s["name"] for s in stages].index("friction_switch")]
    expected = {
        "scene": scene,
        "seed": 1.0,
        "state": state,
        "workflow_version": __version__,
        "config_hash": run.meta["config_hash"],
        "yade_version": run.meta["yade_version"],
        "iteration": float(sum(s["iterations"] for s in stages)),
    }
    _, vtm_fields = read_vtm(directory / f"1_{state}.vtm")
    for fields in [vtm_fields] + [field_data(xml_polydata(directory / f"1_{state}" / f"{p}.vtp")) for p in PARTS]:
        assert {k: fields[k] for k in expected} == expected
        assert is_a_commit_of_this_checkout(fields["workflow_commit"]), fields["workflow_commit"]
        assert fields["TimeValue"] == pytest.approx(sum(s["sim_time"] for s in stages), rel=1e-12)
    if state == "preload":
        assert vtm_fields["TimeValue"] == run.meta["preload"]["time"]


def xml_polydata(path):
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    return reader.GetOutput()


def test_the_packings_pvd_lists_its_states_in_time_order(smoke_run):
    directory = vtk_dir(smoke_run, "case2")
    entries = read_collection(directory / "1.pvd")
    assert [name for _, name, _ in entries] == ["preload", "final"]
    assert entries[0][0] < entries[1][0]
    for time, name, file in entries:
        _, fields = read_vtm(file)
        assert fields["state"] == name and fields["TimeValue"] == time
    comment = (directory / "1.pvd").read_text().split("<!--")[1].split("-->")[0]  # the provenance
    words = dict(item.strip().split(" ", 1) for item in comment.split(","))
    assert words["scene"] == "case2" and words["seed"] == "1" and words["workflow_version"] == __version__
    assert is_a_commit_of_this_checkout(words["workflow_commit"])


# --- the README's ParaView recipe (tools/paraview/open_packing.py), with VTK's own filters ---------


def recipe_files(smoke_run):
    """The .pvd files the recipe is checked on: the smoke run's Case 2 seed 1, or PARAVIEW_STUDY's."""
    study = os.environ.get("PARAVIEW_STUDY")
    if study:
        return sorted(Path(study).glob("*/vtk/*.pvd"))
    return [vtk_dir(smoke_run, "case2") / "1.pvd"]


def recorded_state(pvd, name, run):
    """The state a .vtm of `pvd` shows, from the files it was written from: the run file's final or
    pre-load state, or for a stage's time series (<seed>_<stage group>.pvd) its frame_<k> of the
    snapshot file <scene>/snapshots/<seed>.npz (x, h and contacts like a run state's)."""
    if name == "final":
        return run
    if name == "preload":
        return run.preload
    seed, group = Path(pvd).stem.split("_", 1)
    return read_snapshots(Path(pvd).parents[1] / "snapshots" / f"{seed}.npz").frames(group)[int(name.split("_")[1])]


def tubes(contacts, mean_radius, recipe):
    tube = vtkTubeFilter()
    tube.SetInputData(contacts)
    tube.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_POINTS, "forceN")
    tube.SetVaryRadiusToVaryRadiusByScalar()
    tube.SetRadius(recipe.TUBE_RADIUS_FRACTION * mean_radius)
    tube.SetRadiusFactor(recipe.TUBE_RADIUS_FACTOR)
    tube.SetNumberOfSides(recipe.TUBE_SIDES)
    tube.Update()
    return tube.GetOutput()


def glyphs(grains, recipe):
    sphere = vtkSphereSource()  # ParaView's "Sphere" glyph
    sphere.SetRadius(recipe.GLYPH_SOURCE_RADIUS)
    glyph = vtkGlyph3D()
    glyph.SetInputData(grains)
    glyph.SetSourceConnection(sphere.GetOutputPort())
    glyph.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_POINTS, "radius")
    glyph.SetScaleModeToScaleByScalar()
    glyph.SetScaleFactor(recipe.GLYPH_SCALE_FACTOR)
    glyph.OrientOff()
    glyph.Update()
    return glyph.GetOutput(), sphere.GetOutput().GetNumberOfPoints()


def test_the_recipe_tubes_every_contact_scaled_by_its_normal_force(smoke_run):
    """Reader → contacts block → Tube by forceN: one tube (NumberOfSides strips) per contact of the
    run file, each tube's radius, measured from its points' distance to the branch line, linear in
    |normal force| of the run file's contact from R = fraction × mean grain radius at the weakest to
    factor × R at the strongest."""
    recipe = macro()
    for pvd in recipe_files(smoke_run):
        for _, name, file in read_collection(pvd):
            blocks, fields = read_vtm(file)
            contacts, grains = Piece(blocks["contacts"]), Piece(blocks["grains"])
            run = read_run(Path(pvd).parents[1] / "runs" / f"{int(fields['seed'])}.npz")
            state = recorded_state(pvd, name, run)
            mean_radius = 0.5 * (run.r.min() + run.r.max())  # the macro's: the middle of radius's range
            out = tubes(blocks["contacts"], mean_radius, recipe)
            n = len(state.contacts.id)
            sides = recipe.TUBE_SIDES
            assert out.GetNumberOfStrips() == out.GetNumberOfCells() == n * sides, (pvd, name)
            # each line's two ends get `sides` points each, in the order of the lines
            points = vtk_to_numpy(out.GetPoints().GetData()).reshape(n, 2 * sides, 3)
            ends = contacts.points[np.array(contacts.cells)]  # (n, 2, 3)
            axis = ends[:, 1] - ends[:, 0]
            axis /= np.linalg.norm(axis, axis=1)[:, None]
            rel = points - ends[:, :1]
            along = np.einsum("nkj,nj->nk", rel, axis)
            radius = np.linalg.norm(rel - along[..., None] * axis[:, None, :], axis=2)
            tube_radius = radius.mean(axis=1)
            assert np.allclose(radius, tube_radius[:, None], rtol=1e-5)  # round, one radius per tube
            force = np.hypot(state.contacts.normal_force[:, 0], state.contacts.normal_force[:, 1])
            r0 = recipe.TUBE_RADIUS_FRACTION * mean_radius
            expected = r0 * (1 + (recipe.TUBE_RADIUS_FACTOR - 1) * (force - force.min()) / (force.max() - force.min()))
            assert np.allclose(tube_radius, expected, rtol=1e-5), (pvd, name)
            assert tube_radius.min() == pytest.approx(r0, rel=1e-5)
            assert tube_radius.max() == pytest.approx(recipe.TUBE_RADIUS_FACTOR * r0, rel=1e-5)
            assert np.argmax(tube_radius) == np.argmax(force)
            assert len(grains.points) == len(state.x)


def test_the_recipe_draws_every_grain_as_a_disk_of_its_radius(smoke_run):
    """Reader → grains block → Glyph (ParaView's sphere, scaled by radius × GLYPH_SCALE_FACTOR): one
    glyph per grain, every glyph point at the grain's radius (the run file's r) from its centre."""
    recipe = macro()
    for pvd in recipe_files(smoke_run):
        for _, name, file in read_collection(pvd):
            blocks, fields = read_vtm(file)
            run = read_run(Path(pvd).parents[1] / "runs" / f"{int(fields['seed'])}.npz")
            state = recorded_state(pvd, name, run)
            out, per_glyph = glyphs(blocks["grains"], recipe)
            n = len(run.id)
            assert out.GetNumberOfPoints() == n * per_glyph
            points = vtk_to_numpy(out.GetPoints().GetData()).reshape(n, per_glyph, 3)
            centres = np.column_stack([state.x, np.zeros(n), state.h])
            distance = np.linalg.norm(points - centres[:, None, :], axis=2)
            # the glyphs' points are float32: at 3 m (the packing sample) their spacing is 2.4e-7 m
            float32_step = 4 * np.finfo(np.float32).eps * np.abs(centres).max()
            assert np.allclose(distance, run.r[:, None], rtol=1e-5, atol=float32_step)


@pytest.mark.quick
def test_the_macro_builds_the_pipeline_the_tests_check():
    """The macro sets the filters' properties from the constants the two tests above use, and
    the README's details (docs/running.md, which the README links) point to it."""
    text = (REPO / "tools" / "paraview" / "open_packing.py").read_text()
    for line in (
        'tube.Scalars = ["POINTS", "forceN"]',
        'tube.VaryRadius = "By Scalar"',
        "tube.Radius = TUBE_RADIUS_FRACTION * mean_radius",
        "tube.RadiusFactor = TUBE_RADIUS_FACTOR",
        "tube.NumberofSides = TUBE_SIDES",
        'glyph.ScaleArray = ["POINTS", "radius"]',
        "glyph.ScaleFactor = GLYPH_SCALE_FACTOR",
        "glyph.GlyphType.Radius = GLYPH_SOURCE_RADIUS",
        'glyph.GlyphMode = "All Points"',
        "mean_radius = 0.5 * (radius_range[0] + radius_range[1])",
    ):
        assert line in text, line
    assert "docs/running.md" in (REPO / "README.md").read_text()
    running = (REPO / "docs" / "running.md").read_text()
    assert "tools/paraview/open_packing.py" in running
    assert ".vtu" not in running.split("## Looking at a packing")[1].split("\n## ")[0]


def test_a_version_3_run_without_its_contacts_is_refused(smoke_run, tmp_path):
    workdir, _ = smoke_run
    source = workdir / "results" / "smoke" / "case1" / "runs" / "1.npz"
    with np.load(source, allow_pickle=False) as data:
        arrays_ = {k: data[k] for k in data.files if k != "contact_point"}
    broken = tmp_path / "1.npz"
    np.savez(broken, **arrays_)
    with pytest.raises(RunFileError, match="contact_point"):
        read_run(broken)
    shutil.copy(source, tmp_path / "2.npz")
    assert read_run(tmp_path / "2.npz").contacts is not None


def test_packing_figure_draws_the_force_chains(smoke_run, tmp_path, monkeypatch):
    """Case 2's packing figure: every contact's branch segment, its width ∝ |F| (capped), the same
    fraction of a grain diameter at the mean |F| whatever the panel's scale, with the footing drawn."""
    workdir, _ = smoke_run
    run = read_run(workdir / "results" / "smoke" / "case2" / "runs" / "1.npz")
    kept = []
    monkeypatch.setattr(style, "save", lambda fig, path: kept.append(fig))
    figures.packing_figure(run, cell_areas(run, 0.01), [("O", 0.0, 0.06)], tmp_path / "p.png", "case2")
    fig = kept[0]
    (ax,) = [ax for ax in fig.axes if ax.get_label() != "<colorbar>" and not hasattr(ax, "_colorbar")]
    (chains,) = [c for c in ax.collections if isinstance(c, LineCollection)]
    assert len(chains.get_segments()) == len(run.contacts.id)
    magnitude = np.linalg.norm(run.contacts.force, axis=1)
    relative = np.minimum(magnitude / magnitude.mean(), figures.CHAIN_CAP)
    widths = np.asarray(chains.get_linewidths())
    assert np.allclose(widths / relative, widths[0] / relative[0], rtol=1e-12)  # ∝ |F| below the cap
    x0, x1 = ax.get_xlim()
    points_per_diameter = ax.get_window_extent().width / (x1 - x0) * 72 / fig.dpi * 2 * float(np.mean(run.r))
    assert widths[0] / relative[0] == pytest.approx(figures.CHAIN_WIDTH * points_per_diameter, rel=1e-9)
    assert any(isinstance(p, Rectangle) and p.get_width() == run.meta["footing"]["width"] for p in ax.patches)
    assert "force chains" in ax.get_title()
