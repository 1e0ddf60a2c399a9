"""The box floor: `floor.kind` "flat" (the plane wall at h = 0 alone) or "rough" (a seeded row of
fixed disks resting on that wall, which break the flat wall's template for a triangular crystal).

The rough row, left to right from the left wall: each disk's diameter is uniform in
[min_diameter, max_diameter]·D, the gap before it uniform in [0, max_gap]·D, and its centre is lifted
by a height uniform in [0, max_lift]·D above touching the wall (centre h = r + lift); the row ends with
the last disk that fits before the right wall. The disks are boundary, not grains: fixed, never
moved, with the walls' material, and their contact forces count in the floor's reaction
(FORMAT.md, meta `floor`). The start packing is lifted by `start_lift`·D so that it begins above
the row. Numpy only; the bodies are made in stages.build."""

import numpy as np

KINDS = ("flat", "rough")
STREAM = 0x464C4F4F  # "FLOO": the floor's own random stream of the seed, apart from the grains'


def spec(cfg):
    """The floor block with its kind ("flat" when the scene has none: today's box)."""
    return cfg.get("floor") or {"kind": "flat"}


def is_rough(cfg):
    return spec(cfg)["kind"] == "rough"


def rough_row(cfg, seed):
    """(x, h, r) of the rough floor's disks (m), deterministic in (floor block, D, L, seed)."""
    f, D, half = spec(cfg), cfg["mean_diameter"], cfg["box_width"] / 2
    rng = np.random.default_rng([seed, STREAM])
    xs, hs, rs = [], [], []
    edge = -half
    while True:
        r = 0.5 * D * (f["min_diameter"] + (f["max_diameter"] - f["min_diameter"]) * rng.random())
        gap = f["max_gap"] * D * rng.random()
        lift = f["max_lift"] * D * rng.random()
        if edge + gap + 2 * r > half:
            break
        xs.append(edge + gap + r)
        hs.append(r + lift)
        rs.append(r)
        edge += gap + 2 * r
    return np.array(xs), np.array(hs), np.array(rs)


def start_lift(cfg):
    """How far the start packing is raised above the flat floor (m): 0 for "flat"."""
    return spec(cfg)["start_lift"] * cfg["mean_diameter"] if is_rough(cfg) else 0.0


def problems(block, diameter_spread, key="floor"):
    """Messages naming each key of a floor block (with its defaults) that cannot make a floor for
    grains of that spread (the smallest grain is (1 − ΔD/D)·D across)."""
    if not block or block.get("kind", "flat") == "flat":
        return []
    out = []
    if block["max_gap"] >= 1 - diameter_spread:
        out.append(
            f"{key}.max_gap: {block['max_gap']} D lets the smallest grain ({1 - diameter_spread:g} D) fall between the disks"
        )
    if block["max_diameter"] < block["min_diameter"]:
        out.append(f"{key}.max_diameter: {block['max_diameter']} is below min_diameter {block['min_diameter']}")
    top = block["max_diameter"] + block["max_lift"]
    if block["start_lift"] < top:
        out.append(
            f"{key}.start_lift: {block['start_lift']} D starts the packing inside the floor row, whose "
            f"disks reach max_diameter + max_lift = {top:g} D"
        )
    return out


def meta_entry(cfg, floor_grains):
    """The run file's meta `floor` (FORMAT.md) on a rough floor, {"kind", "id", "x", "h", "r"} of its
    fixed disks; nothing on the flat one, whose run files stay as they were."""
    return {"floor": {"kind": "rough", **floor_grains}} if is_rough(cfg) else {}
