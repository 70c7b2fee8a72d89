"""The shipped ROS params files of nao_sim list exactly the parameters the nodes declare."""

from __future__ import annotations

import pytest

from nao_common.dataclass_params import flatten_parameters as flatten
from nao_common.dataclass_params import to_flat
from nao_sim.params import CameraParams, DepthParams, NoiseParams, SimParams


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
    ({"status_rate": float("nan")}, "status_rate must be a finite number >= 0"),
    ({"lockstep_resend": -1.0}, "lockstep_resend must be"),
    ({"start_delay": float("nan")}, "start_delay must be"),
    ({"fall_tilt": float("nan")}, r"fall_tilt must be in \(0, 180\]"),
    ({"wait_for_subscribers": -1}, "wait_for_subscribers must be an integer >= 0"),
    ({"noise": NoiseParams(gyro_std=(float("nan"), 0.0, 0.0))}, "noise.gyro_std must be"),
    ({"noise": NoiseParams(accel_std=(0.1, 0.1))}, "noise.accel_std must be 3 values"),
    ({"noise": NoiseParams(fsr_std=-0.1)}, "noise.fsr_std must be"),
    ({"depth": DepthParams(fov_y=0.0)}, r"depth.fov_y must be in \(0, 180\)"),
    ({"depth": DepthParams(width=-5)}, "depth.width must be an integer >= 1"),
    ({"depth": DepthParams(min_range=2.0, max_range=1.0)}, "depth.max_range must be"),
    ({"depth": DepthParams(rate=-1.0)}, "depth.rate must be"),
    ({"camera": CameraParams(height=0)}, "camera.height must be an integer >= 1"),
])
def test_bad_sim_params_are_refused_by_name(fields, reason):
    with pytest.raises(ValueError, match=reason):
        SimParams(**fields).validate()


@pytest.mark.parametrize("fields, reason", [
    ({"duration": float("nan")}, "duration must be a finite number"),
    ({"duration": -1.0}, "duration must be a finite number"),
    ({"stiffness": 1.5}, r"stiffness must be in \[0, 1\]"),
    ({"stiffness": float("nan")}, r"stiffness must be in \[0, 1\]"),
])
def test_bad_posture_params_are_refused_by_name(fields, reason):
    from nao_sim.posture import PostureInterpolator, PostureParams

    with pytest.raises(ValueError, match=reason):
        PostureInterpolator(PostureParams(**fields))
