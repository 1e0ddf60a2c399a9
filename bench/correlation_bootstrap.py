"""The correlation module's bootstrap, old against new, in one run: band_correlation and the measured
frame on an ensemble of the default report's size (16 packings of 90 grains in a band, 1000 resamples,
analysis.correlation's defaults), CPU time of each and their ratio.

Old: stats/correlation.py and studies/measured_frame.py as they were at OLD (scipy.stats.bootstrap
calling the statistic once per resample; np.add.at pair sums), loaded from git. New: the working
tree's (every resample at once, one np.bincount per pair sum). The two differ in their intervals
(expanded percentile before, BCa now), not in their cost's meaning: the same resamples, one
exponential fit per resample and component.

    .venv/bin/python bench/correlation_bootstrap.py [--repeat 3] [--old <commit>]
"""

import argparse
import subprocess
import time
import types
from pathlib import Path

import numpy as np

from granular.stats import correlation
from granular.studies import measured_frame

REPO = Path(__file__).resolve().parents[1]
OLD = "7a9be8a"  # the last commit before the batched bootstrap
CFG = {"bin_width_D": 0.5, "max_distance_D": 20.0, "max_lag": 20, "block_grains": 25, "min_units": 8, "bootstrap": 1000}
D = 0.01


def old_modules(commit):
    """(correlation, measured_frame) as they were at commit."""
    mods = []
    for path in ("src/granular/stats/correlation.py", "src/granular/studies/measured_frame.py"):
        src = subprocess.run(
            ["git", "-C", str(REPO), "show", f"{commit}:{path}"], capture_output=True, text=True, check=True
        )
        mod = types.ModuleType(f"old_{Path(path).stem}")
        exec(compile(src.stdout, f"{commit}:{path}", "exec"), mod.__dict__)
        mods.append(mod)
    mods[1].unit_bootstrap, mods[1].unit_ids = mods[0].unit_bootstrap, mods[0].unit_ids
    return mods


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


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="best of this many runs each")
    ap.add_argument("--old", default=OLD, help="the commit of the old code")
    args = ap.parse_args()
    old_corr, old_frame = old_modules(args.old)
    bands = ensemble(np.random.default_rng(1))
    ratios = [b["ratio"]["zz"] for b in bands]
    rows = [
        ("band_correlation", lambda m: m.band_correlation(bands, D, CFG, [1, 5, 10, 20, 50], seed=1)),
        ("measured_frame N=20", lambda m: m.measured_frame(ratios, 20, CFG, seed=1)),
    ]
    print(f"16 packings × 90 grains, {CFG['bootstrap']} resamples; CPU s, best of {args.repeat}")
    print(f"{'':22s} {'old ' + args.old:>12s} {'new':>8s} {'old/new':>8s}")
    for name, f in rows:
        old_mod = old_corr if name.startswith("band") else old_frame
        new_mod = correlation if name.startswith("band") else measured_frame
        t_old, t_new = (cpu(lambda m=m, f=f: f(m), args.repeat) for m in (old_mod, new_mod))
        print(f"{name:22s} {t_old:12.3f} {t_new:8.3f} {t_old / t_new:8.1f}")


if __name__ == "__main__":
    main()
