"""Rule vtk: the .vtm (and its .vtp pieces) of one recorded state of one run (src/granular/io/vtk_files.py)."""

from granular.io import vtk_files
from granular.io.runfile import read_run
from granular.io.snakemake_job import fail, start
from granular.physics.extraction import cell_areas


def main(sm):
    log = start(sm)
    run = read_run(sm.input.run)
    state_name = sm.wildcards.state
    if not run.ok:  # recorded as failed (failed_runs.tsv): empty pieces, so that the study goes on
        log.warning("run %s failed (%s): writing empty VTK files", sm.input.run, run.meta.get("cause"))
        vtk_files.write_empty(run.meta, state_name, sm.output.vtm)
        return
    state = run if state_name == "final" else run.preload
    if state is None:
        fail(f"{sm.input.run}: no {state_name} state (only Case 2 records a pre-load state)")
    area = cell_areas(state, sm.params.mean_diameter)
    try:
        vtk_files.write_state(run, state_name, area, sm.output.vtm)
    except ValueError as err:
        fail(str(err))
    log.info("%d grains, %d contacts -> %s", len(state.id), len(state.contacts.id), sm.output.vtm)


main(snakemake)
