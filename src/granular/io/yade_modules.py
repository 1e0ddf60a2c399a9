"""Modules of the YADE scene (yade/*.py) that need no YADE (numpy and the standard library only),
loaded from their folder, so that the workflow uses the scene's own definitions instead of copies:
its time step (disks.time_step, checked by the stability matrix), its config hash
(runfile.config_hash, which a failed run's file records like a finished one's) and what the
footing's keys mean (scene_config.target_force, until_force: granular.scene's Footing)."""

import importlib.util
import sys
from pathlib import Path

YADE_DIR = Path(__file__).resolve().parents[3] / "yade"


def scene_module(name):
    """yade/<name>.py as a module, under its own name (its siblings import it by that name)."""
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, YADE_DIR / f"{name}.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        sys.path.append(str(YADE_DIR))  # its own sibling imports (disks imports drop_and_roll)
        try:
            spec.loader.exec_module(module)
        finally:
            sys.path.remove(str(YADE_DIR))
    return sys.modules[name]
