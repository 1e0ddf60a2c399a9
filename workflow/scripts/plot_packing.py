"""Rule plot_packing: one packing, disks coloured by their Voronoi-cell stress, control points marked;
the title gives its hexatic order |ψ₆| (src/granular/physics/crystal_order.py)."""

from granular import figures
from granular.io.runfile import read_run
from granular.io.snakemake_job import start
from granular.physics import cells, crystal_order
from granular.scene import control_points


def main(sm):
    log = start(sm)
    run = read_run(sm.input.run)
    points = [(name, x, h) for name, x, h, _ in control_points(sm.params.measurement)]
    if not run.ok:
        log.warning("run %s failed (%s): drawing a notice", sm.input.run, run.meta.get("cause"))
        figures.notice_figure(f"run {run.meta.get('seed')} failed: {run.meta.get('cause')}", sm.output.png)
        return
    box = run.meta["box"]
    _, _, area = cells.packing_cells(run.x, run.h, run.r, box, column_width=sm.params.mean_diameter)
    psi6, _ = crystal_order.hexatic_order(run.x, run.h, run.r, box["x_min"], box["x_max"], box["floor_h"])
    figures.packing_figure(
        run,
        area,
        points,
        sm.output.png,
        f"{sm.wildcards.scene}, seed {run.meta['seed']} (one packing): "
        r"cell stress $\sigma_{zz} = \Sigma_{zz}/V^m$, "
        f"hexatic order |ψ₆| = {psi6:.2f}",
    )


main(snakemake)
