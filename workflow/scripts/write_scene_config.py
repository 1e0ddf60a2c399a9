"""Write a scene's simulation config as the JSON the YADE scene reads (rule `scene_config`)."""
import json

scene = dict(snakemake.params.simulation, name=snakemake.wildcards.scene)  # noqa: F821
with open(snakemake.output[0], "w") as f:  # noqa: F821
    json.dump(scene, f, indent=1, sort_keys=True)
