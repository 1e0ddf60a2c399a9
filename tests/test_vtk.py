"""The VTK files of the smoke run, read back with VTK's own XML reader (the one ParaView uses), against
the run files they come from, YADE's force container and equilibrium."""

import shutil

import numpy as np
import pytest
import xarray as xr
from matplotlib.collections import LineCollection
from matplotlib.patches import Rectangle
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

from granular import figures
from granular.figures import style
from granular.io.runfile import RunFileError, read_run
from granular.physics.extraction import cell_areas

DISK_DENSITY = 2600.0  # config/smoke.yaml's ρ_s


def read_vtu(path):
    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(path))
    reader.Update()
    grid = reader.GetOutput()
    assert grid.GetNumberOfPoints() > 0, f"VTK read no points from {path}"
    points = vtk_to_numpy(grid.GetPoints().GetData())
    point_data = {
        grid.GetPointData().GetArrayName(i): vtk_to_numpy(grid.GetPointData().GetArray(i))
        for i in range(grid.GetPointData().GetNumberOfArrays())
    }
    cell_data = {
        grid.GetCellData().GetArrayName(i): vtk_to_numpy(grid.GetCellData().GetArray(i))
        for i in range(grid.GetCellData().GetNumberOfArrays())
    }
    cells = [
        [grid.GetCell(c).GetPointId(k) for k in range(grid.GetCell(c).GetNumberOfPoints())]
        for c in range(grid.GetNumberOfCells())
    ]
    return points, point_data, cell_data, cells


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
    files = sorted(p.name for p in vtk_dir(smoke_run, scene).glob("*.vtu"))
    assert files == sorted(f"1_{s}_{part}.vtu" for s in states for part in ("grains", "contacts", "boundaries"))


@pytest.mark.parametrize(("scene", "state"), [("case1", "final"), ("case2", "preload"), ("case2", "final")])
def test_grains_match_the_run_file(smoke_run, scene, state):
    workdir, _ = smoke_run
    run = read_run(workdir / "results" / "smoke" / scene / "runs" / "1.npz")
    rec = run if state == "final" else run.preload
    points, data, _, cells = read_vtu(vtk_dir(smoke_run, scene) / f"1_{state}_grains.vtu")
    assert len(points) == len(cells) == len(rec.id) == run.meta["n_particles"]
    assert np.array_equal(data["id"], rec.id)
    assert np.array_equal(points[:, 0], rec.x) and np.array_equal(points[:, 2], rec.h) and not points[:, 1].any()
    assert np.array_equal(data["radius"], rec.r)
    # the most loaded grain's tensor, component by component: (x, z) of the run file in (x, y, z)
    k = int(np.argmax(rec.stress[:, 1, 1]))
    tensor = data["Sigma"][k].reshape(3, 3)
    assert tensor[0, 0] == rec.stress[k, 0, 0] and tensor[0, 2] == rec.stress[k, 0, 1]
    assert tensor[2, 0] == rec.stress[k, 1, 0] and tensor[2, 2] == rec.stress[k, 1, 1]
    assert not tensor[1].any() and not tensor[:, 1].any()
    assert np.allclose(data["sigma"][k].reshape(3, 3), tensor / data["cell_area"][k], rtol=1e-14)
    assert np.array_equal(data["n_contacts"], rec.n_contacts)
    assert np.array_equal(data["velocity"][:, [0, 2]], rec.velocity)


def test_cell_areas_are_the_grain_datasets(smoke_run):
    """V^m of the loaded Case 2 state equals grains.nc's, which the gather_grains job computed."""
    workdir, _ = smoke_run
    _, data, _, _ = read_vtu(vtk_dir(smoke_run, "case2") / "1_final_grains.vtu")
    grains = xr.open_dataset(workdir / "results" / "smoke" / "case2" / "grains.nc")
    count = int(grains["count"].values[0])
    assert count == len(data["cell_area"])
    assert np.array_equal(grains["cell_area"].values[:count], data["cell_area"])


def test_contacts_on_the_footing_sum_to_yades_footing_force(smoke_run):
    """The footing force of the run file is YADE's force container O.forces.f(footing) (yade/footing.py),
    not the contact loop that the VTK contacts come from."""
    workdir, _ = smoke_run
    run = read_run(workdir / "results" / "smoke" / "case2" / "runs" / "1.npz")
    _, _, cell_data, cells = read_vtu(vtk_dir(smoke_run, "case2") / "1_final_contacts.vtu")
    assert len(cells) == len(run.contacts.id) and all(len(c) == 2 for c in cells)
    total = footing_force_from_contacts(cell_data, run.meta["boundary_ids"]["footing"])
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
    _, _, cell_data, _ = read_vtu(vtk_dir(smoke_run, scene) / f"1_{state}_contacts.vtu")
    ids = run.meta["boundary_ids"]
    carried = sum(footing_force_from_contacts(cell_data, ids[w])[2] for w in ("floor", "left_wall", "right_wall"))
    weight = float(np.sum(DISK_DENSITY * np.pi * rec.r**2) * 9.81)
    assert weight == pytest.approx(run.meta["total_weight"], rel=1e-12)
    assert -carried == pytest.approx(weight, rel=0.02)


def test_boundaries_outline_the_box_and_the_footing(smoke_run):
    workdir, _ = smoke_run
    run = read_run(workdir / "results" / "smoke" / "case2" / "runs" / "1.npz")
    points, _, cell_data, cells = read_vtu(vtk_dir(smoke_run, "case2") / "1_final_boundaries.vtu")
    ids = run.meta["boundary_ids"]
    assert sorted(cell_data["boundary_id"].tolist()) == sorted(ids.values())
    quad = points[cells[list(cell_data["boundary_id"]).index(ids["footing"])]]
    footing = run.meta["footing"]
    assert quad[:, 2].min() == pytest.approx(footing["bottom_h"], abs=1e-12)
    assert quad[:, 0].max() - quad[:, 0].min() == pytest.approx(footing["width"], rel=1e-12)
    _, _, pre_data, _ = read_vtu(vtk_dir(smoke_run, "case2") / "1_preload_boundaries.vtu")
    assert ids["footing"] not in pre_data["boundary_id"]  # no footing before the load


def test_translational_energy_of_the_velocities_is_within_yades_kinetic_energy(smoke_run):
    """½ Σ m v² from the recorded velocities (disk masses ρπr²) cannot exceed YADE's kineticEnergy()
    at that step, which adds the rotational part; at the footing's stop the grains move."""
    workdir, _ = smoke_run
    run = read_run(workdir / "results" / "smoke" / "case2" / "runs" / "1.npz")
    _, data, _, _ = read_vtu(vtk_dir(smoke_run, "case2") / "1_final_grains.vtu")
    mass = DISK_DENSITY * np.pi * data["radius"] ** 2
    translational = 0.5 * float(np.sum(mass * np.sum(data["velocity"] ** 2, axis=1)))
    assert 0 < translational <= run.meta["kinetic_energy"] * (1 + 1e-9)


def test_a_version_3_run_without_its_contacts_is_refused(smoke_run, tmp_path):
    workdir, _ = smoke_run
    source = workdir / "results" / "smoke" / "case1" / "runs" / "1.npz"
    with np.load(source, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files if k != "contact_point"}
    broken = tmp_path / "1.npz"
    np.savez(broken, **arrays)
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
