"""The package's one door to the checkout it is installed from: every file the package reads from
outside src/granular is named here, found from this file's place in the checkout, and nowhere else
(tests/test_checkout.py checks that no other module finds a file from its own location).

- yade/: the YADE side's modules that need no YADE (numpy and the standard library only), loaded by
  yade_module so that the workflow uses the scene's own definitions instead of copies: its time step
  (disks.time_step, checked by the stability matrix) and its config hash (runfile.config_hash, which
  a failed run's file records like a finished one's) and what the footing's keys mean
  (scene_config.target_force, until_force: granular.scene's Footing);
- workflow/schemas/simulation.schema.yaml and analysis.schema.yaml: the footing's and the analysis'
  defaults (granular.scene.schema_defaults);
- config/shared/study_scenes.yaml and small_scenes.yaml: the study's scenes and the small configs'
  base, that a config's scenes start `from:` (granular.config_files).

So the package is editable-only: it works as installed by tools/install.sh (`pip install -e` of the
checkout) and nowhere else. A wheel is refused when it is built (tools/editable_only.py, the build
backend) and a copy of the package without its checkout when it is imported (NotInACheckout). Standard
library only: the lowest layer of the package (import-linter's contract in pyproject.toml)."""

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]  # src/granular/checkout.py -> the checkout
YADE_DIR = ROOT / "yade"
SCHEMAS = ROOT / "workflow" / "schemas"
SIMULATION_SCHEMA = SCHEMAS / "simulation.schema.yaml"
ANALYSIS_SCHEMA = SCHEMAS / "analysis.schema.yaml"
STUDY_SCENES = ROOT / "config" / "shared" / "study_scenes.yaml"
SMALL_SCENES = ROOT / "config" / "shared" / "small_scenes.yaml"
SHARED_SCENES = (STUDY_SCENES, SMALL_SCENES)
READ = (YADE_DIR, SIMULATION_SCHEMA, ANALYSIS_SCHEMA, *SHARED_SCENES)
EDITABLE_ONLY = (
    "the analysis package granular is editable-only: it reads yade/, workflow/schemas/ and config/shared/ "
    "from the checkout it is installed from; install it from a checkout with `pip install -e <checkout>` "
    "(tools/install.sh does)"
)


class NotInACheckout(ImportError):
    """The package was imported from somewhere that is not a checkout of the pipeline."""


def missing(read=READ):
    """The paths of `read` that are not there (none in a checkout)."""
    return [path for path in read if not path.exists()]


if missing():
    raise NotInACheckout(f"{EDITABLE_ONLY}; {ROOT} has no {', '.join(str(p.relative_to(ROOT)) for p in missing())}")


def yade_module(name):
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
