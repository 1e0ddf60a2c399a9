"""A footing-protocol plan's configs (bench/footing_protocols.py, bench/protocol_study.py):
overrides merged into the plan's base, recursively (stdlib only: imported under YADE's Python too)."""

import copy


def merged(base, overrides):
    out = copy.deepcopy(base)
    for key, value in overrides.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merged(out[key], value)
        else:
            out[key] = value
    return out
