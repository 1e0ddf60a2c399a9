"""Rule vtk_frames: one stage's snapshot frames of one run as .vtm files and their .pvd time series
(src/granular/io/vtk_files.py)."""

from pathlib import Path

from granular.io import vtk_files
from granular.io.runfile import read_run
from granular.io.snakemake_job import start
from granular.io.snapshots import read_snapshots


def main(sm):
    log = start(sm)
    snapshots = read_snapshots(sm.input.snapshots)
    run = read_run(sm.input.run)
    Path(sm.output.frames).mkdir(parents=True, exist_ok=True)
    count = vtk_files.write_frames(snapshots, run.meta, sm.wildcards.stage, sm.output.pvd)
    if snapshots.meta.get("status") == "failed":
        log.warning("run %s failed (%s): %d frames", sm.input.run, snapshots.meta.get("cause"), count)
    log.info("%d %s frames -> %s", count, sm.wildcards.stage, sm.output.pvd)


main(snakemake)
