"""Rule vtk_series: the .pvd of one packing, its recorded states in time order (src/granular/io/vtk_files.py)."""

from granular.io import vtk_files
from granular.io.runfile import read_run
from granular.io.snakemake_job import start


def main(sm):
    log = start(sm)
    run = read_run(sm.input.run)
    vtk_files.write_states_collection(run.meta, list(sm.params.states), sm.output[0])
    log.info("%s: %s", sm.output[0], ", ".join(sm.params.states))


main(snakemake)
