"""System-file parsing and validation (nao_bringup.system_file): no processes, no ROS."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from nao_bringup.system_file import (
    DEFAULT_READY_TIMEOUT,
    ReadySpec,
    SystemFileError,
    load_system_file,
    parse_system,
    resolve_package_uri,
    resolve_ros_name,
    resolve_system_path,
)


def parse(text: str, base_dir: Path = Path("/")):
    return parse_system(yaml.safe_load(text), base_dir=base_dir, source="sys.yaml")


def error_of(text: str, base_dir: Path = Path("/")) -> str:
    with pytest.raises(SystemFileError) as info:
        parse(text, base_dir)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith("sys.yaml: ")
    return message


def test_shipped_demo_system_is_valid():
    spec = load_system_file("demo")  # bare name: nao_bringup/systems/demo.yaml
    assert spec.name == "demo"
    assert [n.name for n in spec.nodes] == ["talker", "listener", "echo_service"]
    talker = spec.node("talker")
    assert talker.module == "nao_bringup.demo.talker_node"
    assert talker.respawn and talker.ready == ReadySpec("topic", "chatter")
    config, inline = talker.parameters
    assert isinstance(config, Path) and config.is_file() and config.name == "demo_talker.yaml"
    assert inline == {"rate": 5.0}
    listener = spec.node("listener")
    assert listener.after == ("talker",) and listener.ready == ReadySpec("log", "I heard")
    echo = spec.node("echo_service")
    assert echo.namespace == "/demo" and echo.remappings == (("echo", "ping"),)
    assert echo.required and not echo.respawn
    assert spec.use_sim_time is False


def test_minimal_node_gets_defaults():
    spec = parse("nodes: [{name: a, cmd: [sleep, '1']}]")
    assert spec.name == "system" and spec.log_dir is None and spec.use_sim_time is None
    node = spec.nodes[0]
    assert node.cmd == ("sleep", "1") and node.module is None and node.executable is None
    assert node.namespace == "" and node.parameters == () and node.env == {}
    assert node.ros_args and not node.respawn and not node.required and node.ready is None
    assert node.ready_timeout == DEFAULT_READY_TIMEOUT and node.use_sim_time is None
    assert node.fully_qualified_name == "/a"


def test_file_values_are_kept(tmp_path):
    (tmp_path / "params").mkdir()
    (tmp_path / "params" / "a.yaml").write_text("/**:\n  ros__parameters: {x: 1}\n")
    spec = parse(f"""
name: s
use_sim_time: true
log_dir: ~/logs
env: {{ROS_DOMAIN_ID: 7, GONE: null}}
sigterm_timeout: 1.5
sigkill_timeout: 0
nodes:
  - name: a
    package: some_pkg
    executable: some_exe
    namespace: robot/arm/
    parameters: [params/a.yaml, {tmp_path}/params/a.yaml, {{gain: 2.0, nested: {{k: 1}}}}]
    remappings: {{cmd: /cmd_vel}}
    arguments: [--flag, 3]
    env: {{A: b}}
    use_sim_time: false
    respawn: true
    respawn_delay: 0.25
    respawn_max_delay: 2
    ready: {{service: ~/trigger}}
    ready_timeout: 4
""", base_dir=tmp_path)
    assert spec.name == "s" and spec.use_sim_time is True
    assert spec.log_dir == Path("~/logs").expanduser()
    assert spec.env == {"ROS_DOMAIN_ID": "7", "GONE": None}
    assert spec.sigterm_timeout == 1.5 and spec.sigkill_timeout == 0.0
    node = spec.nodes[0]
    assert (node.package, node.executable) == ("some_pkg", "some_exe")
    assert node.namespace == "/robot/arm"
    assert node.parameters[0] == tmp_path / "params" / "a.yaml"
    assert node.parameters[1] == tmp_path / "params" / "a.yaml"
    assert node.parameters[2] == {"gain": 2.0, "nested": {"k": 1}}
    assert node.remappings == (("cmd", "/cmd_vel"),)
    assert node.arguments == ("--flag", "3")
    assert node.env == {"A": "b"} and node.use_sim_time is False
    assert (node.respawn, node.respawn_delay, node.respawn_max_delay) == (True, 0.25, 2.0)
    assert node.ready == ReadySpec("service", "~/trigger") and node.ready_timeout == 4.0


def test_package_uri_resolves_through_importlib_resources():
    path = resolve_package_uri("package://nao_bringup/systems/demo.yaml")
    assert path.is_file() and path.parent.name == "systems"
    assert resolve_system_path("package://nao_bringup/systems/demo.yaml") == path
    with pytest.raises(SystemFileError, match="not found"):
        resolve_package_uri("package://nao_bringup/config/no_such_file.yaml")
    with pytest.raises(SystemFileError, match="malformed"):
        resolve_package_uri("package://nao_bringup")


def test_package_uri_falls_back_to_share_of_ament_prefixes(tmp_path, monkeypatch):
    share = tmp_path / "share" / "not_a_python_pkg" / "config"
    share.mkdir(parents=True)
    (share / "p.yaml").write_text("{}\n")
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path))
    assert resolve_package_uri("package://not_a_python_pkg/config/p.yaml") == share / "p.yaml"


@pytest.mark.parametrize(("name", "expected"), [
    ("/abs", "/abs"), ("rel", "/ns/rel"), ("~/priv", "/ns/node/priv"), ("~", "/ns/node"),
])
def test_ros_names_resolve_like_ros(name, expected):
    assert resolve_ros_name(name, "/ns", "node") == expected
    if not name.startswith("/"):
        assert resolve_ros_name(name, "", "node") == expected.replace("/ns", "", 1)


@pytest.mark.parametrize(("text", "expected"), [
    ("nodes: [{name: a, cmd: [x]}]\nrespwan: true", "the file: unknown key 'respwan'"),
    ("nodes: [{name: a, cmd: [x], respwan: true}]",
     "nodes[0] (a): unknown key 'respwan' (did you mean 'respawn'?)"),
    ("name: x", "the file: missing required key 'nodes'"),
    ("nodes: []", "nodes: must be a non-empty list"),
    ("nodes: [{cmd: [x]}]", "nodes[0]: missing required key 'name'"),
    ("nodes: [{name: a}]", "give exactly one of 'module', 'package' + 'executable' or 'cmd'"),
    ("nodes: [{name: a, cmd: [x], module: m}]", "(got module, cmd)"),
    ("nodes: [{name: a, executable: e}]", "'package' and 'executable' go together"),
    ("nodes: [{name: a, module: 'not a module'}]", "is not a Python module name"),
    ("nodes: [{name: a, cmd: []}]", "cmd: must be a non-empty list of strings"),
    ("nodes: [{name: a, cmd: [x], respawn: 'yes'}]",
     "respawn: must be true or false, not a string"),
    ("nodes: [{name: a, cmd: [x], ready_timeout: 0}]", "ready_timeout: must be > 0"),
    ("nodes: [{name: a, cmd: [x], respawn_delay: -1}]", "respawn_delay: must be >= 0"),
    ("nodes: [{name: a, cmd: [x], parameters: [{rate: null}]}]", "rate: null is not a"),
    ("nodes: [{name: a, cmd: [x], parameters: [{gains: []}]}]", "gains: an empty list"),
    ("nodes: [{name: a, cmd: [x], parameters: [{v: {w: [1, x]}}]}]",
     "v.w: list elements must all be bools, numbers or strings (got ['number', 'str'])"),
    ("nodes: [{name: a, cmd: [x], parameters: [{f: [true, 1]}]}]", "f: list elements"),
    ("nodes: [{name: a, cmd: [x], respawn_delay: .nan}]",
     "respawn_delay: must be a finite number (seconds), not nan"),
    ("nodes: [{name: a, cmd: [x], ready_timeout: .inf}]",
     "ready_timeout: must be a finite number (seconds), not inf"),
    ("nodes: [{name: a, cmd: [x], respawn_delay: 4, respawn_max_delay: 1}]",
     "respawn_max_delay: must be >= 4"),
    ("nodes: [{name: 1a, cmd: [x]}]", "is not a valid ROS node name"),
    ("nodes: [{name: a, cmd: [x]}, {name: a, cmd: [y]}]", "duplicate node name 'a'"),
    ("nodes: [{name: a, cmd: [x], after: [b]}, {name: b, cmd: [y]}]",
     "'b' is not a node listed before 'a'"),
    ("nodes: [{name: a, cmd: [x], respawn: true, required: true}]",
     "'respawn' and 'required' exclude each other"),
    ("nodes: [{name: a, cmd: [x], ready: {topic: /a, service: /b}}]",
     "ready: must have exactly one of topic, service, log"),
    ("nodes: [{name: a, cmd: [x], ready: {topc: /a}}]",
     "unknown key 'topc' (did you mean 'topic'?)"),
    ("nodes: [{name: a, cmd: [x], ready: {log: '('}}]", "invalid regular expression"),
    ("nodes: [{name: a, cmd: [x], ready: /a}]", "ready: must be a mapping, not a string"),
    ("nodes: [{name: a, cmd: [x], namespace: '/bad ns'}]", "is not a valid ROS namespace"),
    ("nodes: [{name: a, cmd: [x], env: {A: [1]}}]", "env: A: must be a string, a number or null"),
    ("nodes: [{name: a, cmd: [x], env: {'1A': b}}]", "not a valid environment variable name"),
    ("nodes: [{name: a, cmd: [x], remappings: [a, b]}]", "remappings: must be a mapping"),
    ("nodes: [{name: a, cmd: [x], parameters: [3]}]", "entries must be file paths or mappings"),
    ("nodes: [{name: a, cmd: [x], parameters: [missing.yaml]}]",
     "params file 'missing.yaml' not found"),
    ("nodes: [{name: a, cmd: [x], parameters: ['package://nao_bringup/nope.yaml']}]",
     "not found"),
    ("- a\n- b", "the file: must be a mapping, not a list"),
    ("nodes: [{name: a, package: demo}]", "'package' and 'executable' go together"),
    ("name: x/../../y\nnodes: [{name: a, cmd: [x]}]", "name: 'x/../../y' must be letters"),
    ("name: ''\nnodes: [{name: a, cmd: [x]}]", "name: "),
])
def test_invalid_files_give_one_line_errors(text, expected):
    assert expected in error_of(text)


def test_cmd_takes_numbers_as_arguments_do(tmp_path):
    spec = parse_system(yaml.safe_load("nodes: [{name: a, cmd: [sleep, 10]}]"), tmp_path)
    assert spec.nodes[0].cmd == ("sleep", "10")


def test_an_unknown_system_name_lists_the_shipped_ones(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemFileError, match=r"unknown system 'nope' \(.*demo, .*navigate"):
        load_system_file("nope")


def test_yaml_syntax_error_names_the_line(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("name: x\nnodes:\n  - name: a\n    cmd: [x\n")
    with pytest.raises(SystemFileError) as info:
        load_system_file(path)
    message = str(info.value)
    assert "\n" not in message and message.startswith(f"{path}:") and "invalid YAML" in message


def test_missing_file_is_reported(tmp_path):
    with pytest.raises(SystemFileError, match="cannot read system file"):
        load_system_file(tmp_path / "nope.yaml")


def test_binary_file_is_reported(tmp_path):
    path = tmp_path / "blob.yaml"
    path.write_bytes(bytes(range(256)))
    with pytest.raises(SystemFileError, match="not a UTF-8 text file"):
        load_system_file(path)


def test_default_name_is_the_file_stem(tmp_path):
    path = tmp_path / "my_robot.yaml"
    path.write_text("nodes: [{name: a, cmd: [x]}]\n")
    spec = load_system_file(path)
    assert spec.name == "my_robot" and spec.path == path
