"""Gather the per-run extracts of one scene into results/<study>/<scene>/ensemble.nc (rule `gather`)."""
import csv
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from granular.extraction import control_points  # noqa: E402
from granular.gather import gather, scene_attrs  # noqa: E402

sm = snakemake  # noqa: F821
simulation, measurement = sm.params.simulation, sm.params.measurement
attrs = scene_attrs("ensemble-2", sm.params.study, sm.wildcards.scene, sm.params.case, simulation, measurement)
failed = gather(sm.input.extracts, sm.output.ensemble, control_points(measurement), attrs)
with open(sm.output.failed, "w", newline="") as f:
    writer = csv.DictWriter(f, fieldnames=["seed", "cause"], delimiter="\t")
    writer.writeheader()
    writer.writerows(failed)
