"""Snapshots during a run: frames of the grains and their contacts during the deposition and the
footing stages, for a movie in ParaView (format: yade/FORMAT.md, "Snapshots"; the workflow
turns each into a .vtm per frame and a .pvd per stage, src/granular/io/vtk_files.py).

Asked for outside the scene config, like the progress interval: a snapshot reads the state and
changes nothing in it, so it is no part of the run's identity (config_hash) and a run with
snapshots is bit-identical to one without. The environment variable SCENE_SNAPSHOTS holds a JSON
object {"path": <the snapshot file>, "deposition": <spec>, "footing": <spec>} (either stage may be
left out), each <spec> {"every_steps": k} or {"frames": n}, checked against the config schema's
`snapshots` block (workflow/schemas/config.schema.yaml, the one source of its keys):
- every_steps k: a frame at the stage's start and every k steps after it;
- frames n: the same with k chosen during the run, since how long a stage runs is not known in
  advance (the push to the first reach): k starts at 1 and, whenever more than 2n frames are
  kept, every other frame is dropped and k doubled, so between n and 2n frames remain, evenly
  spaced in steps.
Either way the stage's last step is a frame too. The deposition stage covers `deposition`,
`stiffen` and `settle`; the footing stage `footing` and what follows it (`relax`, `hold`)."""

import json
import os
import time

import box_floor
import numpy as np
import runfile
import scene_config
import yaml

from yade import O

ENV = "SCENE_SNAPSHOTS"
FORMAT_VERSION = 1
STAGES = {"deposition": ("deposition", "stiffen", "settle"), "footing": ("footing", "relax", "hold")}
CONFIG_SCHEMA = os.path.join(
    os.path.dirname(os.path.abspath(__file__)), os.pardir, "workflow", "schemas", "config.schema.yaml"
)


def spec_schema():
    """The schema of one stage's spec: the config schema's scenes.<scene>.snapshots.footing (the
    same block as .deposition)."""
    with open(CONFIG_SCHEMA) as handle:
        schema = yaml.safe_load(handle)
    return schema["properties"]["scenes"]["additionalProperties"]["properties"]["snapshots"]["properties"]["footing"]


def requested():
    """(path, {stage: spec}) from SCENE_SNAPSHOTS, None when it is unset or asks for no stage; a
    bad value raises scene_config.ConfigError naming the key (exit 2, before any step)."""
    text = os.environ.get(ENV)
    if not text:
        return None
    try:
        request = json.loads(text)
    except json.JSONDecodeError as err:
        raise scene_config.ConfigError(f"{ENV}: not JSON ({err})") from err
    if not isinstance(request, dict) or not isinstance(request.get("path"), str):
        raise scene_config.ConfigError(f'{ENV}: must be a JSON object with "path" (the snapshot file), got {text!r}')
    unknown = set(request) - {"path", *STAGES}
    if unknown:
        raise scene_config.ConfigError(f"{ENV}: unknown key {sorted(unknown)[0]} (stages: {', '.join(STAGES)})")
    schema = spec_schema()
    specs = {}
    for stage in STAGES:
        if request.get(stage) is None:
            continue
        spec = scene_config._check(request[stage], schema, f"snapshots.{stage}")
        if len(spec) != 1:
            raise scene_config.ConfigError(
                f"snapshots.{stage}: give one of every_steps, frames, got {request[stage]!r}"
            )
        specs[stage] = spec
    return (request["path"], specs) if specs else None


class Recorder:
    """The frames of one stage (STAGES)."""

    def __init__(self, name, spec):
        self.name, self.spec = name, spec
        self.every = spec["every_steps"] if "every_steps" in spec else 1  # frames n: k starts at 1
        self.cap = 2 * spec["frames"] if "frames" in spec else None
        self.start = None  # O.iter at the stage's first frame
        self.closed = False
        self.frames = []
        self.recorded = 0  # frames taken, dropped ones included
        self.cpu_s = 0.0  # CPU time spent taking them (the snapshots' cost)

    def take(self, scene, stage, thin=True):
        cpu0 = time.process_time()
        self.frames.append(frame(scene, self.name, stage))
        self.recorded += 1
        self.cpu_s += time.process_time() - cpu0
        if thin and self.cap is not None and len(self.frames) > self.cap:
            self.every *= 2
            self.frames = [f for f in self.frames if (f["iter"] - self.start) % self.every == 0]

    def enter(self, scene, stage):
        if self.start is None:
            self.start = O.iter
            self.take(scene, stage)

    def step(self, scene, stage):
        if not self.closed and (O.iter - self.start) % self.every == 0:
            self.take(scene, stage)

    def close(self, scene, stage):
        """The last step of the recorder's stages (once: a closed recorder takes no more frames)."""
        if self.start is not None and not self.closed and self.frames[-1]["iter"] != O.iter:
            self.take(scene, stage, thin=False)  # off the grid: kept whatever comes
        self.closed = True


class Snapshots:
    """The run's frames: around(stages.run_stage) is run_stage with the hooks, enter(stage) before
    the stage's first step and step(stage) after every step (before the stage's own each_step);
    close() at the end of the run writes the file."""

    def __init__(self, scene, path, specs):
        self.scene, self.path = scene, path
        self.recorders = {name: Recorder(name, spec) for name, spec in specs.items()}
        self.current = None  # (recorder, stage) of the running stage, if it is recorded
        self.last = {}  # recorder name -> its last stage

    def around(self, run_stage):
        """stages.run_stage with the hooks (yade/scene.py puts it in run_stage's place)."""

        def run_stage_with_snapshots(scene, name, max_time, done, each_step=None, on_check=None):
            self.enter(name)

            def step():
                self.step(name)
                return each_step() if each_step is not None else False

            return run_stage(scene, name, max_time, done, each_step=step, on_check=on_check)

        return run_stage_with_snapshots

    def _recorder(self, stage):
        for name, stages in STAGES.items():
            if stage in stages:
                return self.recorders.get(name)
        return None

    def enter(self, stage):
        recorder = self._recorder(stage)
        if self.current is not None and self.current is not recorder:  # its stages are over: their last step
            self.current.close(self.scene, self.last[self.current.name])
        if recorder is not None:
            recorder.enter(self.scene, stage)
            self.last[recorder.name] = stage
        self.current = recorder

    def step(self, stage):
        if self.current is not None:
            self.current.step(self.scene, stage)

    def finish(self, name):
        """The stage group `name` is over (scene.py: the deposition, before the footing is built):
        its last step is a frame."""
        recorder = self.recorders.get(name)
        if recorder is not None and name in self.last:
            recorder.close(self.scene, self.last[name])
        if self.current is recorder:
            self.current = None

    def close(self):
        """The last step of every recorded stage is a frame; write the file (atomically)."""
        for name, recorder in self.recorders.items():
            if name in self.last:
                recorder.close(self.scene, self.last[name])
        write(self.path, self.scene, self.recorders.values())
        count = sum(len(r.frames) for r in self.recorders.values())
        print(f"[scene] wrote {count} snapshot frames to {self.path}", flush=True)


def frame(scene, stage_group, stage):
    """One frame: the grains' centres and velocities, every real contact (as the run file's), the
    footing's base and force if there is one."""
    pos = np.empty((len(scene.grain_ids), 2))
    vel = np.empty((len(scene.grain_ids), 2))
    for k, i in enumerate(scene.grain_ids):
        state = O.bodies[i].state
        pos[k] = state.pos[0], state.pos[2]
        vel[k] = state.vel[0], state.vel[2]
    pairs, points, normal, shear = [], [], [], []
    for inter in O.interactions:
        if not inter.isReal:
            continue
        cp, fn, fs = inter.geom.contactPoint, inter.phys.normalForce, inter.phys.shearForce
        pairs.append((inter.id1, inter.id2))
        points.append((cp[0], cp[2]))
        normal.append((fn[0], fn[2]))
        shear.append((fs[0], fs[2]))
    foot = scene.footing
    return {
        "stage_group": stage_group,
        "stage": stage,
        "iter": O.iter,
        "time": O.time,
        "x": pos[:, 0],
        "h": pos[:, 1],
        "velocity": vel,
        "contact_id": np.array(pairs, dtype=np.int64).reshape(-1, 2),
        "contact_point": np.array(points, dtype=np.float64).reshape(-1, 2),
        "contact_normal_force": np.array(normal, dtype=np.float64).reshape(-1, 2),
        "contact_shear_force": np.array(shear, dtype=np.float64).reshape(-1, 2),
        "footing_bottom_h": foot.bottom() if foot is not None else float("nan"),
        "footing_force": list(foot.force()) if foot is not None else [float("nan")] * 2,
    }


def write(path, scene, recorders):
    """The snapshot file (yade/FORMAT.md, "Snapshots"): frames of all stages in time order, contacts concatenated."""
    frames = sorted((f for r in recorders for f in r.frames), key=lambda f: f["iter"])
    counts = [len(f["contact_id"]) for f in frames]

    def stack(key, shape):
        return np.concatenate([f[key] for f in frames]).reshape(shape) if frames else np.zeros(shape)

    n = len(scene.grain_ids)
    meta = {
        "format": "snapshots",
        "format_version": FORMAT_VERSION,
        "scene": scene.cfg["name"],
        "seed": scene.seed,
        "run_format_version": runfile.FORMAT_VERSION,
        "boundary_ids": scene.boundary_ids,
        **box_floor.meta_entry(scene.cfg, scene.floor_grains),
        "box": {"x_min": -scene.cfg["box_width"] / 2, "x_max": scene.cfg["box_width"] / 2, "floor_h": 0.0},
        "footing": None
        if scene.footing is None
        else {
            "width": 2 * scene.footing.half_width,
            "thickness": 2 * scene.footing.half_thick,
            "x_center": O.bodies[scene.footing.id].state.pos[0],
        },
        "stages": {
            r.name: {
                "spec": r.spec,
                "every_steps": r.every,
                "frames": len(r.frames),
                "recorded": r.recorded,
                "cpu_s": r.cpu_s,
            }
            for r in recorders
        },
    }
    arrays = {
        "id": np.asarray(scene.grain_ids, dtype=np.int64),
        "r": np.array([scene.radius[i] for i in scene.grain_ids], dtype=np.float64),
        "frame_stage_group": np.array([f["stage_group"] for f in frames], dtype=str).reshape(-1),
        "frame_stage": np.array([f["stage"] for f in frames], dtype=str).reshape(-1),
        "frame_iter": np.array([f["iter"] for f in frames], dtype=np.int64),
        "frame_time": np.array([f["time"] for f in frames], dtype=np.float64),
        "x": stack("x", (-1, n)),
        "h": stack("h", (-1, n)),
        "velocity": stack("velocity", (-1, n, 2)),
        "contact_offset": np.concatenate([[0], np.cumsum(counts)]).astype(np.int64),
        "contact_id": stack("contact_id", (-1, 2)).astype(np.int64),
        "contact_point": stack("contact_point", (-1, 2)),
        "contact_normal_force": stack("contact_normal_force", (-1, 2)),
        "contact_shear_force": stack("contact_shear_force", (-1, 2)),
        "footing_bottom_h": np.array([f["footing_bottom_h"] for f in frames], dtype=np.float64),
        "footing_force": np.array([f["footing_force"] for f in frames], dtype=np.float64).reshape(-1, 2),
    }
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    with runfile.atomic_path(path) as tmp, open(tmp, "wb") as handle:
        np.savez(handle, meta=np.array(json.dumps(meta, sort_keys=True)), **arrays)
