"""Rule band_samples: <scene>/grains.nc + ensemble.nc → bands.nc, every grain of each control-height
band normalised by the continuum in its principal frame (src/granular/analysis/bands.py; layout:
workflow/DATASET.md, "The band samples")."""

import xarray as xr

from granular.analysis import bands
from granular.io import band_dataset
from granular.io.snakemake_job import start


def main(sm):
    log = start(sm)
    cfg = sm.params.bands
    with xr.open_dataset(sm.input.ensemble) as ds:
        ds.load()
    per_seed, a, loaded, D = bands.seed_parameters(ds)
    level = sm.params.load_level
    sample, info = bands.scene_sample(sm.input.grains, per_seed, a, loaded, sm.params.measurement, cfg, level, D)
    band_dataset.write(sample, sm.output.bands, ds.attrs, info, sm.rule)
    regions = {str(r): int((sample["region"] == r).sum()) for r in sorted(set(sample["region"]))}
    log.info(
        "%s: %d band grains %s, skipped seeds %s", sm.wildcards.scene, len(sample["x"]), regions, info["skipped_seeds"]
    )


main(snakemake)
