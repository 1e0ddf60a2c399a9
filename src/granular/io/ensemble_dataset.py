"""Stream per-run extracts into one netCDF4 file per scene (layout: workflow/DATASET.md).

One extract is in memory at a time; `run`, `bin` and `sample` are unlimited dimensions, so memory
does not grow with the number of runs.
"""

import csv
import datetime
import json
import os
import shlex
import sys
from importlib.metadata import version
from pathlib import Path

import netCDF4
import numpy as np

from granular.io.outputs import atomic_path
from granular.scene import ATTRIBUTE as SCENE_ATTRIBUTE
from granular.scene import Scene
from granular.version import __version__, source_commit

COMPONENTS = ("xx", "xz", "zx", "zz")
NAN = float("nan")
CHUNKS = {"run": 512, "bin": 64, "sample": 4096}  # chunk length along each unlimited dimension

# per-run scalar variables: name → (units, long name, how to read it from an extract)
RUN_VARIABLES = {
    "dt": ("s", "time step", lambda e: e["meta"]["dt"]),
    "iterations": ("1", "total time steps", lambda e: sum(s["iterations"] for s in e["meta"]["stages"])),
    "sim_time": ("s", "simulated time", lambda e: sum(s["sim_time"] for s in e["meta"]["stages"])),
    "wall_time": ("s", "wall time of the YADE process", lambda e: e["meta"]["timing"]["total"]["wall_s"]),
    "cpu_time": ("s", "CPU time of the YADE process", lambda e: e["meta"]["timing"]["total"]["cpu_s"]),
    "n_particles": ("1", "grains in the packing", lambda e: e["meta"]["n_particles"]),
    "max_overlap_ratio": ("1", "max penetration / smaller radius", lambda e: e["meta"]["max_overlap_ratio"]),
    "unbalanced_force": ("1", "unbalanced force ratio at the end", lambda e: e["meta"]["unbalanced_force"]),
    "kinetic_energy": ("J/m", "kinetic energy at the end", lambda e: e["meta"]["kinetic_energy"]),
    "force_balance_error": ("1", "|sum of boundary forces + weight| / weight", lambda e: e["force_balance_error"]),
    "surface_h": ("m", "median height of the free surface", lambda e: e["surface_h"]),
    "footing_force": ("N/m", "vertical force on the footing", lambda e: e["meta"]["footing"]["force"][1]),
    "footing_x": ("m", "footing centre", lambda e: e["meta"]["footing"]["x_center"]),
    "footing_bottom_h": ("m", "height of the footing base", lambda e: e["meta"]["footing"]["bottom_h"]),
    "footing_start_h": (
        "m",
        "height of the free surface under the footing before loading (its base at the start)",
        lambda e: e["meta"]["footing"]["start_bottom_h"],
    ),
    "settlement": (
        "m",
        "footing settlement: base before loading minus base at the end",
        lambda e: e["meta"]["footing"]["settlement"],
    ),
    "footing_force_x": ("N/m", "horizontal force on the footing", lambda e: e["meta"]["footing"]["force"][0]),
    "footing_steps": ("1", "time steps of the footing stages (footing, relax)", lambda e: _footing_total(e, "steps")),
    "footing_cpu_time": ("s", "CPU time of the footing stages (footing, relax)", lambda e: _footing_total(e, "cpu")),
    "first_reach_force": (
        "N/m",
        "vertical force on the footing at its first reach of 2a p (approach until_force)",
        lambda e: e["meta"]["footing"]["first_reach"]["force"][1],
    ),
    "first_reach_settlement": (
        "m",
        "footing settlement at its first reach of 2a p (approach until_force)",
        lambda e: e["meta"]["footing"]["first_reach"]["settlement"],
    ),
    "first_reach_kinetic_energy": (
        "J/m",
        "kinetic energy of the grains at the footing's first reach of 2a p (approach until_force)",
        lambda e: e["meta"]["footing"]["first_reach"]["kinetic_energy"],
    ),
}
FOOTING_STAGES = ("footing", "relax")
# run variables that depend on the machine and its load, not on (config, seed, YADE version)
TIMING_VARIABLES = ("wall_time", "cpu_time", "footing_cpu_time")


def _footing_total(extract, what):
    """Steps or CPU seconds of the run's footing stages (NaN without a footing)."""
    meta = extract["meta"]
    if "footing" not in meta:
        return None
    if what == "steps":
        return sum(s["iterations"] for s in meta["stages"] if s["name"] in FOOTING_STAGES)
    return sum(meta["timing"][name]["cpu_s"] for name in FOOTING_STAGES if name in meta["timing"])


FIT_VARIABLES = {
    "H": ("m", "fitted free-surface height, sigma_zz = gamma (H - h)"),
    "H_se": ("m", "standard error of H"),
    "gamma": ("N/m3", "fitted unit weight"),
    "gamma_se": ("N/m3", "standard error of gamma"),
    "porosity": ("1", "porosity n = 1 - gamma / (rho_s g)"),
    "porosity_se": ("1", "standard error of the porosity"),
    "porosity_disks": ("1", "porosity 1 - sum(pi r^2) / (L H)"),
    "r2": ("1", "r^2 of the gravity regression"),
    "K0": ("1", "at-rest ratio sum(sigma_xx) / sum(sigma_zz) over the fitted bands"),
    "K0_band_mean": ("1", "mean over the fitted bands of sigma_xx / sigma_zz"),
    "K0_slope": ("1", "slope of sigma_xx regressed on sigma_zz over the fitted bands"),
    "surface_mean_top": ("m", "mean top of the free-surface columns of the unloaded packing"),
    "hexatic_order": (
        "1",
        "mean |psi_6| of the unloaded packing's interior grains (src/granular/physics/crystal_order.py)",
    ),
    "psi6_shared": ("1", "|<psi_6>| of the unloaded packing's interior grains (1: one crystal of one orientation)"),
    "lattice_angle": (
        "degree",
        "arg<psi_6>/6 of the unloaded packing's interior grains (0: rows parallel to the floor)",
    ),
}
# K0 from the contacts of the fitted bands (src/granular/physics/fabric.py fills them): orientation
# bins of 30 deg centred on 0, 30, ..., 150 deg of the branch vector, modulo 180 (0: horizontal)
FABRIC_BINS_DEG = (0, 30, 60, 90, 120, 150)
FABRIC_VARIABLES = {
    "K0_contacts": ("1", "K0 of the fitted bands recomputed from the contacts (equals K0)"),
    "K0_horizontal": ("1", "the part of K0 carried by horizontal contacts (0 +- 15 deg)"),
    "K0_diagonal": ("1", "the part of K0 carried by the lattice diagonals (60 and 120 +- 15 deg)"),
    "K0_rest": ("1", "the part of K0 carried by the other contacts (30, 90 and 150 +- 15 deg)"),
    **{f"K0_bin{c}": ("1", f"the part of K0 carried by contacts at {c} +- 15 deg") for c in FABRIC_BINS_DEG},
    "fabric_xx": ("1", "fabric <n_x n_x> of the fitted bands' grain-grain contacts"),
    "fabric_xz": ("1", "fabric <n_x n_z> of the fitted bands' grain-grain contacts"),
    "force_fabric_xx": ("1", "force-weighted fabric sum(f_n n_x n_x) / sum(f_n)"),
    "force_fabric_xz": ("1", "force-weighted fabric sum(f_n n_x n_z) / sum(f_n)"),
    "horizontal_contact_share": ("1", "share of the fitted bands' grain-grain contacts within 15 deg of horizontal"),
    "H_over_W": (
        "1",
        "mean horizontal normal force / (sqrt(3) x mean diagonal normal force): H/W of a triangular lattice",
    ),
    "coordination": ("1", "mean contacts of the fitted bands' grains with at least 2"),
    "K0_lattice": ("1", "1/3 + 2 (H/W) / sqrt(3): K0 of a triangular lattice with these forces"),
    "K0_sff": ("1", "force_fabric_xx / force_fabric_zz: K0 of the stress-force-fabric relation (normal forces)"),
}
FIT_VARIABLES.update(FABRIC_VARIABLES)
# the footing's response (granular.physics.response, structure): per run and slab, band and bin, state
SLAB_VARIABLES = {
    "slab_total_force": (
        "N/m",
        "mean over the slab of the vertical force the contacts carry across its lines, at the end",
    ),
    "slab_force": ("N/m", "the footing's share of it: stop minus pre-load (Case 2)"),
    "slab_load_fraction": ("1", "slab_force / the footing's vertical force at the end (Case 2)"),
}
BAND_VARIABLES = {
    "band_stress": ("Pa", "bin-mean stress of the band's |x| bin at the end, mirrored side folded (sigma_xz flipped)"),
    "band_delta_stress": ("Pa", "the same, stop minus pre-load (Case 2): the footing's response"),
}
STATES = ("stop", "preload")
REGION_VARIABLES = {  # name in the extract's structure entry → (units, long name)
    "n_grains": ("1", "grains with centre in the region under the footing"),
    "psi6": ("1", "mean |psi_6| of the region's interior grains"),
    "psi6_shared": ("1", "|<psi_6>| of the region's interior grains (1: one crystal of one orientation)"),
    "lattice_angle": ("degree", "lattice angle arg<psi_6>/6 (0: rows parallel to the floor)"),
    "n_order_grains": ("1", "interior grains of the region averaged for psi_6"),
    "coordination": ("1", "mean contacts of the region's non-rattlers (grains with at least 2 contacts)"),
    "rattler_fraction": ("1", "share of the region's grains with fewer than 2 contacts"),
    "mean_normal_force": ("N/m", "mean normal force <f> of the region's grain-grain contacts"),
    "n_force_contacts": ("1", "grain-grain contacts with contact point in the region"),
}
PROFILES = {
    "profile": "unloaded packing (the gravity fit's input)",
    "loaded_profile": "loaded packing (Case 2, diagnostic; NaN in Case 1)",
}


def _value(read, extract):
    try:
        value = read(extract)
    except (KeyError, TypeError):
        return NAN
    return NAN if value is None else float(value)


# CF 1.8 (section 2.2) allows integers of at most 32 bits; the datasets declare CF-1.8, so every
# integer variable (seeds, body ids, grain counts and indices) is stored as int32, and a value that
# does not fit stops the write (workflow/DATASET.md, "Conventions")
INT = "i4"
INT_RANGE = np.iinfo(np.int32)


def int32(values, name):
    """`values` as int32 for variable `name`, or OverflowError naming it if any does not fit (a
    plain cast would wrap around without a word)."""
    a = np.asarray(values)
    if a.size and (a.min() < INT_RANGE.min or a.max() > INT_RANGE.max):
        raise OverflowError(
            f"{name}: values from {a.min()} to {a.max()} do not fit CF-1.8's 32-bit integers "
            f'({INT_RANGE.min} to {INT_RANGE.max}; workflow/DATASET.md, "Conventions")'
        )
    return a.astype(np.int32)


def set_units(var, units, long_name):
    """CF's units and long_name of a variable: a string variable (labels) gets no units."""
    var.long_name = long_name
    if var.dtype is not str:
        var.units = units


class EnsembleWriter:
    def __init__(self, path, points, attrs, response_layout=None):
        """response_layout: the scene's granular.physics.response.layout, the response's dimensions;
        without it (a caller of before the response) the file has no response variables."""
        self.nc = netCDF4.Dataset(path, "w", format="NETCDF4")
        nc = self.nc
        for dim, size in (("run", None), ("point", len(points)), ("component", 4), ("bin", None), ("sample", None)):
            nc.createDimension(dim, size)
        self.point_names = [p[0] for p in points]
        self._var("run", INT, ("run",), "1", "run, labelled by its seed")
        self._var("seed", INT, ("run",), "1", "random seed of the packing")
        self._var("point", str, ("point",), "", "control point")[:] = np.array(self.point_names, dtype=object)
        self._var("component", str, ("component",), "", "tensor component ij (branch index first)")[:] = np.array(
            COMPONENTS, dtype=object
        )
        self._var("point_x", "f8", ("point",), "m", "control point, horizontal")[:] = [p[1] for p in points]
        self._var("point_h", "f8", ("point",), "m", "control point, height above the floor")[:] = [p[2] for p in points]
        self._var("mirror_sign", "i4", ("point",), "1", "+1 point, -1 mirror (sigma_xz flips)")[:] = [
            p[3] for p in points
        ]
        self._var("status", str, ("run",), "", "ok or failed")
        self._var("cause", str, ("run",), "", "why a failed run failed")
        self._var("converged", "i1", ("run",), "1", "1 if at rest by the scene's criterion")
        for name, (units, long_name, _) in RUN_VARIABLES.items():
            self._var(name, "f8", ("run",), units, long_name)
        for name, (units, long_name) in FIT_VARIABLES.items():
            self._var(name, "f8", ("run",), units, long_name)
        self._var(
            "extensive_stress",
            "f8",
            ("run", "point", "component"),
            "J/m",
            "extensive stress of the control region, Sigma^c = sigma^m V^c (compression positive)",
        )
        self._var(
            "cell_stress",
            "f8",
            ("run", "point", "component"),
            "Pa",
            "stress of the cell containing the point, sigma^m = Sigma^m / V^m",
        )
        self._var("cell_area", "f8", ("run", "point"), "m2", "clipped Voronoi cell area V^m")
        self._var("cell_grain", INT, ("run", "point"), "1", "body id of the grain whose cell holds the point")
        self._var("profile_h", "f8", ("bin",), "m", "band centre height")
        for prefix, which in PROFILES.items():
            for comp in ("sigma_xx", "sigma_zz"):
                self._var(
                    f"{prefix}_{comp}", "f8", ("run", "bin"), "Pa", f"band-averaged {comp}, {which}"
                ).coordinates = "profile_h"
        self._var("sample_stress", "f8", ("sample", "component"), "J/m", "packing-sample Sigma^c")
        self._var("sample_x", "f8", ("sample",), "m", "packing-sample grain centre, horizontal")
        self._var("sample_h", "f8", ("sample",), "m", "packing-sample grain centre, height")
        self._var("sample_seed", INT, ("sample",), "1", "seed of the packing the sample grain is in")
        self.response = response_layout is not None
        if self.response:
            self._response_variables(response_layout)
        nc.setncatts(attrs)
        self.n_runs = self.n_samples = self.n_bins = 0
        self.failed = []
        self.provenance = {}
        self.machines = {}  # the machine each run ran on (JSON) → its seeds: runs compare bit for bit only within one

    def _response_variables(self, lay):
        sizes = {"slab": len(lay["slab_h"]), "band": len(lay["band_h"]), "xbin": len(lay["edges"]) - 1}
        sizes.update(state=len(STATES), fbin=len(lay["force_edges"]) - 1)
        for dim, size in sizes.items():
            self.nc.createDimension(dim, size)
        edges = np.asarray(lay["edges"], float)
        self._var("slab_h", "f8", ("slab",), "m", "slab centre height")[:] = lay["slab_h"]
        self._var("slab_thickness", "f8", (), "m", "slab thickness t")[:] = lay["thickness"]
        for name, (units, long_name) in SLAB_VARIABLES.items():
            self._var(name, "f8", ("run", "slab"), units, long_name).coordinates = "slab_h"
        self._var("band_h", "f8", ("band",), "m", "profile band centre height")[:] = lay["band_h"]
        self._var("band_half_height", "f8", (), "m", "a profile band is band_h +- this")[:] = lay["half_height"]
        self._var("xbin_x", "f8", ("xbin",), "m", "centre of the |x| bin")[:] = 0.5 * (edges[:-1] + edges[1:])
        self._var("xbin_width", "f8", (), "m", "width of the |x| bins")[:] = (
            edges[1] - edges[0] if len(edges) > 1 else NAN
        )
        for name, (units, long_name) in BAND_VARIABLES.items():
            dims = ("run", "band", "xbin", "component")
            self._var(name, "f8", dims, units, long_name).coordinates = "band_h xbin_x"
        self._var("band_count", "f8", ("run", "band", "xbin"), "1", "grains of the bin at the end (both sides)")
        self._var("state", str, ("state",), "", "recorded state of the packing")[:] = np.array(STATES, dtype=object)
        for key, value in lay["region"].items():
            self._var(f"region_{key}", "f8", (), "m", f"structure region under the footing: {key}")[:] = value
        for name, (units, long_name) in REGION_VARIABLES.items():
            self._var(f"region_{name}", "f8", ("run", "state"), units, long_name)
        f_edges = np.asarray(lay["force_edges"], float)
        centres = 0.5 * (f_edges[:-1] + f_edges[1:])
        self._var("fbin_f", "f8", ("fbin",), "1", "centre of the f/<f> bin")[:] = centres
        self._var(
            "region_force_pdf",
            "f8",
            ("run", "state", "fbin"),
            "1",
            "density of f/<f> of the region's grain-grain contacts",
        ).coordinates = "fbin_f"

    def _add_response(self, i, resp):
        """One run's response entry (physics/response.run_response; null → NaN)."""
        nc = self.nc
        for name, key in (
            ("slab_total_force", "total_force"),
            ("slab_force", "force"),
            ("slab_load_fraction", "load_fraction"),
        ):
            nc[name][i] = np.array(resp["slab"][key], dtype=float)
        band = resp["band"]
        for name, key in (("band_stress", "stress"), ("band_delta_stress", "delta_stress")):
            nc[name][i] = np.array(band[key], dtype=float)
        nc["band_count"][i] = np.array(band["count"], dtype=float)
        for j, state in enumerate(STATES):
            entry = resp["structure"].get(state)
            if entry is None:
                continue
            for name in REGION_VARIABLES:
                nc[f"region_{name}"][i, j] = _value(lambda e, key=name: e[key], entry)
            nc["region_force_pdf"][i, j] = np.array(entry["force_pdf"], dtype=float)

    def _var(self, name, dtype, dims, units, long_name):
        fill = {"f8": NAN}.get(dtype) if isinstance(dtype, str) else None
        var = self.nc.createVariable(name, dtype, dims, fill_value=fill, chunksizes=self._chunks(dims))
        set_units(var, units, long_name)
        return var

    def _chunks(self, dims):
        """Explicit chunks along the unlimited dimensions (CHUNKS): netCDF's default of one record per
        chunk gives one HDF5 chunk (and its index entry, kept in memory) per run and band, so memory
        grew with the number of runs. Fixed dimensions take their full length."""
        if not any(self.nc.dimensions[d].isunlimited() for d in dims):
            return None
        return [CHUNKS[d] if self.nc.dimensions[d].isunlimited() else len(self.nc.dimensions[d]) for d in dims]

    def add(self, extract):
        nc, i = self.nc, self.n_runs
        nc["run"][i] = nc["seed"][i] = int32(extract["seed"], "seed")
        nc["status"][i] = extract["status"]
        nc["cause"][i] = extract.get("cause", "")
        ok = extract["status"] == "ok"
        nc["converged"][i] = int(ok)
        for name, (_, _, read) in RUN_VARIABLES.items():
            nc[name][i] = _value(read, extract)
        for key in ("yade_version", "config_hash"):
            self.provenance.setdefault(key, extract["meta"].get(key))
        machine = extract["meta"].get("machine")
        if machine is not None:
            self.machines.setdefault(json.dumps(machine, sort_keys=True), []).append(int(extract["seed"]))
        if ok:
            self._add_measurements(i, extract)
        else:
            self.failed.append({"seed": extract["seed"], "cause": extract.get("cause", "")})
            for name in ("extensive_stress", "cell_stress"):
                nc[name][i] = np.full((len(self.point_names), 4), NAN)
            nc["cell_area"][i] = np.full(len(self.point_names), NAN)
        self.n_runs += 1

    def _add_measurements(self, i, extract):
        nc = self.nc
        for name in FIT_VARIABLES:
            nc[name][i] = _value(lambda e, key=name: e["fit"][key], extract)
        for j, pname in enumerate(self.point_names):
            p = extract["points"][pname]
            nc["extensive_stress"][i, j] = np.ravel(p["extensive_stress"])
            nc["cell_stress"][i, j] = np.ravel(p["cell_stress"])
            nc["cell_area"][i, j] = p["cell_area"]
            nc["cell_grain"][i, j] = int32(p["grain"], "cell_grain")
        for prefix in PROFILES:
            prof = extract.get(prefix)
            if prof is None:
                continue
            k = len(prof["h"])
            if k > self.n_bins:
                nc["profile_h"][self.n_bins : k] = prof["h"][self.n_bins : k]
                self.n_bins = k
            for name in ("sigma_xx", "sigma_zz"):  # null (a band without grains) -> NaN
                nc[f"{prefix}_{name}"][i, :k] = np.array(prof[name], dtype=float)
        if self.response and "response" in extract:
            self._add_response(i, extract["response"])
        sample = extract.get("sample")
        if sample and sample["x"]:
            m, s = len(sample["x"]), self.n_samples
            nc["sample_stress"][s : s + m] = np.reshape(sample["extensive_stress"], (m, 4))
            nc["sample_x"][s : s + m] = sample["x"]
            nc["sample_h"][s : s + m] = sample["h"]
            nc["sample_seed"][s : s + m] = int32(np.full(m, extract["seed"]), "sample_seed")
            self.n_samples += m

    def close(self):
        self.nc.setncatts(
            {
                "n_runs": self.n_runs,
                "n_failed": len(self.failed),
                "failed_seeds": json.dumps([f["seed"] for f in self.failed]),
                "machines": json.dumps([{"machine": json.loads(m), "seeds": s} for m, s in self.machines.items()]),
                **{k: v or "unknown" for k, v in self.provenance.items()},
            }
        )
        self.nc.close()


def read_extract(path):
    try:
        with open(path) as f:
            extract = json.load(f)
        for key in ("seed", "status", "meta"):
            extract[key]
    except (OSError, ValueError, KeyError) as err:
        raise ValueError(f"{path}: corrupt extract ({type(err).__name__}: {err})") from err
    return extract


def refuse_mixed_config_hashes(config_hashes, shown=10):
    """Raise ValueError naming the files if the extracts come from more than one scene config.

    `config_hashes`: extract path → the `config_hash` of its run (None for a run without one, e.g. a
    failed run). An ensemble is the runs of one scene config: run files of another config with the
    same study and scene name (copied in, or left by another config) must not be pooled silently.
    """
    groups = {}
    for path, config_hash in config_hashes.items():
        if config_hash is not None:
            groups.setdefault(config_hash, []).append(str(path))
    if len(groups) < 2:
        return
    lines = []
    for config_hash, paths in sorted(groups.items(), key=lambda item: len(item[1])):
        more = f" and {len(paths) - shown} more" if len(paths) > shown else ""
        lines.append(f"  config_hash {config_hash}: {len(paths)} run(s): {' '.join(paths[:shown])}{more}")
    raise ValueError(
        f"the runs of this scene come from {len(groups)} different scene configs (config_hash in the "
        "run files, via their extracts):\n" + "\n".join(lines) + "\n"
        "An ensemble pools the runs of one scene config. Move away (or delete) the run files "
        "(runs/<seed>.npz beside extract/) of the config that is not this one, or give the other config "
        "its own `study:`; then run again. No run file or extract was deleted."
    )


FORMAT = "ensemble-3"
PACKAGES = ("snakemake", "numpy", "scipy", "xarray", "netCDF4", "shapely")


def write_failed_runs(failed, path):
    """The failed runs (seed, cause) as the scene's failed_runs.tsv."""
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=["seed", "cause"], delimiter="\t")
        writer.writeheader()
        writer.writerows(failed)


def gather(extract_paths, out_path, points, attrs, response_layout=None):
    """Write `out_path` from the extracts, one at a time; returns the failed runs. Refuses extracts
    of runs made with different scene configs (refuse_mixed_config_hashes). Written atomically: a
    refused or interrupted gather leaves no `out_path`."""
    with atomic_path(out_path) as tmp:
        writer = EnsembleWriter(tmp, points, attrs, response_layout)
        config_hashes = {}
        try:
            for path in extract_paths:
                extract = read_extract(path)
                config_hashes[path] = extract["meta"].get("config_hash")
                writer.add(extract)
        finally:
            writer.close()
        refuse_mixed_config_hashes(config_hashes)
    return writer.failed


CONVENTIONS = "CF-1.8"  # workflow/DATASET.md, "Conventions"
REFERENCE = "Tejada, I. G.: Boussinesq-like problems in discrete media (the study reproduced here, docs/science.md)"


def launching_command(pid=None):
    """The command line of the Snakemake process this one runs under (the nearest ancestor whose
    command names snakemake: the workflow's own invocation, or on a cluster node the job's), else
    this process's own; from /proc, so "unknown" where it cannot be read."""
    pid = os.getpid() if pid is None else pid
    try:
        while pid > 1:
            argv = Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace").split("\0")
            argv = [a for a in argv if a]
            at = next((k for k, a in enumerate(argv) if Path(a).name == "snakemake" or a == "snakemake"), None)
            if at is not None:
                return shlex.join(["snakemake", *argv[at + 1 :]])
            # /proc/<pid>/stat: "pid (comm) state ppid ...", comm may hold spaces and parentheses
            pid = int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])
    except (OSError, ValueError, IndexError):
        pass
    return shlex.join(sys.argv) if sys.argv and sys.argv[0] else "unknown"


def history(created, rule=None, command=None):
    """CF's `history` (section 2.6.2): one line, the time, the command and the workflow's version
    and commit. The one attribute, with `created`, that differs between two runs of the same
    config and seeds (workflow/DATASET.md, "Conventions")."""
    where = f"rule {rule}, " if rule else ""
    command = launching_command() if command is None else command
    return f"{created}: {command} ({where}granular workflow {__version__}, commit {source_commit()})"


def scene_attrs(fmt, study, scene, case, simulation, measurement, rule=None):
    """The global attributes every per-scene dataset carries (ensemble.nc, grains.nc): what it is,
    which study, scene and configs made it, with which software, when and by which command (rule:
    the Snakemake rule that writes it, for `history`), and the constants it needs (V^c, ρ_s, g, L,
    D; Case 2 the footing's width and load)."""
    created = datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")
    attrs = {
        "Conventions": CONVENTIONS,
        "title": f"{scene} of study {study}: Case {case} DEM packings ({fmt})",
        "source": f"YADE discrete-element simulations run by the granular stress-statistics workflow {__version__}",
        "references": REFERENCE,
        "format": fmt,
        "study": study,
        "scene": scene,
        "case": case,
        "packages": json.dumps({name: version(name) for name in PACKAGES}),
        "workflow_version": __version__,
        "workflow_commit": source_commit(),
        "created": created,
        "history": history(created, rule),
        "control_volume": measurement["control_volume"],
        "density": simulation["density"],
        "gravity": simulation["gravity"],
        "box_width": simulation["box_width"],
        "mean_diameter": simulation["mean_diameter"],
        "simulation_config": json.dumps(simulation, sort_keys=True),
        "measurement_config": json.dumps(measurement, sort_keys=True),
    }
    model = Scene.from_config(scene, case, simulation, measurement)
    attrs[SCENE_ATTRIBUTE] = model.to_json()
    return attrs
