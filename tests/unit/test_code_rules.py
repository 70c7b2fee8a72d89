"""Repository-wide rules: ruff is clean, core modules never import rclpy, every package is a
real ROS package, and every verb the ``nao`` CLI advertises exists."""

from __future__ import annotations

import ast
import importlib.util
import shutil
import subprocess
import sys
from pathlib import Path
from xml.etree import ElementTree

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = sorted(p.parent.name for p in ROOT.glob("nao_*/setup.py"))
# Modules allowed to import rclpy: ROS adapters (nodes), the CLI and the orchestrator.
ADAPTER_DIRS = ("nao_bringup/nao_bringup/cli", "nao_bringup/nao_bringup/orchestrator",
                "nao_common/nao_common/ros_params.py",
                "nao_common/nao_common/action_client.py",
                "nao_common/nao_common/qos_overrides.py")


def is_adapter(path: Path) -> bool:
    relative = path.relative_to(ROOT).as_posix()
    return path.name.endswith("_node.py") or relative.startswith(ADAPTER_DIRS)


def imports_rclpy(path: Path) -> bool:
    tree = ast.parse(path.read_text(), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import) and any(a.name.split(".")[0] == "rclpy"
                                                for a in node.names):
            return True
        if isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == "rclpy":
            return True
    return False


def core_modules() -> list[Path]:
    modules = []
    for package in PACKAGES:
        modules += [p for p in (ROOT / package / package).rglob("*.py") if not is_adapter(p)]
    return modules


def test_ruff_is_clean():
    ruff = shutil.which("ruff", path=str(Path(sys.executable).parent)) or shutil.which("ruff")
    assert ruff, "ruff is not installed in the venv"
    result = subprocess.run([ruff, "check", str(ROOT)], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr


def test_core_modules_do_not_import_rclpy():
    modules = core_modules()
    assert modules, "no core modules found"
    offenders = [str(p.relative_to(ROOT)) for p in modules if imports_rclpy(p)]
    assert not offenders, f"core modules importing rclpy: {offenders}"


def test_rule_detects_rclpy_import(tmp_path):
    bad = tmp_path / "core.py"
    bad.write_text("from rclpy.node import Node\n")
    assert imports_rclpy(bad)
    (tmp_path / "ok.py").write_text("import numpy\n")
    assert not imports_rclpy(tmp_path / "ok.py")


@pytest.mark.parametrize("package", PACKAGES)
def test_package_is_a_ros_package(package):
    root = ROOT / package
    manifest = ElementTree.parse(root / "package.xml").getroot()
    assert manifest.findtext("name") == package
    assert manifest.find("export/build_type").text == "ament_python"
    assert (root / "resource" / package).is_file()
    assert importlib.util.find_spec(package) is not None, f"{package} is not installed"


# rosdep keys of the third-party Python modules the packages import (``-pip``: PyPI only)
ROSDEP_KEYS = {"numpy": "python3-numpy", "scipy": "python3-scipy", "yaml": "python3-yaml",
               "PIL": "python3-pil", "matplotlib": "python3-matplotlib", "osqp": "python3-osqp",
               "numba": "python3-numba", "pinocchio": "pinocchio",
               "mujoco": "python3-mujoco-pip", "mcap": "python3-mcap-pip",
               "rosbags": "python3-rosbags-pip"}


def imported_modules(package: str) -> set[str]:
    """Top-level names of everything the package's modules import (also inside functions)."""
    names = set()
    for path in (ROOT / package / package).rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                names |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names.add(node.module.split(".")[0])
    return names - set(sys.stdlib_module_names) - {"__future__", package}


@pytest.mark.parametrize("package", PACKAGES)
def test_package_xml_declares_what_the_package_imports(package):
    manifest = ElementTree.parse(ROOT / package / "package.xml").getroot()
    declared = {e.text for tag in ("depend", "exec_depend") for e in manifest.iter(tag)}
    needed = {ROSDEP_KEYS.get(name, name) for name in imported_modules(package)}
    unknown = {n for n in needed if n not in ROSDEP_KEYS.values() and not (
        n.startswith(("nao_", "rcl", "rosidl")) or n.endswith(("_msgs", "_srvs", "_interfaces")))}
    assert not unknown, f"{package} imports modules without a rosdep key here: {unknown}"
    missing = needed - declared
    assert not missing, f"{package}/package.xml lacks <exec_depend> for {sorted(missing)}"


def test_every_cli_verb_exists():
    from nao_bringup.cli import main

    missing = [v for v in main.VERBS
               if importlib.util.find_spec(f"nao_bringup.cli.{v}") is None]
    assert not missing, f"nao CLI verbs without a module: {missing}"


def test_setup_is_incremental():
    """After `make setup` (which `make test` runs first), nothing is left to do: a second
    set-up only compares stamps (its time is in benchmarks/bench_setup.py)."""
    result = subprocess.run(["make", "-q", ".venv/.stamps/packages"], cwd=ROOT,
                            capture_output=True, text=True)
    assert result.returncode == 0, "make setup would redo work: " + subprocess.run(
        ["make", "-n", "setup"], cwd=ROOT, capture_output=True, text=True).stdout
