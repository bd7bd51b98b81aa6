"""A scenario TOML as the controller reads it: include = ... followed, then overridden key by key
(section by section), as README.md, Configuration, describes."""
import os
import tomllib


def scenario(path):
    """The scenario's [can] and [loop] numbers, following include = ..."""
    with open(path, "rb") as f:
        t = tomllib.load(f)
    base = {}
    if "include" in t:
        base = scenario(os.path.join(os.path.dirname(path), t["include"]))
    for k, v in t.items():
        if isinstance(v, dict) and isinstance(base.get(k), dict):
            base[k].update(v)
        else:
            base[k] = v
    return base
