"""The correlation module's bootstrap, old against new, in one run: band_correlation and the measured
frame on an ensemble of the default report's size (16 packings of 90 grains in a band, 1000 resamples,
analysis.correlation's defaults), CPU time of each and their ratio.

Old: stats/correlation.py and studies/measured_frame.py as they were at OLD (scipy.stats.bootstrap
calling the statistic once per resample; np.add.at pair sums), extracted from git with the package
it imported then and timed in a process of its own. New: the working
tree's (every resample at once, one np.bincount per pair sum). The two differ in their intervals
(expanded percentile before, t intervals now), and since 2026-12-24 in what is resampled: the old
code fits c·exp(−r/ℓ) once per resample and component, the new one once in all (the fit has no
interval any more: stats/correlation.py).

    .venv/bin/python bench/correlation_bootstrap.py [--repeat 3] [--old <commit>]
"""

import argparse
import io
import json
import os
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
OLD = "7a9be8a"  # the last commit before the batched bootstrap
CFG = {"bin_width_D": 0.5, "max_distance_D": 20.0, "max_lag": 20, "block_grains": 25, "min_units": 8, "bootstrap": 1000}
D = 0.01


def old_source(commit):
    """src/ of commit extracted to a temporary folder (the package as it was then, with the
    modules it imported then): its path."""
    folder = Path(tempfile.mkdtemp(prefix="old_granular_"))
    archive = subprocess.run(["git", "-C", str(REPO), "archive", commit, "src"], capture_output=True, check=True)
    with tarfile.open(fileobj=io.BytesIO(archive.stdout)) as tar:
        tar.extractall(folder)  # our own repository's archive
    return folder / "src"


def measured(src, repeat):
    """{row: CPU s} from a worker process that imports `granular` from src (None: the installed one)."""
    env = dict(os.environ)
    if src is not None:
        env["PYTHONPATH"] = os.pathsep.join([str(src), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    out = subprocess.run(
        [sys.executable, __file__, "--worker", "--repeat", str(repeat)], env=env, capture_output=True, text=True
    )
    if out.returncode:
        raise SystemExit(f"the worker for {src or 'the working tree'} failed:\n{out.stderr}")
    return json.loads(out.stdout)


def ensemble(rng, packings=16, grains=90, ell=1.0):
    """Bands of an exponential field of correlation exp(−r/ℓ) (tests/test_calibration.py's)."""
    x = np.arange(grains) + rng.uniform(-0.3, 0.3, (packings, grains))
    z = rng.normal(size=(2, packings, grains))
    phi = np.exp(-np.diff(x, axis=-1) / (2 * ell))
    for i in range(1, grains):
        z[..., i] = phi[:, i - 1] * z[..., i - 1] + np.sqrt(1 - phi[:, i - 1] ** 2) * z[..., i]
    e = 0.5 * (z[0] ** 2 + z[1] ** 2)
    return [
        {
            "x": x[p] * D,
            "ratio": {c: e[p] for c in "zz xx xz".split()},
            "residual": {c: e[p] - 1 for c in "zz xx xz".split()},
        }
        for p in range(packings)
    ]


def cpu(f, repeat):
    best = np.inf
    for _ in range(repeat):
        t = time.process_time()
        f()
        best = min(best, time.process_time() - t)
    return best


def worker(repeat):
    """CPU s of every row with the `granular` this process imports, as JSON on stdout."""
    from granular.stats import correlation
    from granular.studies import measured_frame

    bands = ensemble(np.random.default_rng(1))
    ratios = [b["ratio"]["zz"] for b in bands]
    rows = {
        "band_correlation": lambda: correlation.band_correlation(bands, D, CFG, [1, 5, 10, 20, 50], seed=1),
        "measured_frame N=20": lambda: measured_frame.measured_frame(ratios, 20, CFG, seed=1),
    }
    print(json.dumps({name: cpu(f, repeat) for name, f in rows.items()}))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="best of this many runs each")
    ap.add_argument("--old", default=OLD, help="the commit of the old code")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        return worker(args.repeat)
    old, new = measured(old_source(args.old), args.repeat), measured(None, args.repeat)
    print(f"16 packings × 90 grains, {CFG['bootstrap']} resamples; CPU s, best of {args.repeat}")
    print(f"{'':22s} {'old ' + args.old:>12s} {'new':>8s} {'old/new':>8s}")
    for name in new:
        print(f"{name:22s} {old[name]:12.3f} {new[name]:8.3f} {old[name] / new[name]:8.1f}")


if __name__ == "__main__":
    main()
