"""The generated reference documentation: the committed scene reference is fresh and names
every built-in component with every parameter, its unit, default and bounds."""

from pathlib import Path

from shockmix.reference import KINDS, fields_table, scene_reference
from shockmix.registry import builtin_registry

COMMITTED = Path(__file__).resolve().parents[1] / "docs" / "reference" / "scene.md"


def test_committed_scene_reference_is_fresh():
    """Regenerate with: python -c "from shockmix.reference import *; from shockmix.registry import builtin_registry;
    open('docs/reference/scene.md', 'w').write(scene_reference(builtin_registry()))" """
    assert COMMITTED.read_text() == scene_reference(builtin_registry())


def test_every_component_and_parameter_is_documented():
    registry = builtin_registry()
    text = scene_reference(registry)
    for kind, title, _ in KINDS:
        assert f"## {title}" in text
        for tag, spec in registry[kind].items():
            section = text.split(f"### `{tag}`\n", 1)[1].split("\n### ", 1)[0]
            for key, field in spec.config_model.model_fields.items():
                assert f"| `{field.alias or key}` |" in section, (tag, key)


def test_table_rows_carry_unit_default_and_bounds():
    rows = fields_table(
        {"properties": {"p_inf": {"type": "number", "minimum": 0.0, "description": "stiffening pressure [Pa]", "default": 6e8},
                        "gamma": {"type": "number", "exclusiveMinimum": 1.0, "description": "ratio [-]"}},
         "required": ["gamma"]}
    )
    assert rows[2] == "| `p_inf` | number | Pa | 600000000.0 | >= 0 | stiffening pressure [Pa] |"
    assert rows[3] == "| `gamma` | number | - | required | > 1 | ratio [-] |"
