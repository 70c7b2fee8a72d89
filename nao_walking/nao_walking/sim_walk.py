"""In-process walking in the simulator core (no DDS): the controller drives ``NaoSimulation``
tick by tick, and the run is measured against the simulator's ground truth.

Used by the system tests, the benchmarks and the mission report. Frames: the controller's
walking frame (``odom``) is fixed at start; ``T_world_odom`` maps it into the simulator world,
so planned poses and ground truth can be compared.

Measurements per run (:class:`WalkRecord`): landing pose of every step (ground truth of the
swing sole when its swing ends) against the plan, the measured CoP against the stance sole
during single support, torso ground truth vs leg odometry, controller tick times, falls.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from scipy.spatial import ConvexHull

from nao_description.dimensions import SOLE_X_RANGE, sole_y_range
from nao_description.joints import JOINT_NAMES
from nao_sim.params import SimParams
from nao_sim.simulation import NaoSimulation
from nao_walking.footsteps import FootPose, Footstep, wrap_angle
from nao_walking.params import WalkParams
from nao_walking.state_estimation import yaw_of
from nao_walking.walk_controller import (
    PHASE_FALLEN,
    PHASE_SINGLE_SUPPORT,
    PHASE_STANDING,
    SUPPORT_LEFT,
    Sensors,
    TickOutput,
    WalkController,
)

TOUCHDOWN_FORCE = 5.0
"""N on a foot's FSRs that count it as in contact (the controller's touchdown force)."""


@dataclass
class Landing:
    """One step's landing: planned vs actual sole pose in the walking frame."""

    index: int
    side: str
    planned: FootPose
    actual: FootPose

    @property
    def position_error(self) -> float:
        return math.hypot(self.actual.x - self.planned.x, self.actual.y - self.planned.y)

    @property
    def yaw_error(self) -> float:
        return abs(wrap_angle(self.actual.yaw - self.planned.yaw))


@dataclass
class WalkRecord:
    """Everything measured during a run."""

    times: list[float] = field(default_factory=list)
    torso_truth: list[np.ndarray] = field(default_factory=list)  # (x, y, yaw) walking frame
    torso_odometry: list[np.ndarray] = field(default_factory=list)
    com_estimate: list[np.ndarray] = field(default_factory=list)
    com_truth: list[np.ndarray] = field(default_factory=list)
    zmp_reference: list[np.ndarray] = field(default_factory=list)
    zmp_measured: list[np.ndarray] = field(default_factory=list)
    phases: list[int] = field(default_factory=list)
    landings: list[Landing] = field(default_factory=list)
    single_support_ticks: int = 0
    cop_inside_ticks: int = 0  # CoP inside the stance sole
    cop_in_support_ticks: int = 0  # CoP inside the support polygon of the loaded feet
    tick_seconds: list[float] = field(default_factory=list)
    fell: bool = False
    fall_time: float | None = None

    @property
    def cop_inside_fraction(self) -> float:
        """Share of single-support ticks with the measured CoP inside the stance sole."""
        return self.cop_inside_ticks / self.single_support_ticks if self.single_support_ticks \
            else 1.0

    @property
    def cop_in_support_fraction(self) -> float:
        """Share of single-support ticks (of the schedule) with the measured CoP inside the
        support polygon: the convex hull of the soles that carry load (the stance sole alone
        until the swing foot touches down)."""
        return self.cop_in_support_ticks / self.single_support_ticks \
            if self.single_support_ticks else 1.0

    def max_landing_error(self) -> tuple[float, float]:
        """(largest position error [m], largest yaw error [rad]) over the landings."""
        if not self.landings:
            return 0.0, 0.0
        return (max(lnd.position_error for lnd in self.landings),
                max(lnd.yaw_error for lnd in self.landings))


class SimWalk:
    """Controller + simulator in one process.

    Args:
        params: Walking parameters.
        sim_params: Simulator parameters (default: lockstep defaults, ``stand`` keyframe).
        base_pose: (x, y, yaw) of the robot in the world (default: the world's spawn pose).
    """

    def __init__(self, params: WalkParams | None = None, sim_params: SimParams | None = None,
                 base_pose: tuple[float, float, float] | None = None) -> None:
        self.sim = NaoSimulation(sim_params or SimParams())
        if base_pose is not None:
            self.sim.reset(base_pose=base_pose)
        self.controller = WalkController(params or WalkParams())
        self.record = WalkRecord()
        self._plan: list[Footstep] = []
        self._plan_offset = 0
        self._last_done = 0
        first = self.sensors()
        self.controller.start(first)
        self.T_world_odom = self._odom_in_world()

    # ----- glue -----------------------------------------------------------------------------

    def sensors(self) -> Sensors:
        q, qd, _ = self.sim.joint_state()
        imu = self.sim.imu()
        pressure = self.sim.foot_pressure()
        return Sensors(self.sim.time, dict(zip(JOINT_NAMES, q.tolist(), strict=True)),
                       imu.angular_velocity, imu.quaternion_wxyz, pressure.left_total,
                       pressure.right_total, pressure.left_cop, pressure.right_cop,
                       dict(zip(JOINT_NAMES, qd.tolist(), strict=True)))

    def _odom_in_world(self) -> pin.SE3:
        """World pose of the walking frame (from the soles' ground truth at start)."""
        d = self.sim.data
        soles = [d.site(f"{s}_sole") for s in ("l", "r")]
        mid = 0.5 * (soles[0].xpos + soles[1].xpos)
        yaws = [yaw_of(s.xmat.reshape(3, 3)) for s in soles]
        return pin.SE3(pin.utils.rotate("z", 0.5 * (yaws[0] + yaws[1])),
                       np.array([mid[0], mid[1], 0.0]))

    def sole_in_odom(self, side: str) -> FootPose:
        """Ground-truth sole pose in the walking frame."""
        site = self.sim.data.site(f"{side}_sole")
        pose = self.T_world_odom.actInv(pin.SE3(site.xmat.reshape(3, 3).copy(), site.xpos.copy()))
        return FootPose(float(pose.translation[0]), float(pose.translation[1]),
                        yaw_of(pose.rotation), float(pose.translation[2]))

    def torso_in_odom(self) -> np.ndarray:
        gt = self.sim.ground_truth()
        w, x, y, z = gt.quaternion_wxyz
        pose = self.T_world_odom.actInv(pin.SE3(pin.Quaternion(w, x, y, z).toRotationMatrix(),
                                                gt.position))
        return np.array([pose.translation[0], pose.translation[1], yaw_of(pose.rotation)])

    # ----- running --------------------------------------------------------------------------

    def step(self) -> TickOutput:
        """One control tick: sensors -> controller -> command -> physics; measure."""
        sensors = self.sensors()
        start = time.perf_counter()
        out = self.controller.tick(sensors)
        self.record.tick_seconds.append(time.perf_counter() - start)
        self.sim.apply_command(list(out.names), out.positions, out.stiffness)
        self.sim.step()
        self._measure(out, sensors)
        return out

    def run(self, duration: float, until: Callable[[TickOutput], bool] | None = None
            ) -> WalkRecord:
        """Step for ``duration`` s of sim time (or until ``until(out)`` or a fall)."""
        end = self.sim.time + duration
        while self.sim.time < end - 1e-9:
            out = self.step()
            if self.record.fell or (until is not None and until(out)):
                break
        return self.record

    def walk_plan(self, steps: list[Footstep], timeout: float = 60.0) -> WalkRecord:
        """Execute a footstep plan (walking frame) from standing; wait until standing again."""
        reason = self.controller.set_plan(steps, self.sim.time)
        if reason:
            raise ValueError(reason)
        self._plan = list(steps)
        self._last_done = 0
        self.run(0.05)
        return self.run(timeout, until=lambda out: out.status.phase == PHASE_STANDING)

    def settle(self, duration: float = 1.5) -> WalkRecord:
        return self.run(duration)

    def _measure(self, out: TickOutput, sensors: Sensors) -> None:
        r = self.record
        status = out.status
        r.times.append(self.sim.time)
        r.torso_truth.append(self.torso_in_odom())
        torso = getattr(self.controller, "odom_torso", None)
        if torso is not None:
            r.torso_odometry.append(np.array([torso.translation[0], torso.translation[1],
                                              yaw_of(torso.rotation)]))
        r.com_estimate.append(np.array(status.com))
        com_world = self.sim.data.subtree_com[self.sim.base_body]
        r.com_truth.append(self.T_world_odom.actInv(com_world.copy()))
        r.zmp_reference.append(np.array(status.zmp_reference))
        r.zmp_measured.append(np.array(status.zmp_measured))
        r.phases.append(status.phase)
        if status.phase == PHASE_FALLEN or self.sim.fallen():
            if not r.fell:
                r.fell, r.fall_time = True, self.sim.time
        if status.phase == PHASE_SINGLE_SUPPORT:
            r.single_support_ticks += 1
            stance = "l" if status.support == SUPPORT_LEFT else "r"
            inside_stance, inside_support = self._cop_inside(stance)
            r.cop_inside_ticks += inside_stance
            r.cop_in_support_ticks += inside_support
        if status.steps_done > self._last_done and self._plan:
            for index in range(self._last_done, min(status.steps_done, len(self._plan))):
                step = self._plan[index]
                r.landings.append(Landing(index, step.side, step.pose, self.sole_in_odom(
                    step.side)))
            self._last_done = status.steps_done

    def _cop_inside(self, stance: str) -> tuple[bool, bool]:
        """Is the CoP of both feet (FSRs, ground-truth sole poses) inside (the stance sole,
        the support polygon)? The support polygon is the convex hull of the soles with at
        least ``TOUCHDOWN_FORCE`` on their FSRs, the stance sole always among them."""
        pressure = self.sim.foot_pressure()
        total = pressure.left_total + pressure.right_total
        if total < 1.0:
            return False, False
        points, corners = [], []
        for side, force, cop in (("l", pressure.left_total, pressure.left_cop),
                                 ("r", pressure.right_total, pressure.right_cop)):
            site = self.sim.data.site(f"{side}_sole")
            rotation = site.xmat.reshape(3, 3)[:2, :2]
            points.append(force * (site.xpos[:2] + rotation @ cop))
            if side == stance or force >= TOUCHDOWN_FORCE:
                (x0, x1), (y0, y1) = SOLE_X_RANGE, sole_y_range(side)
                local = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
                corners.append(site.xpos[:2] + local @ rotation.T)
        cop_world = sum(points) / total
        site = self.sim.data.site(f"{stance}_sole")
        local = site.xmat.reshape(3, 3)[:2, :2].T @ (cop_world - site.xpos[:2])
        (x0, x1), (y0, y1) = SOLE_X_RANGE, sole_y_range(stance)
        inside_stance = bool(x0 <= local[0] <= x1 and y0 <= local[1] <= y1)
        if inside_stance or len(corners) == 1:
            return inside_stance, inside_stance
        hull = ConvexHull(np.vstack(corners))
        return False, bool(np.all(hull.equations[:, :2] @ cop_world + hull.equations[:, 2]
                                  <= 1e-9))
