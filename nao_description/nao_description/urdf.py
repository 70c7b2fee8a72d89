"""URDF generated from the MJCF (the MJCF is the only hand-maintained description).

The generator compiles ``nao.xml`` with MuJoCo and walks the compiled ``MjModel``:

* every body becomes a link with its inertial (MuJoCo's principal-axis inertia rotated back
  to the body frame: ``I = R diag(I_p) R^T``, with ``R`` from ``body_iquat``);
* every hinge becomes a ``revolute`` joint (origin = body placement in its parent, axis, limits;
  effort and velocity from :mod:`nao_description.joints`);
* a joint equality ``q1 = c0 + c1 q2`` becomes ``<mimic joint=q2 multiplier=c1 offset=c0>``
  on ``q1`` (``RHipYawPitch`` mimics ``LHipYawPitch``);
* every site becomes a massless link on a ``fixed`` joint named ``<site>_joint``;
* visual (group 2) and collision (group 3) primitives become ``<visual>`` / ``<collision>``
  (a capsule becomes a cylinder plus two spheres, URDF has no capsule).

The free joint of ``base_link`` is dropped: URDF has no floating joint, so ``base_link`` is the
root link (Pinocchio adds a free-flyer when asked). Numbers are written with ``repr`` so the
URDF and the MJCF describe the same doubles.
"""

from __future__ import annotations

import functools
import xml.etree.ElementTree as ET
from collections.abc import Iterable

import mujoco
import numpy as np
import pinocchio as pin

from nao_description.joints import JOINTS_BY_NAME
from nao_description.resources import mjcf_path

VISUAL_GROUP = 2
COLLISION_GROUP = 3
ROBOT_NAME = "nao"


def _num(x: float) -> str:
    value = float(x)
    return "0" if value == 0.0 else repr(value)


def _vec(values: Iterable[float]) -> str:
    return " ".join(_num(x) for x in values)


def _quat_to_matrix(quat_wxyz: np.ndarray) -> np.ndarray:
    """Rotation matrix of a MuJoCo quaternion (w, x, y, z)."""
    w, x, y, z = (float(c) for c in quat_wxyz)
    return pin.Quaternion(w, x, y, z).normalized().toRotationMatrix()


def _origin(parent: ET.Element, pos: np.ndarray, quat_wxyz: np.ndarray) -> None:
    rpy = pin.rpy.matrixToRpy(_quat_to_matrix(quat_wxyz))
    ET.SubElement(parent, "origin", xyz=_vec(pos), rpy=_vec(rpy))


def _name(model: mujoco.MjModel, objtype: mujoco.mjtObj, index: int) -> str:
    name = mujoco.mj_id2name(model, objtype, index)
    if not name:
        raise ValueError(f"{objtype.name} {index} has no name; the URDF needs named objects")
    return name


def _inertial(link: ET.Element, model: mujoco.MjModel, body: int) -> None:
    rotation = _quat_to_matrix(model.body_iquat[body])
    inertia = rotation @ np.diag(model.body_inertia[body]) @ rotation.T
    inertial = ET.SubElement(link, "inertial")
    ET.SubElement(inertial, "origin", xyz=_vec(model.body_ipos[body]), rpy="0 0 0")
    ET.SubElement(inertial, "mass", value=_num(model.body_mass[body]))
    ET.SubElement(inertial, "inertia", ixx=_num(inertia[0, 0]), ixy=_num(inertia[0, 1]),
                  ixz=_num(inertia[0, 2]), iyy=_num(inertia[1, 1]), iyz=_num(inertia[1, 2]),
                  izz=_num(inertia[2, 2]))


def _geom_shapes(model: mujoco.MjModel, geom: int) -> list[tuple[str, dict[str, str], np.ndarray]]:
    """URDF shapes (tag, attributes, offset along the geom z axis) of one MuJoCo geom."""
    size = model.geom_size[geom]
    kind = model.geom_type[geom]
    if kind == mujoco.mjtGeom.mjGEOM_BOX:
        return [("box", {"size": _vec(2.0 * size)}, np.zeros(3))]
    if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
        return [("sphere", {"radius": _num(size[0])}, np.zeros(3))]
    if kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
        return [("cylinder", {"radius": _num(size[0]), "length": _num(2.0 * size[1])},
                 np.zeros(3))]
    if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
        radius, half = _num(size[0]), float(size[1])
        return [("cylinder", {"radius": radius, "length": _num(2.0 * half)}, np.zeros(3)),
                ("sphere", {"radius": radius}, np.array([0.0, 0.0, half])),
                ("sphere", {"radius": radius}, np.array([0.0, 0.0, -half]))]
    raise ValueError(f"geom {geom} has type {kind}, which the URDF generator does not support")


def _geom_rgba(model: mujoco.MjModel, geom: int) -> np.ndarray:
    material = model.geom_matid[geom]
    return model.mat_rgba[material] if material >= 0 else model.geom_rgba[geom]


def _shapes(link: ET.Element, model: mujoco.MjModel, body: int) -> None:
    for geom in range(model.ngeom):
        if model.geom_bodyid[geom] != body:
            continue
        group = model.geom_group[geom]
        if group not in (VISUAL_GROUP, COLLISION_GROUP):
            continue
        tag = "visual" if group == VISUAL_GROUP else "collision"
        rotation = _quat_to_matrix(model.geom_quat[geom])
        for shape, attributes, offset in _geom_shapes(model, geom):
            element = ET.SubElement(link, tag)
            _origin(element, model.geom_pos[geom] + rotation @ offset, model.geom_quat[geom])
            geometry = ET.SubElement(element, "geometry")
            ET.SubElement(geometry, shape, attributes)
            if tag == "visual":
                material = ET.SubElement(element, "material", name=f"rgba_{geom}")
                ET.SubElement(material, "color", rgba=_vec(_geom_rgba(model, geom)))


def _mimics(model: mujoco.MjModel) -> dict[str, tuple[str, float, float]]:
    """Joint equalities as {mimic joint: (leader joint, multiplier, offset)}."""
    mimics = {}
    for eq in range(model.neq):
        if model.eq_type[eq] != mujoco.mjtEq.mjEQ_JOINT:
            continue
        coefficients = model.eq_data[eq][:5]
        if np.any(coefficients[2:] != 0.0):
            raise ValueError(f"equality {eq} is not linear: polycoef {coefficients}")
        follower = _name(model, mujoco.mjtObj.mjOBJ_JOINT, model.eq_obj1id[eq])
        leader = _name(model, mujoco.mjtObj.mjOBJ_JOINT, model.eq_obj2id[eq])
        mimics[follower] = (leader, float(coefficients[1]), float(coefficients[0]))
    return mimics


def _joint(robot: ET.Element, model: mujoco.MjModel, body: int,
           mimics: dict[str, tuple[str, float, float]]) -> None:
    parent = _name(model, mujoco.mjtObj.mjOBJ_BODY, model.body_parentid[body])
    child = _name(model, mujoco.mjtObj.mjOBJ_BODY, body)
    count = model.body_jntnum[body]
    if count == 0:
        joint = ET.SubElement(robot, "joint", name=f"{child}_joint", type="fixed")
    elif count == 1 and model.jnt_type[model.body_jntadr[body]] == mujoco.mjtJoint.mjJNT_HINGE:
        index = model.body_jntadr[body]
        if np.any(model.jnt_pos[index] != 0.0):
            raise ValueError(f"joint {index} is not at its body origin")
        name = _name(model, mujoco.mjtObj.mjOBJ_JOINT, index)
        facts = JOINTS_BY_NAME[name]
        joint = ET.SubElement(robot, "joint", name=name, type="revolute")
        ET.SubElement(joint, "axis", xyz=_vec(model.jnt_axis[index]))
        lower, upper = model.jnt_range[index]
        ET.SubElement(joint, "limit", lower=_num(lower), upper=_num(upper),
                      effort=_num(facts.effort), velocity=_num(facts.velocity))
        if name in mimics:
            leader, multiplier, offset = mimics[name]
            ET.SubElement(joint, "mimic", joint=leader, multiplier=_num(multiplier),
                          offset=_num(offset))
    else:
        raise ValueError(f"body {child!r} needs one hinge or none, it has {count} joints")
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link=child)
    _origin(joint, model.body_pos[body], model.body_quat[body])


def _site(robot: ET.Element, model: mujoco.MjModel, site: int) -> None:
    name = _name(model, mujoco.mjtObj.mjOBJ_SITE, site)
    ET.SubElement(robot, "link", name=name)
    joint = ET.SubElement(robot, "joint", name=f"{name}_joint", type="fixed")
    ET.SubElement(joint, "parent",
                  link=_name(model, mujoco.mjtObj.mjOBJ_BODY, model.site_bodyid[site]))
    ET.SubElement(joint, "child", link=name)
    _origin(joint, model.site_pos[site], model.site_quat[site])


def urdf_from_mjmodel(model: mujoco.MjModel, robot_name: str = ROBOT_NAME) -> str:
    """URDF text of a compiled MJCF model.

    The root body (child of the world) must carry a free joint (dropped) or no joint; every
    other body must have exactly one hinge at its origin or none (fixed). Links and joints are
    written in MJCF tree order. Pinocchio's joint order still differs from MuJoCo's: its URDF
    parser visits the children of a link sorted by name (see :mod:`nao_description.kinematics`).
    """
    robot = ET.Element("robot", name=robot_name)
    mimics = _mimics(model)
    for body in range(1, model.nbody):
        link = ET.SubElement(robot, "link", name=_name(model, mujoco.mjtObj.mjOBJ_BODY, body))
        _inertial(link, model, body)
        _shapes(link, model, body)
        if model.body_parentid[body] == 0:
            free = model.body_jntnum[body] == 1 and (
                model.jnt_type[model.body_jntadr[body]] == mujoco.mjtJoint.mjJNT_FREE)
            if not free and model.body_jntnum[body] != 0:
                raise ValueError("the root body must have a free joint or none")
        else:
            _joint(robot, model, body, mimics)
    for site in range(model.nsite):
        _site(robot, model, site)
    ET.indent(robot, space="  ")
    return '<?xml version="1.0"?>\n' + ET.tostring(robot, encoding="unicode") + "\n"


@functools.cache
def nao_urdf() -> str:
    """URDF of the packaged NAO model (generated once per process from ``nao.xml``)."""
    model = mujoco.MjModel.from_xml_path(str(mjcf_path()))
    header = ("<!-- Generated by nao_description.urdf from models/nao/nao.xml. "
              "Do not edit: change the MJCF. -->\n")
    text = urdf_from_mjmodel(model)
    first_newline = text.index("\n") + 1
    return text[:first_newline] + header + text[first_newline:]
