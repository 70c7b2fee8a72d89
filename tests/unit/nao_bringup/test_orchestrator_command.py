"""Command lines, environments and respawn back-off of the orchestrator (no processes)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest
import yaml

from nao_bringup.orchestrator.command import (
    CommandError,
    build_argv,
    build_env,
    params_file_text,
    resolve_executable,
)
from nao_bringup.orchestrator.respawn import Backoff
from nao_bringup.system_file import parse_system


def system(text: str, base_dir: Path = Path("/")):
    return parse_system(yaml.safe_load(text), base_dir=base_dir)


def test_module_node_gets_ros_args_in_launch_order(tmp_path):
    params = tmp_path / "p.yaml"
    params.write_text("/**:\n  ros__parameters: {rate: 1.0}\n")
    spec = system(f"""
use_sim_time: true
nodes:
  - name: talker
    module: nao_bringup.demo.talker_node
    namespace: /robot
    arguments: [--verbose]
    parameters: [{params}, {{rate: 4.0, nested: {{gain: 2}}}}]
    remappings: {{chatter: /talk}}
""")
    argv = build_argv(spec.nodes[0], spec, tmp_path / "params")
    inline = tmp_path / "params" / "talker_1.yaml"
    assert argv == [sys.executable, "-m", "nao_bringup.demo.talker_node", "--verbose",
                    "--ros-args", "-r", "__node:=talker", "-r", "__ns:=/robot",
                    "--params-file", str(params), "--params-file", str(inline),
                    "-r", "chatter:=/talk", "-p", "use_sim_time:=true"]
    assert yaml.safe_load(inline.read_text()) == {
        "/**": {"ros__parameters": {"rate": 4.0, "nested": {"gain": 2}}}}


def test_use_sim_time_node_value_wins_and_absent_means_not_passed(tmp_path):
    spec = system("""
use_sim_time: true
nodes:
  - {name: a, cmd: [prog], use_sim_time: false}
""")
    assert build_argv(spec.nodes[0], spec, tmp_path)[-2:] == ["-p", "use_sim_time:=false"]
    spec = system("nodes: [{name: a, cmd: [prog]}]")
    assert "use_sim_time" not in " ".join(build_argv(spec.nodes[0], spec, tmp_path))


def test_dry_paths_do_not_write(tmp_path):
    spec = system("nodes: [{name: a, cmd: [prog], parameters: [{x: 1}]}]")
    argv = build_argv(spec.nodes[0], spec, tmp_path / "params", write=False)
    assert str(tmp_path / "params" / "a_0.yaml") in argv
    assert not (tmp_path / "params").exists()


def test_cmd_without_ros_args_is_verbatim(tmp_path):
    spec = system("nodes: [{name: a, cmd: [sh, -c, 'echo hi'], arguments: [x], "
                  "ros_args: false, parameters: [{p: 1}]}]")
    assert build_argv(spec.nodes[0], spec, tmp_path) == ["sh", "-c", "echo hi", "x"]


def test_environment_layers(tmp_path):
    spec = system("""
env: {ROS_DOMAIN_ID: 12, DROP_ME: null, SHARED: system}
nodes:
  - {name: a, cmd: [prog], env: {SHARED: node, EXTRA: '1'}}
""")
    base = {"PATH": "/bin", "DROP_ME": "x", "ROS_DOMAIN_ID": "3"}
    env = build_env(spec, tmp_path, spec.nodes[0], base=base)
    assert env["ROS_DOMAIN_ID"] == "12" and "DROP_ME" not in env
    assert env["SHARED"] == "node" and env["EXTRA"] == "1" and env["PATH"] == "/bin"
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert env["ROS_LOG_DIR"] == str(tmp_path) and env["PYTHONUNBUFFERED"] == "1"
    assert build_env(spec, tmp_path, base=base)["SHARED"] == "system"
    # A range the user chose is kept.
    chosen = build_env(spec, tmp_path, base={"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"})
    assert chosen["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"


def test_executable_from_ament_prefix_lib_dir(tmp_path, monkeypatch):
    exe = tmp_path / "lib" / "my_pkg" / "my_node"
    exe.parent.mkdir(parents=True)
    exe.write_text("#!/bin/sh\n")
    exe.chmod(0o755)
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path))
    assert resolve_executable("my_pkg", "my_node") == [str(exe)]


def test_executable_from_console_scripts_entry_point():
    argv = resolve_executable("nao_bringup", "nao")  # the nao CLI's own entry point
    if len(argv) == 1:
        assert Path(argv[0]).name == "nao" and os.access(argv[0], os.X_OK)
    else:
        assert argv[:2] == [sys.executable, "-c"] and "nao_bringup.cli.main" in argv[2]


def test_unknown_executable_is_a_clear_error():
    with pytest.raises(CommandError, match="executable 'nope' not found in package 'nao_bringup'"):
        resolve_executable("nao_bringup", "nope")


def test_a_module_that_does_not_exist_is_refused_with_a_hint(tmp_path):
    spec = system("""
nodes:
  - {name: talker, module: nao_bringup.demo.talker_nod}
  - {name: other, module: no_such_package.node}
  - {name: elsewhere, module: only_on_its_path.node, env: {PYTHONPATH: /opt/elsewhere}}
""")
    with pytest.raises(CommandError, match="no module named 'nao_bringup.demo.talker_nod' "
                                           r"\(did you mean 'nao_bringup.demo.talker_node'\?\)"):
        build_argv(spec.nodes[0], spec, tmp_path, write=False)
    with pytest.raises(CommandError, match="no module named 'no_such_package.node'$"):
        build_argv(spec.nodes[1], spec, tmp_path, write=False)
    # a node with its own PYTHONPATH may find modules this interpreter does not
    assert build_argv(spec.nodes[2], spec, tmp_path, write=False)[2] == "only_on_its_path.node"


def test_backoff_doubles_up_to_the_cap_and_resets_after_a_stable_run():
    backoff = Backoff(initial=0.5, maximum=3.0, stable_after=10.0)
    assert [backoff.next_delay(0.1) for _ in range(5)] == [0.5, 1.0, 2.0, 3.0, 3.0]
    assert backoff.next_delay(12.0) == 0.5
    assert backoff.next_delay(1.0) == 1.0


def test_zero_initial_delay_restarts_at_once_then_backs_off():
    """0 * 2 is 0: without a floor a node dying at once was restarted every poll, for ever."""
    backoff = Backoff(initial=0.0, maximum=1.0)
    assert [backoff.next_delay(0.0) for _ in range(6)] == [0.0, 0.1, 0.2, 0.4, 0.8, 1.0]
    assert backoff.next_delay(12.0) == 0.0  # after a stable run: at once again


def test_inline_lists_mixing_ints_and_floats_are_written_as_floats():
    """rcl refuses a params file with a mixed sequence (``[0.5, 1]``) at start-up."""
    text = params_file_text({"gains": [0.5, 1, 0.25], "ids": [1, 2], "names": ["a", 1],
                             "flags": [True, False], "nested": {"x": [1, 2.0]}})
    params = yaml.safe_load(text)["/**"]["ros__parameters"]
    assert params["gains"] == [0.5, 1.0, 0.25] and all(isinstance(v, float)
                                                        for v in params["gains"])
    assert params["ids"] == [1, 2] and all(isinstance(v, int) for v in params["ids"])
    assert params["names"] == ["a", 1] and params["flags"] == [True, False]
    assert params["nested"]["x"] == [1.0, 2.0] and isinstance(params["nested"]["x"][0], float)


def test_string_parameters_stay_strings_for_rcl(tmp_path):
    """rcl types a plain scalar itself: ``y``/``N`` became booleans and ``1e3``/``nan``
    doubles. The params file quotes strings, and rcl (not PyYAML) reads them back as such."""
    import rclpy
    from rclpy.node import Node
    from rclpy.signals import SignalHandlerOptions

    values = {"axis": "y", "answer": "N", "scale": "1e3", "missing": "nan", "name": "nao",
              "names": ["n", "on"], "gain": 1e-3, "count": 3, "on": True, "nested": {"s": "inf"}}
    path = tmp_path / "params.yaml"
    path.write_text(params_file_text(values))
    context = rclpy.Context()
    rclpy.init(args=["test", "--ros-args", "--params-file", str(path)], context=context,
               signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = Node("params_test", context=context,
                    automatically_declare_parameters_from_overrides=True)
        read = {name: node.get_parameter(name).value
                for name in ("axis", "answer", "scale", "missing", "name", "names", "gain",
                             "count", "on", "nested.s")}
        node.destroy_node()
    finally:
        rclpy.shutdown(context=context)
    assert read == {"axis": "y", "answer": "N", "scale": "1e3", "missing": "nan", "name": "nao",
                    "names": ["n", "on"], "gain": 1e-3, "count": 3, "on": True,
                    "nested.s": "inf"}


def test_system_files_read_exponent_floats_as_numbers():
    from nao_bringup.system_file import SystemFileLoader

    data = yaml.load("gains: [0.5, 1e-3]\ntol: 2E+5\nname: '1e3'\nword: e3", SystemFileLoader)
    assert data == {"gains": [0.5, 0.001], "tol": 200000.0, "name": "1e3", "word": "e3"}
    spec = parse_system(yaml.load(
        "nodes: [{name: a, cmd: [sleep, '1'], parameters: [{gains: [0.5, 1e-3]}]}]",
        SystemFileLoader), Path("."))
    assert spec.nodes[0].parameters == ({"gains": [0.5, 0.001]},)


@pytest.mark.parametrize(("ready", "kind"), [("{topic: 'bad name'}", "topic"),
                                             ("{service: '2d_map'}", "service")])
def test_an_invalid_readiness_name_fails_before_any_node_starts(tmp_path, ready, kind):
    from nao_bringup.orchestrator.system import OrchestratorError, System

    marker = tmp_path / "started"
    spec = parse_system(yaml.safe_load(
        f"nodes: [{{name: first, cmd: [touch, '{marker}']}}, "
        f"{{name: second, cmd: [sleep, '30'], ready: {ready}}}]"), tmp_path)
    system = System(spec, log_dir=tmp_path / "logs", stream=False)
    with pytest.raises(OrchestratorError, match=f"ready {kind} .* is not a valid ROS name: "
                                                r"\w.*[^:]$") as raised:  # the whole reason
        system.up()
    assert not marker.exists()
    assert "\n" not in str(raised.value)
