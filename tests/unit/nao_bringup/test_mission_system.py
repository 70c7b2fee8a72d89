"""The mission's system: the simulator's parameters are read, and bad ones refused, before the
run folder is made."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
import yaml

from nao_bringup.mission_file import MissionError, load_mission
from nao_bringup.orchestrator.mission import (
    mission_plans,
    mission_system,
    recorder_wait,
    run_mission,
)
from nao_bringup.system_file import load_system_file, parse_system


def sim_system(tmp_path: Path, parameters: list) -> Path:
    path = tmp_path / "system.yaml"
    path.write_text(yaml.safe_dump({"nodes": [
        {"name": "sim", "module": "nao_sim.sim_node", "parameters": parameters}]}))
    return path


def test_the_recorder_adds_one_to_the_simulators_wait(tmp_path):
    params = tmp_path / "sim.yaml"
    params.write_text("sim:\n  ros__parameters:\n    wait_for_subscribers: 2\n")
    spec = parse_system(yaml.safe_load(sim_system(tmp_path, [str(params)]).read_text()),
                        tmp_path)
    assert recorder_wait(spec) == 3
    system = mission_system(load_mission("stand"), tmp_path / "run", spec)
    sim = next(n for n in system.nodes if n.name == "sim")
    assert sim.parameters[-1] == {"world": "empty", "wait_for_subscribers": 3}
    assert any(n.name == "bag_recorder" for n in system.nodes)


@pytest.mark.parametrize(("parameters", "reason"), [
    ([{"wait_for_subscribers": "two"}], "must be an integer >= 0, got 'two'"),
    ([{"wait_for_subscribers": 1.5}], "must be an integer >= 0"),
    (["bad_yaml.yaml"], "parameters of sim: invalid YAML"),
    (["binary.yaml"], "not a UTF-8 text file"),
])
def test_bad_simulator_parameters_fail_before_the_run_folder(tmp_path, parameters, reason):
    (tmp_path / "bad_yaml.yaml").write_text("sim: [\n")
    (tmp_path / "binary.yaml").write_bytes(bytes(range(256)))
    mission = dataclasses.replace(load_mission("stand"),
                                  system=str(sim_system(tmp_path, parameters)))
    runs = tmp_path / "runs"
    with pytest.raises(MissionError, match=reason):
        run_mission(mission, runs)
    assert not runs.exists()


def test_a_goto_mission_in_another_world_than_its_systems_map_is_refused(tmp_path):
    office = load_mission("office")
    runs = tmp_path / "runs"
    with pytest.raises(MissionError, match="made for world 'office'.*not 'clutter'"):
        run_mission(dataclasses.replace(office, world="clutter"), runs)
    assert not runs.exists()
    plans, _ = mission_plans(office, load_system_file(office.system))  # its own world: fine
    assert plans == []  # (goto plans are made while it runs)
    # walks carry no map: any world will do (the default mission, in the office)
    default = dataclasses.replace(load_mission("default"), world="office")
    plans, _ = mission_plans(default, load_system_file(default.system))
    assert len(plans) == 1


def test_an_unknown_world_is_refused_before_the_run_folder(tmp_path):
    mission = dataclasses.replace(load_mission("stand"), world="ofice")
    runs = tmp_path / "runs"
    with pytest.raises(MissionError, match="world: unknown world 'ofice'.*office"):
        run_mission(mission, runs)
    assert not runs.exists()
