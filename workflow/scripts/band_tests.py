"""Rule band_tests: <scene>/bands.nc → band_tests.json (hypothesis (iv) per band, region and
component, intervals over packings; src/granular/analysis/bands.py) and tables/band_tests.csv."""

import pandas as pd

from granular.analysis import bands
from granular.io import band_dataset
from granular.io.outputs import write_frame, write_json
from granular.io.snakemake_job import start


def main(sm):
    log = start(sm)
    a = sm.params.analysis
    cfg, level = a["bands"], a["level"]
    sample, attrs = band_dataset.read(sm.input.bands)
    loaded = int(attrs.get("case", 1)) == 2
    results = bands.scene_tests(sample, loaded, cfg, sm.params.units, level, int(a["seed"]))
    out = {"scene": sm.wildcards.scene, "case": int(attrs.get("case", 0)), "level": level, "results": results}
    out |= {k: attrs[k] for k in ("footing_half_width", "region_edges", "load_level") if k in attrs}
    write_json(out, sm.output.json)
    rows = bands.table_rows(sm.wildcards.scene, results)
    write_frame(pd.DataFrame(rows or [{"note": f"{sm.wildcards.scene}: no band grain"}]), sm.output.table)
    for r in rows:
        log.info(
            "h = %g %s %s: n = %d over %d packings, mean %.3f, holds %s %s",
            r["band_h"],
            r["region"],
            r["component"],
            r["n"],
            r["packings"],
            r["mean"],
            r["holds"],
            r["fails_in"],
        )


main(snakemake)
