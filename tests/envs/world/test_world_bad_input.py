"""Bad input gets a typed error naming the field; nothing is advanced or corrupted."""

from __future__ import annotations

import numpy as np
import pytest

from formation_gym.envs.world import World, WorldSpec, parse_effects, world_spec_from_mapping
from formation_gym.errors import ConfigError, NonFiniteInputError, WorldSpecError


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_rotor_command_is_rejected_before_stepping(bad):
    with World() as world:
        before = world.reset(np.array([[0.0, 0.0, 1.0]]), hover=True)
        command = np.full((1, 4), world.vehicle.hover_rotor_speed)
        command[0, 2] = bad
        with pytest.raises(NonFiniteInputError, match="rotor_speed_commands"):
            world.step(command)
        assert world.time == 0.0
        assert np.array_equal(world.states.packed, before.packed)


def test_wrong_shape_and_bad_constructor_arguments():
    with World(num_vehicles=2) as world:
        with pytest.raises(ConfigError, match="shape"):
            world.step(np.zeros((1, 4)))
        with pytest.raises(ConfigError, match="positions"):
            world.reset(np.zeros((3, 3)))
    for kwargs, field in [({"num_vehicles": 0}, "num_vehicles"), ({"substeps": 1.5}, "substeps"), ({"dt": -1.0}, "dt"), ({"backend": "mujoco"}, "backend")]:
        with pytest.raises(ConfigError) as error:
            World(**kwargs)
        assert error.value.field == field


def test_unknown_effect_name():
    with pytest.raises(WorldSpecError, match="unknown effect"):
        parse_effects(["body_drag", "magnetism"])
    with pytest.raises(WorldSpecError):
        WorldSpec(effects=["warp"])


@pytest.mark.parametrize(
    ("document", "field"),
    [
        ({"obstacles": [{"type": "pyramid"}]}, "obstacles[0].type"),
        ({"obstacles": [{"type": "sphere", "center": [0, 0, 1], "radius": -1}]}, "obstacles[0].radius"),
        ({"obstacles": [{"type": "box", "lower": [0, 0, 0], "upper": [1, 1]}]}, "obstacles[0].upper"),
        ({"obstacles": [{"type": "box", "lower": [0, 0, 0], "upper": [-1, 1, 1]}]}, "obstacles[0].upper"),
        ({"gravity": 3}, "gravity"),
        ({"wind": {"mean": [1, 0, "x"]}}, "wind.mean"),
        ({"wind": {"gust": 1}}, "wind.gust"),
        ({"ground": "yes"}, "ground"),
        ([1, 2], "world"),
    ],
)
def test_malformed_world_documents_name_the_field(document, field):
    with pytest.raises(WorldSpecError) as error:
        world_spec_from_mapping(document)
    assert error.value.field == field


def test_valid_world_document_round_trips():
    spec = world_spec_from_mapping(
        {
            "obstacles": [
                {"type": "box", "lower": [2, 5, 0], "upper": [3, 6, 4]},
                {"type": "cylinder", "center": [1, 1], "radius": 0.3, "z_min": 0, "z_max": 3},
            ],
            "effects": ["all"],
            "wind": {"mean": [1, 0, 0], "turbulence_intensity": [0.5, 0.5, 0.2]},
        }
    )
    assert len(spec.obstacles) == 2 and len(spec.effects) == 5
    assert spec.wind.mean == (1.0, 0.0, 0.0)


def test_a_wind_mapping_becomes_a_wind_spec_and_an_unknown_key_is_named():
    from formation_gym.envs.world.spec import wind_spec_from_mapping
    from formation_gym.errors import WorldSpecError

    spec = wind_spec_from_mapping({"mean": [3, 0, 0], "turbulence_intensity": [0.5, 0.5, 0.2]})
    assert spec.mean == (3.0, 0.0, 0.0) and spec.turbulence_intensity == (0.5, 0.5, 0.2)
    with pytest.raises(WorldSpecError, match="wind.gust"):
        wind_spec_from_mapping({"gust": 1.0})
    with pytest.raises(WorldSpecError, match="must be a mapping"):
        wind_spec_from_mapping([1.0, 2.0])
