"""Built-in scenes: every ``*.yaml`` file of this package, named by its stem.

Sources of the set-ups are in each file's ``description``.
"""

from __future__ import annotations

from importlib import resources

from shockmix.plugin import SceneSpec, hookimpl, read_yaml

SHOCKMIX_API = "1"


def _loader(name: str):
    def load() -> dict:
        return read_yaml(resources.files(__name__).joinpath(f"{name}.yaml").read_text())

    return load


@hookimpl
def shockmix_scenes():
    for entry in sorted(resources.files(__name__).iterdir(), key=lambda p: p.name):
        if entry.name.endswith(".yaml"):
            name = entry.name[: -len(".yaml")]
            yield SceneSpec(name, _loader(name), read_yaml(entry.read_text()).get("description", ""))
