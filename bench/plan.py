"""A bench plan's configs (bench/footing_protocols.py, bench/protocol_study.py, bench/rest_chain.py):
overrides merged into the plan's base by the configs' own merge (src/granular/config_merge.py:
mappings merge key by key, other values replace, null removes the base's key), so that a plan and a
config's `from:` scene mean the same by the same change. That module imports the standard library
only and is loaded here from its file: the bench's YADE scripts run under Debian's Python (bench/yade:
yade/ and bench/ on the path), where the analysis package is not installed."""

import importlib.util
from pathlib import Path

CONFIG_MERGE = Path(__file__).resolve().parents[1] / "src" / "granular" / "config_merge.py"


def _config_merge():
    spec = importlib.util.spec_from_file_location("config_merge", CONFIG_MERGE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_deep_merge = _config_merge().deep_merge


def merged(base, overrides, where="plan"):
    """base with overrides merged in (new dicts); a mapping onto a value that is not one is refused."""
    return _deep_merge(base, overrides, where)
