"""Snapshots during a run (yade/snapshots.py, yade/FORMAT.md "Snapshots") on tiny real YADE scenes:
a run that takes them is bit-identical to one that does not; the frames begin and end at the states
the run file records (written by another code path, measure.final); their spacing is the one asked
for; the workflow runs a chosen seed with them and writes the frames as a ParaView time series, on
which the README's recipe (tools/paraview/open_packing.py) builds one tube per contact."""

import json

import numpy as np
import pytest
from vtkmodules.util.numpy_support import vtk_to_numpy

from granular.io.runfile import read_run
from granular.io.snapshots import read_snapshots
from granular.io.vtk_files import read_collection, write_frames
from scene_util import have_yade, load, run_scene
from test_vtk import Piece, macro, read_vtm, tubes
from workflow_util import smoke_config, snakemake, write_config

pytestmark = pytest.mark.slow  # real YADE scenes and a Snakemake run

# 150 disks, 12 D wide, frictionless deposition, the study's protocol: pushed to the first reach of
# 2a·p, then held for 4 round trips of the wave (deposition, footing and hold: both stage groups)
SCENE = {
    "n_particles": 150,
    "box_width": 0.12,
    "deposition": {"friction_deg": 0.0},
    "loading": {
        "friction_deg": 30.0,
        "footing_width": 0.03,
        "surface_load": 5000.0,
        "approach": "until_force",
        "after_first_reach": "hold",
    },
}
EVERY = 1000  # deposition: a frame every 1000 steps
FRAMES = 6  # footing and hold: 6 to 12 frames


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The same scene and seed run twice, with and without snapshots."""
    assert have_yade(), "needs Debian's yade and unshare (tools/install.sh)"
    directory = tmp_path_factory.mktemp("snapshots")
    plain_proc, plain = run_scene(SCENE, 1, directory / "plain")
    assert plain_proc.returncode == 0, plain_proc.stdout[-2000:] + plain_proc.stderr[-3000:]
    path = directory / "with" / "frames.npz"
    request = {"path": str(path), "deposition": {"every_steps": EVERY}, "footing": {"frames": FRAMES}}
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("SCENE_SNAPSHOTS", json.dumps(request))
        proc, watched = run_scene(SCENE, 1, directory / "with")
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    return plain, watched, path, directory


def test_a_run_that_takes_snapshots_is_the_same_run(runs):
    plain, watched, _, _ = runs
    (a, meta_a), (b, meta_b) = load(plain), load(watched)
    assert sorted(a) == sorted(b)
    for name in a:
        assert np.array_equal(a[name], b[name]), name
    drop = ("timing", "stages")  # wall and CPU times; stages hold no times but are compared below
    assert {k: v for k, v in meta_a.items() if k not in drop} == {k: v for k, v in meta_b.items() if k not in drop}
    assert meta_a["stages"] == meta_b["stages"]


def test_the_frames_begin_and_end_at_the_recorded_states(runs):
    """Deposition frames every EVERY steps from step 0, its last at the pre-load record; the footing's
    first frame is the pre-load state and its last the run's final state, contacts and footing
    included, as the run file (measure.final, another loop) has them."""
    _, watched, path, _ = runs
    run = read_run(watched)
    snaps = read_snapshots(path)
    assert np.array_equal(snaps.id, run.id) and np.array_equal(snaps.r, run.r)
    deposition, footing = snaps.frames("deposition"), snaps.frames("footing")
    stages = {s["name"]: s for s in run.meta["stages"]}
    preload_iter = run.meta["preload"]["iter"]
    assert preload_iter == stages["deposition"]["iterations"]
    iters = [f.iteration for f in deposition]
    assert iters == list(range(0, preload_iter, EVERY)) + ([preload_iter] if preload_iter % EVERY else [])
    for frame in (deposition[-1], footing[0]):
        assert frame.iteration == preload_iter and frame.time == run.meta["preload"]["time"]
        assert np.array_equal(frame.x, run.preload.x) and np.array_equal(frame.h, run.preload.h)
        assert np.array_equal(frame.velocity, run.preload.velocity)
        assert np.array_equal(frame.contacts.id, run.preload.contacts.id)
        assert np.array_equal(frame.contacts.normal_force, run.preload.contacts.normal_force)
    assert np.isnan(deposition[-1].footing_bottom_h)  # no footing before the footing stage
    last = footing[-1]
    assert last.iteration == sum(s["iterations"] for s in run.meta["stages"]) and last.stage == "hold"
    assert np.array_equal(last.x, run.x) and np.array_equal(last.h, run.h)
    for name in ("id", "point", "normal_force", "shear_force"):
        assert np.array_equal(getattr(last.contacts, name), getattr(run.contacts, name)), name
    assert last.footing_bottom_h == run.meta["footing"]["bottom_h"]
    assert list(last.footing_force) == run.meta["footing"]["force"]
    # the push and the hold, evenly spaced in steps: FRAMES to 2·FRAMES on the grid, then the last step
    grid = [f.iteration for f in footing[:-1]]
    assert FRAMES <= len(grid) <= 2 * FRAMES, grid
    assert len(set(np.diff(grid))) == 1 and 0 < last.iteration - grid[-1] <= grid[1] - grid[0]
    assert {f.stage for f in footing} == {"footing", "hold"}
    reach = run.meta["footing"]["first_reach"]["iter"]
    # the push's frames end at the first reach of 2a·p (the footing stage's last step), the hold's begin after it
    assert all(f.iteration <= reach for f in footing if f.stage == "footing")
    assert all(f.iteration > reach for f in footing if f.stage == "hold")
    stats = snaps.meta["stages"]
    assert stats["footing"]["frames"] == len(footing) and stats["deposition"]["frames"] == len(deposition)
    assert stats["footing"]["recorded"] >= len(footing) and stats["footing"]["cpu_s"] > 0


def test_the_frames_open_as_a_time_series_with_the_recipe(runs):
    """write_frames: one .vtm per frame in time order; the recipe's tubes, one per contact of each
    frame, and the footing where the frame has it."""
    _, watched, path, directory = runs
    run, snaps = read_run(watched), read_snapshots(path)
    pvd = directory / "vtk" / "1_footing.pvd"
    count = write_frames(snaps, run.meta, "footing", str(pvd))
    entries = read_collection(pvd)
    frames = snaps.frames("footing")
    assert count == len(entries) == len(frames)
    assert [t for t, _, _ in entries] == [f.time for f in frames] == sorted(f.time for f in frames)
    recipe = macro()
    for (_, _, file), frame in zip(entries, frames, strict=True):
        blocks, fields = read_vtm(file)
        assert fields["iteration"] == frame.iteration and fields["stage"] == frame.stage
        grains = Piece(blocks["grains"])
        assert np.array_equal(grains.points[:, 0], frame.x) and np.array_equal(grains.point_data["radius"], run.r)
        out = tubes(blocks["contacts"], 0.5 * (run.r.min() + run.r.max()), recipe)
        assert out.GetNumberOfCells() == len(frame.contacts.id) * recipe.TUBE_SIDES
        boundaries = Piece(blocks["boundaries"])
        footing = run.meta["boundary_ids"]["footing"]
        quad = boundaries.points[boundaries.cells[list(boundaries.cell_data["boundary_id"]).index(footing)]]
        assert quad[:, 2].min() == pytest.approx(frame.footing_bottom_h, abs=1e-12)
    points = vtk_to_numpy(read_vtm(entries[-1][2])[0]["grains"].GetPoints().GetData())
    assert np.array_equal(points[:, 2], run.h)  # the series ends at the measured state


def test_the_workflow_takes_snapshots_of_the_chosen_seed_only(tmp_path):
    """A Case 2 scene of two seeds with snapshots: {seeds: [1], footing: {frames: 4}}: seed 1's run
    is made by simulate_snapshots and its footing becomes a .pvd of 4 to 9 frames; seed 2 is
    simulate's, with no snapshot file."""
    config = smoke_config()
    config["study"] = "snap"
    scene = config["scenes"]["case2"]
    # the smoke scene with the study's protocol
    scene["simulation"]["loading"] = dict(SCENE["loading"], footing_width=0.045)
    scene["snapshots"] = {"seeds": [1], "footing": {"frames": 4}}
    config["scenes"] = {"case2": scene}
    config["analysis"] = {"application": {"scene": "case2", "point": "O"}}
    configfile = write_config(tmp_path / "snap.yaml", config)
    results = tmp_path / "results" / "snap" / "case2"
    targets = [str(results.relative_to(tmp_path) / p) for p in ("vtk/1_footing.pvd", "runs/2.npz")]
    result = snakemake(tmp_path, *targets, configfile=configfile)
    out = result.stdout + result.stderr  # Snakemake logs its jobs on stderr
    assert "rule simulate_snapshots:" in out or "localrule simulate_snapshots:" in out
    entries = read_collection(results / "vtk" / "1_footing.pvd")
    assert 4 + 1 <= len(entries) <= 2 * 4 + 1
    snaps = read_snapshots(results / "snapshots" / "1.npz")
    run = read_run(results / "runs" / "1.npz")
    assert snaps.meta["seed"] == run.meta["seed"] == 1 and snaps.meta["scene"] == run.meta["scene"]
    assert np.array_equal(snaps.frames("footing")[-1].x, run.x)
    assert not (results / "snapshots" / "2.npz").exists() and (results / "runs" / "2.npz").exists()
    log = (results / "logs" / "simulate" / "1.log").read_text()
    assert f"wrote {len(entries)} snapshot frames" in log  # YADE's own line
    assert "SCENE_SNAPSHOTS" not in log  # the request reaches YADE in its environment, not on its command line
    assert "snapshot frames" not in (results / "logs" / "simulate" / "2.log").read_text()
