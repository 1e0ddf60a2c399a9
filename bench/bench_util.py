"""What the benchmarks of run_bench.py share: the scenes they build, YADE and Snakemake runs with the
CPU time of each, and the figures they print (say, RESULTS)."""

import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]


PY = sys.executable


# the bench's own YADE scripts (raw_rate.py) import the scene's modules: yade/ on their path
YADE = ["env", f"PYTHONPATH={REPO / 'yade'}", "unshare", "--net", "--map-root-user", "yade", "-n", "-x", "-j1"]


CASE1 = {"deposition": {"friction_deg": 30.0}}
CASE2 = {
    "deposition": {"friction_deg": 0.0},
    "loading": {"friction_deg": 30.0, "footing_width": 0.045, "surface_load": 44400.0},
}
GRAINS = {
    "mean_diameter": 0.01,
    "diameter_spread": 0.05,
    "young_modulus": 1.0e10,
    "stiffness_ratio": 0.5,
    "density": 2600.0,
    "gravity": 9.81,
    "progress_interval_s": 60.0,
}


# The plain protocol (the benchmark's baseline), as scene config values of the same builder
PLAIN = {
    "deposition": {
        "start": "makecloud",
        "cloud_height_factor": 2.0,
        "damping": 0.2,
        "damp_gravity": True,
        "settle_damping": 0.2,
        "max_time": 20.0,
    },
    "time_step": {"mode": "pwave", "pwave_factor": 0.5},
    "equilibrium": {"check_interval": 1000},
}


BANDS = {"bin_height": 0.01, "wall_clearance": 0.02, "floor_clearance": 0.02, "surface_clearance": 0.03}


RESULTS = {}


BENCH_STUDY = "bench"  # the bench configs' study: their Snakemake runs write here


BENCH_RESULTS = f"results/{BENCH_STUDY}"  # (under each Snakemake work dir, e.g. <workdir>/smk/)


def merge(a, b):
    out = dict(a)
    for k, v in b.items():
        out[k] = merge(a.get(k, {}), v) if isinstance(v, dict) else v
    return out


def scene(n, width, *parts):
    cfg = dict(GRAINS, n_particles=n, box_width=width)
    for p in parts:
        cfg = merge(cfg, p)
    return cfg


def say(name, text, **figures):
    RESULTS[name] = figures
    print(f"{name}: {text}", flush=True)


def child_cpu():
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def run_yade(cfg, seed, out, script=None, extra=()):
    """Run the scene (or another yade script); return (meta or stdout, wall s, CPU s of the process)."""
    out = Path(out)
    cfg_path = out.with_suffix(".json")
    cfg_path.write_text(json.dumps(dict(cfg, name=out.stem)))
    args = [str(script or REPO / "yade" / "scene.py"), str(cfg_path)]
    args += list(extra) if script else [str(seed), str(out)]
    c0, w0 = child_cpu(), time.perf_counter()
    proc = subprocess.run(YADE + args, capture_output=True, text=True)
    wall, cpu = time.perf_counter() - w0, child_cpu() - c0
    out.with_suffix(".log").write_text(proc.stdout + proc.stderr)
    if proc.returncode:
        raise RuntimeError(f"yade exit {proc.returncode} for {out}: {proc.stderr[-500:]}")
    if script:
        return proc.stdout, wall, cpu
    with np.load(out, allow_pickle=False) as data:
        meta = json.loads(str(data["meta"]))
    return meta, wall, cpu


def steps_of(meta, stage="deposition"):
    return sum(s["iterations"] for s in meta["stages"] if s["name"] == stage)


def bench_config(n, width, seeds, protocols=(("bench_product", {}), ("bench_plain", PLAIN))):
    meas = {"control_volume": 2.5e-5, "points": {"O": [0.0, 0.10]}, "mirror": False, "profile": BANDS}
    return {
        "study": BENCH_STUDY,
        "yade": {"executable": "yade", "isolate_network": True, "retries": 0},
        "scenes": {
            name: {
                "case": 1,
                "seeds": {"first": 1, "count": seeds},
                "simulation": scene(n, width, CASE1, extra),
                "measurement": meas,
            }
            for name, extra in protocols
        },
    }


def run_snakemake(smk, cfg, scenes):
    """A real Snakemake run (one core) of the bench config in smk; returns (wall s, datasets)."""
    import xarray as xr
    import yaml

    smk.mkdir(exist_ok=True)
    cfg_path = smk / "bench.yaml"
    cfg_path.write_text(yaml.safe_dump(cfg))
    targets = [f"{BENCH_RESULTS}/{s}/ensemble.nc" for s in scenes]
    cmd = [
        str(Path(PY).parent / "snakemake"),
        *targets,
        "-s",
        str(REPO / "Snakefile"),
        "--directory",
        str(smk),
        "--cores",
        "1",
        "--workflow-profile",
        "none",
        "--configfile",
        str(cfg_path),
    ]
    w0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=smk)
    smk_wall = time.perf_counter() - w0
    (smk / "snakemake.log").write_text(proc.stdout + proc.stderr)
    if proc.returncode:
        raise RuntimeError(f"snakemake failed: {proc.stderr[-2000:]}")
    return smk_wall, {s: xr.open_dataset(smk / f"{BENCH_RESULTS}/{s}/ensemble.nc") for s in scenes}


def yade_startup_s(repeats=3):
    """Wall seconds of a YADE process that runs an empty script (median): YADE's own start-up, part of
    every run's YADE time but not of the scene's wall_time."""
    with tempfile.NamedTemporaryFile("w", suffix=".py", delete=False) as f:
        f.write("import sys\nsys.exit(0)\n")
    walls = []
    for _ in range(repeats):
        w0 = time.perf_counter()
        subprocess.run(YADE + [f.name], capture_output=True, check=True)
        walls.append(time.perf_counter() - w0)
    os.unlink(f.name)
    return float(np.median(walls))
