"""Sensor models of the simulated NAO: IMU, foot FSRs, head depth sensor.

All readings come from the MuJoCo state after a physics step; noise is zero-mean Gaussian,
drawn from generators the simulation seeds, in a fixed order (so runs are reproducible).
Model look-ups (sensor addresses, FSR positions, ray directions) happen once per model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from nao_sim.params import DepthParams, NoiseParams

FSR_NAMES = {"left": ("LFsrFL", "LFsrFR", "LFsrRL", "LFsrRR"),
             "right": ("RFsrFL", "RFsrFR", "RFsrRL", "RFsrRR")}
"""FSRs per foot (MJCF ``<name>_frame`` sites, and ``touch`` sensors over the sole's corners that
the simulator does not read), in nao_msgs/FootPressure order."""
SOLE_SITES = {"left": "l_sole", "right": "r_sole"}
FOOT_GEOMS = {"left": "l_foot", "right": "r_foot"}  # the feet's collision boxes
SOLE_ZONE = 0.005  # m: contacts this close to the sole plane load the FSRs (the FSR boxes' half
# height in the MJCF)
SOLE_NORMAL_COS = 0.5  # ... if their normal is within 60 deg of the sole's normal
CONTACT_THRESHOLD = 1.0  # N; a foot with less total force is "not in contact"
DEPTH_SITE = "CameraDepth_optical_frame"
DEPTH_GEOM_GROUPS = np.array([1, 1, 0, 1, 0, 0], dtype=np.uint8)  # world, -, robot collision


@dataclass(frozen=True)
class ImuReading:
    """Torso IMU: orientation estimate (w, x, y, z) of the IMU frame in the world, angular
    velocity [rad/s] and specific force [m/s^2] in the IMU frame (gravity reads +9.81 up)."""

    quaternion_wxyz: np.ndarray
    angular_velocity: np.ndarray
    linear_acceleration: np.ndarray


@dataclass(frozen=True)
class PressureReading:
    """Forces [N] of the 4 FSRs per foot and each foot's CoP [m] in its sole frame."""

    left: np.ndarray  # (4,)
    right: np.ndarray  # (4,)
    left_cop: np.ndarray  # (2,) x, y in l_sole
    right_cop: np.ndarray  # (2,) x, y in r_sole

    @property
    def left_total(self) -> float:
        return float(self.left.sum())

    @property
    def right_total(self) -> float:
        return float(self.right.sum())


class ImuSensor:
    """The IMU: MuJoCo's gyro/accelerometer at the IMU sites, plus noise; the orientation
    estimate is the true orientation rotated by a small random rotation (NAO's IMU board
    fuses its own attitude estimate)."""

    def __init__(self, model: mujoco.MjModel, noise: NoiseParams) -> None:
        self._gyro = _sensor_slice(model, "gyro")
        self._accel = _sensor_slice(model, "accelerometer")
        self._orientation = _sensor_slice(model, "orientation")
        self._orientation_std = noise.orientation_std
        # standard deviations of the 6 (or 9, with the orientation) normal draws of a reading
        std = [*noise.gyro_std, *noise.accel_std]
        if noise.orientation_std > 0:
            std += [noise.orientation_std] * 3
        self._std = np.array(std, dtype=float)

    def read(self, data: mujoco.MjData, rng: np.random.Generator) -> ImuReading:
        """One reading; draws 6 standard normals from ``rng`` (gyro x, y, z, accelerometer
        x, y, z), 9 with orientation noise (then also a rotation vector in the IMU frame)."""
        noise = rng.standard_normal(len(self._std)) * self._std
        values = data.sensordata
        gyro = values[self._gyro] + noise[0:3]
        accel = values[self._accel] + noise[3:6]
        quat = values[self._orientation].copy()
        if self._orientation_std > 0:
            mujoco.mju_quatIntegrate(quat, noise[6:9], 1.0)  # quat * exp(rotation vector)
        return ImuReading(quat, gyro, accel)


def _sensor_slice(model: mujoco.MjModel, name: str) -> slice:
    sensor = model.sensor(name)
    start = int(sensor.adr[0])
    return slice(start, start + int(sensor.dim[0]))


class FootPressureSensor:
    """The 8 FSRs as load cells under a rigid sole plate, with noise, clipped at 0.

    Every contact of a foot's collision box whose point lies in its sole plane (within
    ``SOLE_ZONE`` of it, inside the sole's outline) loads the foot's four FSRs with its normal
    force (the contact's first constraint row with elliptic cones, else ``mj_contactForce``),
    shared by bilinear weights over the rectangle of the FSR
    positions (a point outside it is first moved to its nearest point): a force at an FSR
    loads that FSR (nearly only it: the four FSRs are not quite a rectangle), one between them
    all four, and the shares sum to the force, as a stiff sole plate resting on four sensors
    does. A contact whose normal lies more than 60° from the sole's normal (the other foot's
    side, a wall touching the sole's edge) is not load; the others count with their whole
    normal force, as MuJoCo's ``touch`` sensor takes it. The FSR boxes of the MJCF (its ``touch``
    sensors) cover only the sole's corners, so a contact under the middle of the sole (a bar,
    a step's edge) would read nothing; on flat ground, where the contacts are the sole's
    corners, both give the same forces. The CoP of a foot is the force-weighted mean of its
    FSR positions in the sole frame, as the NAO computes it.
    """

    def __init__(self, model: mujoco.MjModel, noise: NoiseParams) -> None:
        self._std = noise.fsr_std
        sides = ("left", "right")
        positions = [fsr_positions(model, side) for side in sides]
        self._xy = [q.tolist() for q in positions]  # FSR positions, plain floats for read()
        self._sole = [int(model.site(SOLE_SITES[side]).id) for side in sides]
        # (x_min, y_min, x_max, y_max) of each sole, grown by SOLE_ZONE
        self._outline = [_sole_outline(model, FOOT_GEOMS[side], SOLE_SITES[side])
                         for side in sides]
        # FSR rectangle per foot: x of the front and rear pairs, y of the left and right pairs
        # (FSR_NAMES order: FL, FR, RL, RR)
        self._rect = [tuple(float(v) for v in (q[0:2, 0].mean(), q[2:4, 0].mean(),
                                               q[0::2, 1].mean(), q[1::2, 1].mean()))
                      for q in positions]
        self._elliptic = model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
        self._foot_of = {int(model.geom(FOOT_GEOMS[side]).id): k for k, side in enumerate(sides)}
        self._model = model
        self._force = np.zeros(6)

    def read(self, data: mujoco.MjData, rng: np.random.Generator) -> PressureReading:
        """One reading; draws 8 standard normals (left foot, then right) when enabled."""
        forces = [0.0] * 8
        n = data.ncon
        if n:  # scalar Python: a handful of contacts, where small numpy calls cost more
            contact = data.contact
            points = contact.pos[:n].tolist()
            normals = contact.frame[:n, :3].tolist()  # the contact frames' first axis
            efc = contact.efc_address[:n].tolist()
            frames = [(data.site_xpos[site].tolist(), data.site_xmat[site].tolist())
                      for site in self._sole]
            efc_force = data.efc_force
            for i, foot in self._foot_contacts(contact.geom[:n].tolist()):
                (ox, oy, oz), r = frames[foot]
                dx, dy, dz = points[i][0] - ox, points[i][1] - oy, points[i][2] - oz
                x = r[0] * dx + r[3] * dy + r[6] * dz  # the point in the sole frame
                y = r[1] * dx + r[4] * dy + r[7] * dz
                z = r[2] * dx + r[5] * dy + r[8] * dz
                x_min, y_min, x_max, y_max = self._outline[foot]
                if not (abs(z) <= SOLE_ZONE and x_min <= x <= x_max and y_min <= y <= y_max):
                    continue  # the foot's side or top, not its sole
                nx, ny, nz = normals[i]
                if abs(r[2] * nx + r[5] * ny + r[8] * nz) < SOLE_NORMAL_COS:
                    continue  # a push along the sole (the other foot's side, a wall)
                normal = self._normal_force(data, efc_force, i, efc[i])
                front, rear, left, right = self._rect[foot]
                u = min(max((x - rear) / (front - rear), 0.0), 1.0)  # 1 at the front pair
                v = min(max((y - right) / (left - right), 0.0), 1.0)  # 1 at the left pair
                k = 4 * foot
                forces[k] += normal * u * v  # FL
                forces[k + 1] += normal * u * (1.0 - v)  # FR
                forces[k + 2] += normal * (1.0 - u) * v  # RL
                forces[k + 3] += normal * (1.0 - u) * (1.0 - v)  # RR
        if self._std > 0:
            noise = (self._std * rng.standard_normal(8)).tolist()
            forces = [max(f + e, 0.0) for f, e in zip(forces, noise, strict=True)]
        return PressureReading(np.array(forces[:4]), np.array(forces[4:]),
                               _cop(forces[:4], self._xy[0]), _cop(forces[4:], self._xy[1]))

    def _foot_contacts(self, pairs: list[list[int]]) -> list[tuple[int, int]]:
        """(contact index, foot) of every contact of a foot's box; a contact between the two
        feet once for each (the one whose sole it touches will keep it)."""
        found = []
        for i, (g1, g2) in enumerate(pairs):
            for geom in (g1, g2):
                foot = self._foot_of.get(geom)
                if foot is not None:
                    found.append((i, foot))
        return found

    def _normal_force(self, data: mujoco.MjData, efc_force: np.ndarray, i: int,
                      efc_address: int) -> float:
        """Normal force [N] of contact ``i``: with elliptic friction cones its first
        constraint row (none for a contact beyond its margin: 0)."""
        if self._elliptic:
            return float(efc_force[efc_address]) if efc_address >= 0 else 0.0
        mujoco.mj_contactForce(self._model, data, i, self._force)
        return float(self._force[0])


def _sole_outline(model: mujoco.MjModel, geom: str, sole: str) -> tuple[float, ...]:
    """(x_min, y_min, x_max, y_max) [m] of a foot's collision box in its sole frame, grown by
    ``SOLE_ZONE`` (the box and the sole site share the foot body; the box is not rotated)."""
    g, site = model.geom(geom), model.site(sole)
    centre = g.pos[:2] - site.pos[:2]
    half = g.size[:2] + SOLE_ZONE
    return tuple(float(v) for v in (*(centre - half), *(centre + half)))


def _cop(forces: list[float], positions: list[list[float]]) -> np.ndarray:
    """Force-weighted mean [m] of the FSR positions (0, 0 below ``CONTACT_THRESHOLD``)."""
    total = sum(forces)
    if total <= CONTACT_THRESHOLD:
        return np.zeros(2)
    return np.array([sum(f * p[0] for f, p in zip(forces, positions, strict=True)) / total,
                     sum(f * p[1] for f, p in zip(forces, positions, strict=True)) / total])


def fsr_positions(model: mujoco.MjModel, side: str) -> np.ndarray:
    """(4, 2) x, y [m] of the FSRs of one foot in its sole frame (sites share the foot body)."""
    sole = model.site(SOLE_SITES[side])
    return np.array([model.site(f"{n}_frame").pos[:2] - sole.pos[:2] for n in FSR_NAMES[side]])


class DepthSensor:
    """Head depth sensor by ray casting (``mj_multiRay``) from ``CameraDepth_optical_frame``.

    A pinhole grid of ``width x height`` rays with vertical field of view ``fov_y``
    (focal length f = (height / 2) / tan(fov_y / 2) pixels); pixel (u, v) looks along
    ((u + 0.5 - width / 2) / f, (v + 0.5 - height / 2) / f, 1) in the optical frame (z forward,
    x right, y down). Hits closer than ``min_range`` or beyond ``max_range`` are dropped; range
    noise has standard deviation ``depth_std * range^2`` (structured-light sensors degrade
    quadratically). Rays see world geoms and the robot's collision geoms, not its head.
    """

    def __init__(self, model: mujoco.MjModel, params: DepthParams, depth_std: float) -> None:
        self.params = params
        self.depth_std = depth_std
        self.model = model
        self.site = model.site(DEPTH_SITE).id
        self.head_body = int(model.site_bodyid[self.site])
        f = (params.height / 2) / math.tan(math.radians(params.fov_y) / 2)
        self.focal_length = f
        u, v = np.meshgrid(np.arange(params.width), np.arange(params.height))
        directions = np.stack([(u + 0.5 - params.width / 2) / f,
                               (v + 0.5 - params.height / 2) / f,
                               np.ones_like(u, dtype=float)], axis=-1).reshape(-1, 3)
        self.directions = directions / np.linalg.norm(directions, axis=1, keepdims=True)
        self._directions32 = self.directions.astype(np.float32)

    def cast(self, data: mujoco.MjData, rng: np.random.Generator) -> np.ndarray:
        """One frame: (N, 3) float32 points [m] in the optical frame. Thread-safe for
        different ``data`` (the outputs are per call; ``mj_multiRay`` releases the GIL)."""
        rotation = data.site_xmat[self.site].reshape(3, 3)
        world_directions = self.directions @ rotation.T
        count = len(self.directions)
        geom_id = np.empty(count, dtype=np.int32)
        distance = np.empty(count)
        mujoco.mj_multiRay(self.model, data, data.site_xpos[self.site].copy(),
                           world_directions.reshape(-1), DEPTH_GEOM_GROUPS, 1,
                           self.head_body, geom_id, distance, None, count,
                           self.params.max_range)
        valid = (geom_id >= 0) & (distance >= self.params.min_range) & (
            distance <= self.params.max_range)
        ranges = distance[valid].astype(np.float32)
        if self.depth_std > 0:
            noise = rng.standard_normal(ranges.shape, dtype=np.float32)
            ranges += noise * np.float32(self.depth_std) * ranges * ranges
        return self._directions32[valid] * ranges[:, None]
