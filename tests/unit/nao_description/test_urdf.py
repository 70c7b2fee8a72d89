"""The URDF generated from the MJCF."""

from __future__ import annotations

import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import mujoco
import pinocchio as pin
import pytest

from nao_description import frames
from nao_description.joints import JOINT_NAMES, JOINTS_BY_NAME
from nao_description.urdf import nao_urdf, urdf_from_mjmodel


@pytest.fixture(scope="module")
def robot() -> ET.Element:
    return ET.fromstring(nao_urdf())


def test_links_are_the_bodies_and_the_sites(robot: ET.Element) -> None:
    links = [link.get("name") for link in robot.findall("link")]
    assert links == list(frames.ALL_FRAMES)


def test_every_link_but_the_root_has_exactly_one_parent(robot: ET.Element) -> None:
    children = [j.find("child").get("link") for j in robot.findall("joint")]
    assert len(children) == len(set(children))
    assert set(children) == set(frames.ALL_FRAMES) - {frames.ROOT_LINK}
    parents = {j.find("child").get("link"): j.find("parent").get("link")
               for j in robot.findall("joint")}
    assert parents == {k: v for k, v in frames.PARENTS.items() if v is not None}


def test_revolute_joints_carry_limits_velocity_effort(robot: ET.Element) -> None:
    revolute = {j.get("name"): j for j in robot.findall("joint") if j.get("type") == "revolute"}
    assert set(revolute) == set(JOINT_NAMES)
    for name, joint in revolute.items():
        facts = JOINTS_BY_NAME[name]
        limit = joint.find("limit")
        assert float(limit.get("lower")) == pytest.approx(facts.lower, abs=1e-9)
        assert float(limit.get("upper")) == pytest.approx(facts.upper, abs=1e-9)
        assert float(limit.get("velocity")) == facts.velocity
        assert float(limit.get("effort")) == facts.effort


def test_right_hip_yaw_pitch_mimics_the_left(robot: ET.Element) -> None:
    mimics = {j.get("name"): j.find("mimic") for j in robot.findall("joint")
              if j.find("mimic") is not None}
    assert list(mimics) == ["RHipYawPitch"]
    mimic = mimics["RHipYawPitch"]
    assert mimic.get("joint") == "LHipYawPitch"
    assert float(mimic.get("multiplier")) == 1.0
    assert float(mimic.get("offset")) == 0.0


def test_capsules_become_cylinders_with_sphere_caps(robot: ET.Element) -> None:
    thigh = next(link for link in robot.findall("link") if link.get("name") == "LThigh")
    shapes = [g[0].tag for g in thigh.findall("collision/geometry")]
    assert shapes == ["cylinder", "sphere", "sphere"]


def test_pinocchio_reads_it_with_the_mass_and_the_mimic(mj_model: mujoco.MjModel) -> None:
    model = pin.buildModelFromXML(nao_urdf(), pin.JointModelFreeFlyer())
    assert model.nq == 7 + 26
    assert pin.computeTotalMass(model) == pytest.approx(mj_model.body_subtreemass[1], abs=1e-12)
    assert pin.buildModelFromXML(nao_urdf(), mimic=True).nv == 25


def test_generation_is_deterministic() -> None:
    # other processes with other string hash seeds (set and dict orders) write the same text
    here = nao_urdf()
    for seed in ("1", "2"):
        other = subprocess.run(
            [sys.executable, "-c", "import sys; from nao_description.urdf import nao_urdf; "
                                   "sys.stdout.write(nao_urdf())"],
            capture_output=True, text=True, timeout=120, check=True,
            env=os.environ | {"PYTHONHASHSEED": seed})
        assert other.stdout == here
    assert "generated" in here.splitlines()[1].lower()


def test_unnamed_objects_are_refused() -> None:
    model = mujoco.MjModel.from_xml_string(
        "<mujoco><worldbody><body><freejoint/><geom size='0.1'/>"
        "<body pos='0 0 1'><joint name='j' axis='0 1 0'/><geom size='0.1'/></body>"
        "</body></worldbody></mujoco>")
    with pytest.raises(ValueError, match="has no name"):
        urdf_from_mjmodel(model)
