"""Gather the per-run extracts of one scene into results/<study>/<scene>/ensemble.nc (rule `gather`)."""
import csv
import datetime
import json
import sys
from importlib.metadata import version
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from granular.extraction import control_points  # noqa: E402
from granular.gather import gather  # noqa: E402

sm = snakemake  # noqa: F821
simulation, measurement = sm.params.simulation, sm.params.measurement
packages = {name: version(name) for name in ("snakemake", "numpy", "scipy", "xarray", "netCDF4", "shapely")}
attrs = {
    "format": "ensemble-2", "study": sm.params.study, "scene": sm.wildcards.scene, "case": sm.params.case,
    "packages": json.dumps(packages),
    "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
    "control_volume": measurement["control_volume"], "density": simulation["density"],
    "gravity": simulation["gravity"], "box_width": simulation["box_width"],
    "mean_diameter": simulation["mean_diameter"],
    "simulation_config": json.dumps(simulation, sort_keys=True),
    "measurement_config": json.dumps(measurement, sort_keys=True),
}
if "loading" in simulation:
    attrs["footing_width"] = simulation["loading"]["footing_width"]
    attrs["surface_load"] = simulation["loading"]["surface_load"]
failed = gather(sm.input.extracts, sm.output.ensemble, control_points(measurement), attrs)
with open(sm.output.failed, "w", newline="") as f:
    writer = csv.DictWriter(f, fieldnames=["seed", "cause"], delimiter="\t")
    writer.writeheader()
    writer.writerows(failed)
