"""Every grain of every run of one scene into results/<study>/<scene>/grains.nc (rule `gather_grains`;
layout: workflow/DATASET.md, "The per-grain dataset")."""

from pathlib import Path

from granular.io.ensemble_dataset import scene_attrs
from granular.io.grain_dataset import FORMAT, gather_grains
from granular.io.runfile import read_run
from granular.io.snakemake_job import start
from granular.physics.extraction import cell_areas


def main(sm):
    log = start(sm)
    simulation = sm.params.simulation
    attrs = scene_attrs(
        FORMAT, sm.params.study, sm.wildcards.scene, sm.params.case, simulation, sm.params.measurement, sm.rule
    )
    attrs["state"] = (
        "final packing (Case 2: loaded, with the footing); the pre-load state of Case 2 is in the run "
        "files only (yade/FORMAT.md)"
    )
    done = gather_grains(
        sm.input.runs, sm.output.grains, attrs, lambda run: cell_areas(run, simulation["mean_diameter"]), read_run, log
    )
    log.info(
        "%d runs (%d failed), %d grains -> %s (%.1f MB)",
        done["n_runs"],
        len(done["failed"]),
        done["n_grains"],
        sm.output.grains,
        Path(sm.output.grains).stat().st_size / 1e6,
    )


main(snakemake)
