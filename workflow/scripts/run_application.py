"""Rule application: buried-frame CV95 table from the idealised and the measured distribution."""

import pandas as pd
import xarray as xr
from granular import analysis, application, continuum
from granular.outputs import write_json
from granular.smk import start


def main(sm):
    log = start(sm)
    cfg = sm.params.analysis["application"]
    with xr.open_dataset(sm.input.ensemble) as ds:
        ds.load()
    x, h, T = analysis.collect_samples(ds)[cfg["point"]]
    mean, _, a = analysis.continuum_parameters(ds)
    theta = continuum.principal_stresses(continuum.total_stress(x, h, mean["H"], mean["gamma"], mean["K0"],
                                                                mean.get("p", 0.0), a, mean.get("x0", 0.0)))[2]
    measured = continuum.components(T, theta)[cfg["component"]]
    rows = application.application_table(cfg["n_values"], cfg["trials"], sm.params.analysis["seed"], measured,
                                         cfg["quantile"], sm.params.analysis["level"])
    log.info("application from %s:%s %s, %d measured values", cfg["scene"], cfg["point"], cfg["component"],
             len(measured))
    write_json({"source": {k: cfg[k] for k in ("scene", "point", "component")}, "n_measured": int(len(measured)),
                "trials": cfg["trials"], "quantile": cfg["quantile"], "rows": rows}, sm.output.json)
    pd.DataFrame(rows).to_csv(sm.output.table, index=False)


main(snakemake)
