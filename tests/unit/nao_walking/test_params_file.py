"""The shipped ROS params file of the walking node lists exactly the parameters it declares,
with the dataclasses' defaults (it lacked the footprint frame and the covariances)."""

from __future__ import annotations

from importlib.resources import files

import yaml

from nao_common.dataclass_params import flatten_parameters, to_flat
from nao_walking.params import WalkParams
from nao_walking.walking_node import NODE_DEFAULTS


def test_shipped_params_file_matches_the_dataclasses():
    text = files("nao_walking").joinpath("config", "walking.yaml").read_text()
    shipped = flatten_parameters(yaml.safe_load(text)["walking"]["ros__parameters"])
    assert shipped == to_flat(WalkParams()) | NODE_DEFAULTS
