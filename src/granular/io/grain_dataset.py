"""Every grain of every run of a scene in one netCDF4 file, results/<study>/<scene>/grains.nc
(layout: workflow/DATASET.md, "The per-grain dataset").

CF's contiguous ragged-array representation (CF 1.8, section 9.3.3): the grains of all runs lie
one after another along the `grain` dimension, run by run in seed order, and `count(run)` (with
`sample_dimension = "grain"`) says how many belong to each run, so run k holds grains
sum(count[:k]) ... sum(count[:k+1]) − 1. A failed run keeps its place in `run` (the same runs, in the
same order, as ensemble.nc) with count 0.

Streaming: one run is in memory at a time; `run` and `grain` are unlimited dimensions with explicit
chunks (a chunk per record would grow HDF5's in-memory chunk index with the number of runs, as in
gather.py), so the writer's memory does not grow with the number of runs (tests/test_grains.py).
Every value is stored losslessly (float64, zlib + shuffle): x, h, r, Σ^m and the contact count
equal the run file's bit for bit, V^m the extraction's.
"""

import json

import netCDF4
import numpy as np

from granular.io.ensemble_dataset import COMPONENTS, INT, int32, refuse_mixed_config_hashes, set_units
from granular.io.outputs import atomic_path

FORMAT = "grains-1"
GRAIN_CHUNK = 1 << 15  # grains per HDF5 chunk (256 KiB of float64)
RUN_CHUNK = 1024
COMPRESSION = {"zlib": True, "complevel": 4, "shuffle": True}
# HDF5 chunk cache per variable: netCDF's default (64 MiB each) fills up with the chunks already
# written, so the writer's memory grew by ~140 MB over 350 runs of 5000 grains before it would level
# off at ~0.5 GB; a few chunks (the run being written spans at most two) are all it needs
CHUNK_CACHE = 4 << 20

# per-grain variables: name → (dtype, units, long name)
GRAIN_VARIABLES = {
    "grain_seed": (INT, "1", "seed of the run the grain belongs to (the run's `seed`)"),
    "grain_id": (INT, "1", "YADE body id of the grain (run file `id`)"),
    "x": ("f8", "m", "grain centre, horizontal (box centre at x = 0)"),
    "h": ("f8", "m", "grain centre, height above the floor"),
    "r": ("f8", "m", "grain radius"),
    "cell_area": ("f8", "m2", "V^m, area of the grain's Voronoi cell clipped to the box and the free surface"),
    "n_contacts": (INT, "1", "number of real contacts of the grain (grains and walls)"),
}
STRESS = (
    "stress",
    "f8",
    "J/m",
    "extensive stress of the grain Sigma^m_ij = -sum_c (x^c - x^m)_i F^c_j "
    "(compression positive; branch index i first; not symmetrised; run file `stress`)",
)


class GrainsWriter:
    """Write grains.nc run by run: add(run, cell_area) for each run in seed order, then close()."""

    def __init__(self, path, attrs):
        self.nc = nc = netCDF4.Dataset(path, "w", format="NETCDF4")
        nc.createDimension("run", None)
        nc.createDimension("grain", None)
        nc.createDimension("component", len(COMPONENTS))
        self._var("run", INT, ("run",), "1", "run, labelled by its seed")
        self._var("seed", INT, ("run",), "1", "random seed of the packing")
        self._var("status", str, ("run",), "", "ok or failed (a failed run has no grains)")
        count = self._var(
            "count", INT, ("run",), "1", "number of grains of the run (N for an ok run, 0 for a failed one)"
        )
        count.sample_dimension = "grain"
        self._var(
            "first_grain",
            INT,
            ("run",),
            "1",
            "index along `grain` of the run's first grain (sum of the counts before it)",
        )
        self._var("component", str, ("component",), "", "tensor component ij (branch index first)")[:] = np.array(
            COMPONENTS, dtype=object
        )
        for name, (dtype, units, long_name) in GRAIN_VARIABLES.items():
            self._var(name, dtype, ("grain",), units, long_name)
        name, dtype, units, long_name = STRESS
        self._var(name, dtype, ("grain", "component"), units, long_name)
        nc.setncatts(
            {
                "format": FORMAT,
                "representation": "CF contiguous ragged array (CF 1.8, 9.3.3): run k owns "
                "grains first_grain[k] ... first_grain[k] + count[k] - 1 (count.sample_dimension = grain)",
                **attrs,
            }
        )
        self.n_runs = self.n_grains = 0
        self.failed, self.provenance, self.box = [], {}, None

    def _var(self, name, dtype, dims, units, long_name):
        chunks = [{"run": RUN_CHUNK, "grain": GRAIN_CHUNK}.get(d, len(COMPONENTS)) for d in dims]
        extra = COMPRESSION if dims[0] == "grain" else {}
        var = self.nc.createVariable(name, dtype, dims, chunksizes=chunks if dtype is not str else None, **extra)
        if dims[0] == "grain":
            var.set_var_chunk_cache(size=CHUNK_CACHE)
        set_units(var, units, long_name)
        return var

    def add(self, run, cell_area=None):
        """One run (a runfile.Run): its grains if it is ok (cell_area: V^m per grain, in run-file
        order), else only its place in `run` with count 0."""
        nc, i, g = self.nc, self.n_runs, self.n_grains
        seed = int(run.meta["seed"])
        for key in ("yade_version", "config_hash"):
            if run.meta.get(key) is not None:
                self.provenance.setdefault(key, run.meta[key])
        nc["run"][i] = nc["seed"][i] = int32(seed, "seed")
        nc["status"][i] = "ok" if run.ok else "failed"
        n = len(run.id) if run.ok else 0
        nc["first_grain"][i] = int32([g, g + n], "first_grain")[0]  # the next run's start must fit too
        nc["count"][i] = n
        if run.ok:
            self._check_box(seed, run.meta["box"])
            area = np.asarray(cell_area, float)
            if area.shape != (n,):
                raise ValueError(f"seed {seed}: {area.shape} cell areas for {n} grains")
            sl = slice(g, g + n)
            nc["grain_seed"][sl] = np.full(n, seed, dtype=np.int32)
            nc["grain_id"][sl] = int32(run.id, "grain_id")
            nc["x"][sl], nc["h"][sl], nc["r"][sl] = run.x, run.h, run.r
            nc["cell_area"][sl] = area
            nc["n_contacts"][sl] = int32(run.n_contacts, "n_contacts")
            # components in COMPONENTS order: (xx, xz, zx, zz) = stress[:, i, j] row by row
            nc["stress"][sl] = run.stress.reshape(n, 4)
        else:
            self.failed.append(seed)
        self.n_runs += 1
        self.n_grains += n

    def _check_box(self, seed, box):
        if self.box is None:
            self.box = dict(box)
        elif box != self.box:
            raise ValueError(f"seed {seed}: box {box} differs from the first run's {self.box}")

    def close(self):
        box = {f"box_{k}": v for k, v in (self.box or {}).items()}
        self.nc.setncatts(
            {
                "n_runs": self.n_runs,
                "n_grains": self.n_grains,
                "n_failed": len(self.failed),
                "failed_seeds": json.dumps(self.failed),
                **box,
                **{k: v or "unknown" for k, v in self.provenance.items()},
            }
        )
        self.nc.close()


def gather_grains(run_paths, out_path, attrs, cell_areas, read_run, log=None):
    """Write `out_path` from the run files, one at a time. cell_areas(run) → V^m per grain;
    read_run(path) → runfile.Run. Refuses run files of different scene configs (as the ensemble's
    gather does). Returns the writer's counts {n_runs, n_grains, failed}. Written atomically."""
    with atomic_path(out_path) as tmp:
        writer = GrainsWriter(tmp, attrs)
        hashes = {}
        try:
            for path in run_paths:
                run = read_run(path)
                hashes[str(path)] = run.meta.get("config_hash") if run.ok else None
                writer.add(run, cell_areas(run) if run.ok else None)
                if log:
                    log.info("%s: %d grains", path, len(run.id) if run.ok else 0)
        finally:
            writer.close()
        refuse_mixed_config_hashes(hashes)
    return {"n_runs": writer.n_runs, "n_grains": writer.n_grains, "failed": writer.failed}


# ---------------------------------------------------------------------------------------------- #
# reading
# ---------------------------------------------------------------------------------------------- #
def offsets(count):
    """Start index of each run along `grain` (and the total as the last entry) from `count`."""
    return np.concatenate([[0], np.cumsum(np.asarray(count, np.int64))])


def iter_runs(path, variables=("x", "h", "r", "cell_area", "stress", "n_contacts"), max_grains=1 << 21):
    """Yield (seed, {variable: array}) for every ok run of grains.nc, in file order, reading the
    grains of several runs at once (up to max_grains) so that memory stays bounded and chunks are
    decompressed once. `stress` comes as (n, 2, 2) tensors, as in the run file."""
    with netCDF4.Dataset(path) as nc:
        nc.set_auto_mask(False)
        seeds = nc["seed"][:]
        count = nc["count"][:]
        start = offsets(count)
        k = 0
        while k < len(seeds):
            stop = k + 1
            while stop < len(seeds) and start[stop + 1] - start[k] <= max_grains:
                stop += 1
            block = {v: nc[v][start[k] : start[stop]] for v in variables}
            for j in range(k, stop):
                if count[j] == 0:
                    continue
                sl = slice(start[j] - start[k], start[j + 1] - start[k])
                out = {v: block[v][sl] for v in variables}
                if "stress" in out:
                    out["stress"] = out["stress"].reshape(-1, 2, 2)
                yield int(seeds[j]), out
            k = stop
