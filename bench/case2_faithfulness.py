"""Case 2 speed levers against a reference ensemble, through the workflow's own datasets.

    .venv/bin/python bench/case2_faithfulness.py [--markdown] <reference ensemble.nc> <protocol ensemble.nc>...

For each quantity: mean ± standard error per protocol and the difference to the reference in units
of the combined SE (unpaired: different depositions). Pre-load porosity, H and K₀ (fitted on the
unloaded packing), the footing's settlement and final load, and Σ_zz, Σ_xx, Σ_xz at O, A, B, each run's
point and its mirror averaged first (the mirror reflected: granular.scene.pooled_with_mirror), so that
every run gives one independent value. Then steps and CPU seconds per packing and their ratio."""

import argparse
import sys

import numpy as np
import xarray as xr

from granular.analysis import tensors
from granular.scene import is_mirror, pooled_with_mirror

QUANTITIES = ["porosity", "H", "K0", "settlement", "footing_force"]
COST = ("iterations", "cpu_time")
COMPONENTS = {"zz": (1, 1), "xx": (0, 0), "xz": (0, 1)}


def columns(ds):
    ok = ds["status"].values == "ok"
    out = {q: ds[q].values[ok] for q in QUANTITIES}
    T = tensors(ds["extensive_stress"].values, [str(c) for c in ds["component"].values])
    cells = {str(p): T[:, k] for k, p in enumerate(ds["point"].values)}
    for point in [p for p in cells if not is_mirror(p)]:
        pooled = pooled_with_mirror(point, cells)
        for comp, (i, j) in COMPONENTS.items():
            out[f"S{comp}({point})"] = pooled[ok, i, j]
    out["iterations"] = ds["iterations"].values[ok]
    out["cpu_time"] = ds["cpu_time"].values[ok]
    return out


def mean_se(x):
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    return x.mean(), x.std(ddof=1) / np.sqrt(len(x)), len(x)


def table(reference, protocols):
    ref = columns(reference)
    rows = []
    for name, ds in protocols:
        cols = columns(ds)
        for key, values in cols.items():
            m, se, n = mean_se(values)
            mr, ser, nr = mean_se(ref[key])
            z = (m - mr) / np.hypot(se, ser)
            rows.append(
                {
                    "protocol": name,
                    "quantity": key,
                    "mean": m,
                    "se": se,
                    "M": n,
                    "ref_mean": mr,
                    "ref_se": ser,
                    "ref_M": nr,
                    "diff_se": z,
                    "ratio": m / mr if mr else np.nan,
                }
            )
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--markdown", action="store_true")
    ap.add_argument("reference")
    ap.add_argument("protocols", nargs="+")
    args = ap.parse_args(argv)
    reference = xr.open_dataset(args.reference)
    datasets = [xr.open_dataset(p) for p in args.protocols]
    protocols = [(f"{ds.attrs['study']}/{ds.attrs['scene']}", ds) for ds in datasets]
    rows = table(reference, protocols)
    if args.markdown:
        print("| protocol | quantity | mean ± SE (M) | reference mean ± SE (M) | difference / combined SE | ratio |")
        print("|---|---|---|---|---|---|")
        fmt = "| {protocol} | {quantity} | {mean:.4g} ± {se:.2g} ({M}) | {ref_mean:.4g} ± {ref_se:.2g} ({ref_M}) | {diff_se:+.2f} | {ratio:.3g} |"
    else:  # the bench's line format (bench/README.md): science judged in combined SEs, cost by its ratio
        fmt = (
            "case2.{figure}.{quantity}: {protocol} {mean:.4g} ± {se:.2g} (M = {M}), reference "
            "{ref_mean:.4g} ± {ref_se:.2g} (M = {ref_M}); difference {diff_se:+.2f} SE; {judge}"
        )
    for row in rows:
        cost = row["quantity"] in COST
        figure = "ensemble_cost" if cost else "faithfulness"
        judge = f"speed-up {1 / row['ratio']:.2f}×" if cost else "target |d| <= 1 SE"
        print(fmt.format(**row, figure=figure, judge=judge))


if __name__ == "__main__":
    sys.exit(main())
