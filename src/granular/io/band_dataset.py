"""The pooled band sample of a scene, results/<study>/<scene>/bands.nc (stats/band_samples.py;
layout: workflow/DATASET.md, "The band samples"): one row per band grain along `grain`, with its
packing, position, region and normalised components; CF attributes and the provenance of the
ensemble.nc it was made with."""

import datetime
import json

import numpy as np
import xarray as xr

from granular.io.ensemble_dataset import CONVENTIONS, history, int32
from granular.io.outputs import atomic_path
from granular.version import source_commit

FORMAT = "bands-1"
# name → (units, long name)
VARIABLES = {
    "seed": ("1", "seed of the packing the grain belongs to (the resampling unit)"),
    "x": ("m", "grain centre, horizontal (box centre at x = 0)"),
    "h": ("m", "grain centre, height above the floor"),
    "band_h": ("m", "height h_b of the band the grain belongs to"),
    "region": ("", "|x| region: band (Case 1), under, beside, far or outer (Case 2)"),
    "ratio_11": ("1", "sigma_11 / E_1: major normal cell stress over the continuum's, in its principal frame"),
    "ratio_33": ("1", "sigma_33 / E_3: minor normal cell stress over the continuum's, in its principal frame"),
    "shear_13": ("1", "sigma_13 / P^c: shear cell stress in the continuum's principal frame over its mean pressure"),
    "E_11": ("Pa", "E_1: major principal stress of the continuum at the grain (its packing's parameters)"),
    "E_33": ("Pa", "E_3: minor principal stress of the continuum at the grain"),
    "theta": ("rad", "rotation of the continuum's principal frame from (x, z) at the grain"),
    "load_share": ("1", "the strip load's share of the continuum's mean pressure at the grain (0 in Case 1)"),
}
PROVENANCE = (
    "source",
    "references",
    "study",
    "scene",
    "case",
    "config_hash",
    "yade_version",
    "packages",
    "workflow_version",
    "mean_diameter",
    "control_volume",
    "simulation_config",
    "measurement_config",
)


def write(sample, path, source_attrs, attrs, rule=None):
    """bands.nc from a pooled sample {variable: (n,)} (band_samples.pooled); source_attrs: the
    ensemble.nc attributes whose provenance it keeps; attrs: what made it (bands, regions, ...);
    rule: the Snakemake rule that writes it, for `history`."""
    n = len(sample["x"])
    data = {}
    for name, (units, long_name) in VARIABLES.items():
        values = np.asarray(sample[name], str if name == "region" else None)
        if values.dtype.kind in "iu":  # CF-1.8 has no 64-bit integers (workflow/DATASET.md, "Conventions")
            values = int32(values, name)
        var = xr.Variable("grain", values, {"long_name": long_name} | ({"units": units} if units else {}))
        data[name] = var
    kept = {k: source_attrs[k] for k in PROVENANCE if k in source_attrs}
    created = datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")
    ds = xr.Dataset(
        data,
        attrs={
            "Conventions": CONVENTIONS,
            "title": f"{kept.get('scene', '?')}: pooled band samples, normalised by the continuum ({FORMAT})",
            "format": FORMAT,
            **kept,
            "workflow_commit": source_commit(),
            "created": created,
            "history": history(created, rule),
            "n_grains": n,
            **{k: v if isinstance(v, (str, int, float)) else json.dumps(v) for k, v in attrs.items()},
        },
    )
    encoding = {
        k: {"zlib": True, "complevel": 4} | ({"_FillValue": np.nan} if ds[k].dtype.kind == "f" else {})
        for k in VARIABLES
        if k != "region"
    }
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, format="NETCDF4", engine="netcdf4", encoding=encoding)


def read(path):
    """(sample {variable: array}, attrs) of bands.nc."""
    with xr.open_dataset(path) as ds:
        sample = {k: ds[k].values for k in VARIABLES}
        return sample, dict(ds.attrs)
