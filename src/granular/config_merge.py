"""The one merge of a config block with its changes: mappings merge key by key, any other value
(numbers, strings, lists such as a point's coordinates) replaces the block's, and `null` removes
the block's key. The configs' `from:` scenes expand through it (granular.config_files), and so do
the bench's plans (bench/plan.py), whose YADE scripts run under Debian's Python without this package:
so this module imports the standard library only, and bench/plan.py loads it from its file."""

import copy


class SceneBlockError(ValueError):
    """A scene names a block the library does not have, or is not a mapping where one is merged."""


def deep_merge(base, change, where):
    """base with change merged in (a new dict; neither is changed). `where` names change's place in
    its file (scenes.case2), for the error of a mapping merged onto a value that is not one."""
    out = copy.deepcopy(base)
    for key, value in change.items():
        if value is None:
            out.pop(key, None)
        elif isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value, f"{where}.{key}")
        elif isinstance(value, dict) and key in out:
            raise SceneBlockError(f"{where}.{key}: a mapping where the block has {out[key]!r}")
        else:
            out[key] = copy.deepcopy(value)
    return out
