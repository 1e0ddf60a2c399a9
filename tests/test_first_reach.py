"""The footing approach "until_force" (the study's protocol: push at a set speed, stop at the first
step whose vertical force reaches 2a·p) on a tiny real scene. The oracle is a force history recorded
by a PyRunner of the test's own (YADE's O.forces after every step's interaction loop,
tests/yade_first_reach.py), and the kinetic energy recomputed from the bodies' velocities; the
run file written by yade/scene.py must record the same state."""

import json
import math

import numpy as np
import pytest
import xarray as xr

from granular import analysis
from granular.io.ensemble_dataset import FORMAT, gather, scene_attrs
from granular.io.runfile import read_run
from granular.physics import continuum
from granular.physics.extraction import extract_run
from granular.scene import control_points
from scene_util import REPO, have_yade, load, run_scene, run_yade_script

pytestmark = pytest.mark.slow  # real YADE scenes (tests/README.md: not in the quick tier)

SCRIPT = REPO / "tests" / "yade_first_reach.py"
LOAD = {"friction_deg": 30.0, "footing_width": 0.045, "surface_load": 8000.0, "approach": "until_force"}
# 300 disks, 20 D wide, frictionless deposition (Case 2): ~6 s of YADE; 1 cm/s so that the first
# reach takes tens of steps, not one
SCENE = {
    "n_particles": 300,
    "box_width": 0.2,
    "deposition": {"friction_deg": 0.0},
    "loading": dict(LOAD, push_speed=0.01),
}


def run_probe(tmp_path, cfg, seed=1):
    return run_yade_script(SCRIPT, cfg, seed, tmp_path, "first_reach")


@pytest.fixture(scope="module")
def stopped(tmp_path_factory):
    assert have_yade(), "needs Debian's yade and unshare (tools/install.sh)"
    return run_probe(tmp_path_factory.mktemp("stop"), SCENE)


def test_stops_at_the_first_step_whose_force_reaches_the_target(stopped):
    summary, history = stopped["summary"], stopped["history"]
    target = 0.045 * 8000.0
    assert summary["target_force"] == pytest.approx(target, rel=1e-12)
    reach = summary["first_reach"]
    forces = [f for _, f, _ in history]
    assert len(forces) > 10, forces  # the push took tens of steps: the test can see a first reach
    assert forces[-1] >= target > max(forces[:-1]), (forces[-3:], target)
    assert reach["force"][1] == forces[-1] and reach["force_previous_step"] == forces[-2]
    # the stage ends at that very step: no step after it, and the run's final force is that force
    assert history[-1][0] + 1 == reach["iter"] == stopped["final_iter"]
    assert summary["force"][1] == forces[-1]
    assert reach["steps"] == len(history) == summary["approach_steps"]
    # the footing moved at the set speed: its height drops by v·dt per step (YADE's own positions)
    heights = [z for _, _, z in history]
    dt = stopped["stages"][-1]["dt"]
    steps = [a - b for a, b in zip(heights[:-1], heights[1:], strict=True)]
    assert max(steps) == pytest.approx(0.01 * dt, rel=1e-9) and min(steps) == pytest.approx(0.01 * dt, rel=1e-9)
    assert reach["settlement"] == pytest.approx(summary["start_bottom_h"] - summary["bottom_h"], abs=1e-15)


def test_kinetic_energy_at_the_stop_is_half_m_v_squared_of_the_bodies(stopped):
    reach = stopped["summary"]["first_reach"]
    total = stopped["ke_translational"] + stopped["ke_rotational"]
    assert stopped["ke_translational"] > 0  # the packing is moving when the footing first reaches 2a·p
    assert reach["kinetic_energy"] == pytest.approx(total, rel=1e-9)


def test_fixed_then_rest_keeps_the_footing_where_it_first_reached(tmp_path):
    """after_first_reach: rest fixes the footing at its first-reach position; the packing relaxes
    to rest (stage "relax") and the run records the force that remains, below the first reach's."""
    assert have_yade(), "needs Debian's yade and unshare (tools/install.sh)"
    cfg = dict(SCENE, loading=dict(SCENE["loading"], after_first_reach="rest"))
    res = run_probe(tmp_path, cfg)
    summary, history = res["summary"], res["history"]
    reach = summary["first_reach"]
    names = [s["name"] for s in res["stages"]]
    assert names[-2:] == ["footing", "relax"], names
    assert summary["bottom_h"] == reach["bottom_h"]  # not moved after the first reach
    after = [z for it, _, z in history if it + 1 > reach["iter"]]
    assert after and max(after) == min(after) == history[reach["steps"] - 1][2]
    assert summary["force"][1] == history[-1][1] < reach["force"][1]
    assert res["stages"][-1]["unbalanced_force"] < 0.01  # the documented rest criterion


def test_hold_frees_the_footing_under_2ap_for_the_measured_round_trips(tmp_path):
    """after_first_reach: hold. The oracle is the probe's own per-step record of the floor's force
    and the footing's force and height (YADE's O.forces after every step) and YADE's permanent force
    on the footing: the wave's crossing time is the first step after the footing's first contact at
    which the floor's force has moved by 1 % of 2a·p; the hold ends at the first step
    hold_round_trips × 2 × that time after the first reach; the applied force is 2a·p less the
    footing's weight; after the reach the footing no longer moves at the push speed."""
    assert have_yade(), "needs Debian's yade and unshare (tools/install.sh)"
    trips = 2.0
    cfg = dict(SCENE, loading=dict(SCENE["loading"], after_first_reach="hold", hold_round_trips=trips))
    res = run_probe(tmp_path, cfg)
    summary, history, floor = res["summary"], res["history"], res["floor_history"]
    target, dt = summary["target_force"], res["dt"]
    assert [s["name"] for s in res["stages"]][-2:] == ["footing", "hold"]
    # the wave clock, recomputed from the probe's record (a PyRunner sees O.time before the step's
    # increment, footing.py after it: + dt)
    floor = [(it, t + dt, f) for it, t, f in floor]
    contact = next(t for (it, f, z), (_, t, _) in zip(history, floor, strict=True) if f > 0)
    floor0 = floor[0][2]
    arrival = next(t for _, t, f in floor if t > contact and abs(f - floor0) > 0.01 * target)
    wave = summary["wave"]
    assert wave["contact_time"] == pytest.approx(contact, abs=1e-12)
    assert wave["arrival_time"] == pytest.approx(arrival, abs=1e-12)
    crossing = arrival - contact
    assert crossing > 0
    reach_time = summary["first_reach"]["time"]
    assert res["final_time"] - reach_time >= trips * 2 * crossing > res["final_time"] - dt - reach_time
    assert summary["hold"]["time"] == pytest.approx(res["final_time"] - reach_time, abs=1e-12)
    # YADE's own permanent force on the freed footing: 2a·p less its weight (gravity adds that)
    weight = res["footing_mass"] * 9.81
    assert res["applied_force"][2] == pytest.approx(-(target - weight), rel=1e-12)
    # after the reach the footing moves freely: its steps are not all v·dt any more
    after = [z for it, _, z in history if it + 1 > summary["first_reach"]["iter"]]
    steps = [a - b for a, b in zip(after[:-1], after[1:], strict=True)]
    assert max(abs(s - 0.01 * dt) for s in steps) > 1e-3 * 0.01 * dt


def test_load_stopped_at_the_ramps_end(tmp_path):
    """approach load with after_ramp: stop ends at the first step at which ramp_time has passed
    (the applied force has reached 2a·p: YADE's permanent force on the footing, less its weight)."""
    assert have_yade(), "needs Debian's yade and unshare (tools/install.sh)"
    ramp = 0.01
    loading = dict(SCENE["loading"], approach="load", ramp_time=ramp, after_ramp="stop")
    res = run_probe(tmp_path, dict(SCENE, loading=loading))
    summary, dt = res["summary"], res["dt"]
    start = res["floor_history"][0][1]  # O.time before the stage's first step (a PyRunner's view)
    assert ramp <= res["final_time"] - start < ramp + dt + 1e-12
    weight = res["footing_mass"] * 9.81
    assert res["applied_force"][2] == pytest.approx(-(summary["target_force"] - weight), rel=1e-12)
    assert [s["name"] for s in res["stages"]][-1] == "footing"


def test_run_file_records_the_state_at_the_first_reach(tmp_path, stopped):
    """yade/scene.py on the same scene: the run file's footing block, kinetic energy and unbalanced
    force are those of the first-reach step (the same seed gives the same state as the probe)."""
    assert have_yade(), "needs Debian's yade and unshare (tools/install.sh)"
    proc, out = run_scene(SCENE, 1, tmp_path)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-4000:]
    arrays, meta = load(out)
    foot = meta["footing"]
    reach = foot["first_reach"]
    assert foot["approach"] == "until_force" and foot["push_speed"] == 0.01
    assert reach["force"][1] >= foot["target_force"] > reach["force_previous_step"]
    assert meta["kinetic_energy"] == reach["kinetic_energy"] and meta["unbalanced_force"] == reach["unbalanced_force"]
    assert [s["name"] for s in meta["stages"]][-1] == "footing"
    assert reach == stopped["summary"]["first_reach"]  # the probe's PyRunner changed nothing
    assert arrays["stress"].shape == (300, 2, 2) and arrays["preload_stress"].shape == (300, 2, 2)


def strip_by_hand(x, h, p, a, x0, level):
    """The study's strip-load formulas (docs/science.md), written out here: (σ_xx, σ_hh, σ_xh) in the data's frame (h
    up), so the mixed component is minus the one in the depth frame."""
    zp = level - h
    t1, t2 = math.atan((x - x0 + a) / zp), math.atan((x - x0 - a) / zp)
    alpha = t1 - t2
    s1c1, s2c2 = math.sin(t1) * math.cos(t1), math.sin(t2) * math.cos(t2)
    return (
        p / math.pi * (alpha - s1c1 + s2c2),
        p / math.pi * (alpha + s1c1 - s2c2),
        -p / math.pi * (math.sin(t1) ** 2 - math.sin(t2) ** 2),
    )


def test_expected_values_use_the_measured_load_and_position(tmp_path):
    """From a real until_force run file through the pipeline's extract, gather and per-packing
    parameters: the continuum tensor at a point equals the study's formulas evaluated by hand with
    the load the footing actually had at the stop (F/2a, not the target p), its actual centre and
    base, and the packing's own gravity fit."""
    assert have_yade(), "needs Debian's yade and unshare (tools/install.sh)"

    proc, out = run_scene(SCENE, 2, tmp_path)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-4000:]
    _, meta = load(out)
    simulation = {k: v for k, v in json.loads((tmp_path / "scene.json").read_text()).items() if k != "name"}
    simulation.update(mean_diameter=0.01, density=2600.0, gravity=9.81, box_width=0.2)
    bands = {"bin_height": 0.01, "wall_clearance": 0.02, "floor_clearance": 0.02, "surface_clearance": 0.03}
    measurement = {"control_volume": 2.5e-5, "points": {"O": [0.0, 0.06], "A": [0.04, 0.06]}, "profile": bands}
    extract = extract_run(read_run(out), measurement, simulation)
    (tmp_path / "2.json").write_text(json.dumps(extract))
    attrs = scene_attrs(FORMAT, "test", "case2", 2, simulation, measurement)
    gather([tmp_path / "2.json"], tmp_path / "ensemble.nc", control_points(measurement), attrs)
    with xr.open_dataset(tmp_path / "ensemble.nc") as ds:
        params, a = analysis.packing_parameters(ds.load())
    foot = meta["footing"]
    p_actual = foot["first_reach"]["force"][1] / 0.045
    assert a == 0.0225 and params["p"][0] == pytest.approx(p_actual, rel=1e-12)
    assert p_actual != pytest.approx(8000.0, rel=1e-6)  # the actual load, not the target
    H, gamma, K0 = (float(params[k][0]) for k in ("H", "gamma", "K0"))
    x, h = 0.04, 0.06
    for level_name, level in (("surface", H), ("base", foot["bottom_h"])):
        T = continuum.packing_tensors(x, h, params, a, level_name)[0]
        sxx, shh, sxh = strip_by_hand(x, h, p_actual, a, foot["x_center"], level)
        want = [[K0 * gamma * (H - h) + sxx, sxh], [sxh, gamma * (H - h) + shh]]
        np.testing.assert_allclose(T, want, rtol=1e-12)
