"""The band-sample rules at the study's size: band_samples (every grain of grains.nc → bands.nc) and
band_tests (bands.nc → the tests, 1000 resamples) on synthetic grains.nc files of M packings of
5000 grains (the paper config's Case 2 M = 5324 and Case 1 M = 1812, and fractions of them for the
scaling), each rule's work timed in a worker process of its own with its peak RSS.

The synthetic packings: grains uniform over the box (1 m × 0.48 m), Σᵐ of exponential principal
values × their cell area, the continuum parameters of the default run (H 0.48 m, γ 2.1e4 N/m³,
K₀ 0.78; Case 2 the strip load 44.4 kPa at the surface); the band at h_O ± D, as the default
config's analysis.bands. The files are written with the workflow's own GrainsWriter.

    .venv/bin/python bench/band_samples.py [--workdir DIR] [--sizes case2:5324,case2:1331,case1:1812]
"""

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from granular.scene import mirror_name

N = 5000
BOX = {"x_min": -0.5, "x_max": 0.5, "floor_h": 0.0}
PARAMS = {"H": 0.48, "gamma": 2.1e4, "K0": 0.78}
LOAD = {"p": 4.44e4, "x0": 0.0, "h_base": 0.47}
A = 0.0225
POINTS = {
    1: {"O": [0.0, 0.10]},
    2: {
        "O": [0.0, 0.35],
        "A": [0.08, 0.35],
        "B": [0.15, 0.35],
        mirror_name("A"): [-0.08, 0.35],
        mirror_name("B"): [-0.15, 0.35],
    },
}
CFG = {"band_half_height_D": 1.0, "region_edges": [0.1, 0.2], "below": 0.1, "bootstrap": 1000, "targets": [0.1, 0.05]}
CORR = {"block_grains": 25, "min_units": 8}


def make_grains(path, packings, seed=1):
    """A synthetic grains.nc of `packings` runs of N grains (module docstring); its write time."""
    from granular.io.grain_dataset import GrainsWriter

    rng = np.random.default_rng(seed)
    t = time.perf_counter()
    writer = GrainsWriter(path, {"scene": "bench", "case": 0})
    for s in range(1, packings + 1):
        x, h = rng.uniform(-0.495, 0.495, N), rng.uniform(0.005, 0.475, N)
        area = rng.uniform(6e-5, 1e-4, N)
        e = rng.exponential(1.0e4, (N, 2))
        stress = np.zeros((N, 2, 2))
        stress[:, 0, 0], stress[:, 1, 1] = e[:, 0] * area, e[:, 1] * area
        run = SimpleNamespace(
            meta={"seed": s, "box": BOX, "status": "ok"},
            ok=True,
            id=np.arange(N),
            x=x,
            h=h,
            r=np.full(N, 0.005),
            n_contacts=np.full(N, 4, np.int32),
            stress=stress,
        )
        writer.add(run, area)
    writer.close()
    return time.perf_counter() - t


def worker(path, case, packings, out_dir):
    """Both rules' work on one file, as the rules do it (analysis/bands.py), timed: JSON on stdout."""
    from granular.analysis import bands
    from granular.io import band_dataset

    per_seed = {s: PARAMS | (LOAD if case == 2 else {}) for s in range(1, packings + 1)}
    measurement = {"points": POINTS[case], "profile": {"wall_clearance": 0.05}}
    t, c = time.perf_counter(), time.process_time()
    sample, info = bands.scene_sample(
        path, per_seed, A if case == 2 else 0.0, case == 2, measurement, CFG, "surface", 0.01
    )
    band_dataset.write(sample, Path(out_dir) / "bands.nc", {"scene": "bench", "case": case}, info)
    samples_s = (time.perf_counter() - t, time.process_time() - c)
    rss_samples = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    t, c = time.perf_counter(), time.process_time()
    sample, _ = band_dataset.read(Path(out_dir) / "bands.nc")
    results = bands.scene_tests(sample, case == 2, CFG, CORR, 0.95, 1)
    tests_s = (time.perf_counter() - t, time.process_time() - c)
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(
        json.dumps(
            {
                "band_grains": int(len(sample["x"])),
                "band_samples_wall_s": samples_s[0],
                "band_samples_cpu_s": samples_s[1],
                "band_samples_peak_mb": rss_samples,
                "band_tests_wall_s": tests_s[0],
                "band_tests_cpu_s": tests_s[1],
                "peak_mb": rss,
                "regions": {r["region"]: r["n"] for r in results},
            }
        )
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workdir", type=Path, default=None)
    ap.add_argument("--sizes", default="case2:5324,case2:1331,case1:1812,case1:453")
    ap.add_argument("--worker", nargs=4, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        path, case, packings, out = args.worker
        return worker(path, int(case), int(packings), out)
    work = args.workdir or Path(tempfile.mkdtemp(prefix="bench_bands_"))
    for item in args.sizes.split(","):
        scene, m = item.split(":")
        case, m = int(scene[-1]), int(m)
        d = work / f"{scene}_{m}"
        d.mkdir(parents=True, exist_ok=True)
        path = d / "grains.nc"
        made = make_grains(path, m) if not path.exists() else float("nan")
        out = subprocess.run(
            [sys.executable, __file__, "--worker", str(path), str(case), str(m), str(d)], capture_output=True, text=True
        )
        if out.returncode:
            raise SystemExit(f"the worker for {item} failed:\n{out.stderr}")
        row = json.loads(out.stdout)
        size_gb = path.stat().st_size / 1e9
        print(f"{scene} M={m}: grains.nc {size_gb:.2f} GB (written in {made:.0f} s); " + json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
