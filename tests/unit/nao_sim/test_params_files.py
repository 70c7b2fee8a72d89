"""The shipped ROS params files of nao_sim list exactly the parameters the nodes declare."""

from __future__ import annotations

import pytest

from nao_common.dataclass_params import flatten_parameters as flatten
from nao_common.dataclass_params import to_flat
from nao_sim.params import SimParams


def test_shipped_params_files_match_the_dataclasses():
    from importlib.resources import files

    import yaml

    from nao_sim.posture import PostureParams

    config = files("nao_sim").joinpath("config")
    sim = yaml.safe_load(config.joinpath("sim.yaml").read_text())["sim"]["ros__parameters"]
    assert flatten(sim) == to_flat(SimParams())
    stand = yaml.safe_load(config.joinpath("stand_controller.yaml").read_text())
    stand = flatten(stand["stand_controller"]["ros__parameters"])
    assert stand == to_flat(PostureParams()) | {"control_period": 0.01}


@pytest.mark.parametrize("fields, reason", [
    ({"mode": "slow"}, "mode must be one of"),
    ({"timestep": 0.0}, "timestep must be a positive number"),
    ({"timestep": float("nan")}, "timestep must be a positive number"),
    ({"control_period": float("nan")}, "control_period must be a positive multiple"),
    ({"control_period": 0.003}, "control_period must be a positive multiple"),
    ({"seed": -1}, "seed must be an integer >= 0"),
])
def test_bad_sim_params_are_refused_by_name(fields, reason):
    with pytest.raises(ValueError, match=reason):
        SimParams(**fields).validate()
