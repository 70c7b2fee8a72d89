from __future__ import annotations

import pytest

from nao_common.dataclass_params import from_flat, to_flat
from nao_sim.params import SimParams


def test_round_trip_with_dotted_names():
    flat = to_flat(SimParams())
    assert flat["depth.width"] == 160 and flat["noise.gyro_std"] == [0.0039, 0.0055, 0.0024]
    flat["depth.width"] = 80
    flat["noise.gyro_std"] = [0.0, 0.0, 0.0]
    flat["timestep"] = 1  # ints are accepted for floats
    params = from_flat(SimParams, flat)
    assert params.depth.width == 80 and params.noise.gyro_std == (0.0, 0.0, 0.0)
    assert params.timestep == 1.0 and isinstance(params.timestep, float)


@pytest.mark.parametrize("name, value", [("depth.width", "wide"), ("noise.gyro_std", [1.0]),
                                         ("timestep", True), ("mode", 3),
                                         ("timestep", float("nan")), ("fall_tilt", float("inf")),
                                         ("noise.gyro_std", [0.1, float("nan"), 0.1]),
                                         ("noise.gyro_std", ["1", "2", "3"]),
                                         ("noise.gyro_std", [True, False, True])])
def test_wrong_types_are_rejected(name, value):
    with pytest.raises(ValueError, match=name):
        from_flat(SimParams, {name: value})
