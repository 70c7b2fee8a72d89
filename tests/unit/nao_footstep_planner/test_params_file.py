"""The shipped ROS params file of the planner node lists exactly the parameters it declares,
with the dataclasses' defaults."""

from __future__ import annotations

from importlib.resources import files

import yaml

from nao_common.dataclass_params import flatten_parameters, to_flat
from nao_footstep_planner.params import PlannerParams
from nao_footstep_planner.planner_node import NODE_DEFAULTS


def test_shipped_params_file_matches_the_dataclasses():
    text = files("nao_footstep_planner").joinpath("config", "footstep_planner.yaml").read_text()
    shipped = flatten_parameters(yaml.safe_load(text)["footstep_planner"]["ros__parameters"])
    defaults = {k: v for k, v in to_flat(PlannerParams()).items() if not k.startswith("local.")}
    assert shipped == defaults | NODE_DEFAULTS
