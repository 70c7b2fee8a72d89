"""The NAO in MuJoCo: position servos with NAOqi-like stiffness, stepping, ground truth.

One :class:`NaoSimulation` owns the compiled model (robot scene + world geoms) and its data.
Time advances in control ticks: :meth:`step` runs ``control_period / timestep`` physics steps
(2 ms each by default) with the targets of the last accepted command.

Servo law (MuJoCo position actuator, per joint i)::

    tau_i = clip(s_i * kp_i * (q*_i - q_i) - s_i * kv_i * qdot_i, -tau_max_i, tau_max_i)

``s_i`` in [0, 1] is the NAOqi stiffness, ``kp_i``, ``kv_i`` and ``tau_max_i`` come from the
MJCF (see ``nao_description/models/nao/README.md``). MuJoCo has no joint velocity limit, so the
commanded target moves toward q* at most ``v_max_i * control_period`` per tick (the joint table
of ``nao_description.joints``), as the NAO's DCM interpolates commands.

RHipYawPitch has no motor: an equality constraint keeps it equal to LHipYawPitch; a command
for RHipYawPitch is used only when the same command has no LHipYawPitch ("LHipYawPitch takes
priority", Aldebaran).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from nao_description.joints import ACTUATED_JOINT_NAMES, JOINT_NAMES, JOINTS_BY_NAME
from nao_description.resources import scene_path
from nao_sim.params import SimParams
from nao_sim.sensors import (
    DepthSensor,
    FootPressureSensor,
    ImuReading,
    ImuSensor,
    PressureReading,
)
from nao_sim.world import World, add_to_spec, load_world

MIMIC_JOINTS = {"RHipYawPitch": "LHipYawPitch"}
DEPTH_STREAM = 1  # seeds the depth noise of a tick as (seed, DEPTH_STREAM, tick)
MAX_COMMAND_PLANS = 64  # distinct joint-name lists remembered by apply_command


@dataclass(frozen=True)
class CommandResult:
    """Outcome of :meth:`NaoSimulation.apply_command`."""

    accepted: bool
    clipped: bool = False
    error: str = ""


@dataclass(frozen=True)
class _CommandPlan:
    """Command entries ``source`` (indices into the name list) drive actuators ``actuator``."""

    source: np.ndarray
    actuator: np.ndarray


@dataclass(frozen=True)
class GroundTruth:
    """Torso (``base_link``) state in the world frame."""

    position: np.ndarray  # (3,) m
    quaternion_wxyz: np.ndarray  # (4,)
    linear_velocity: np.ndarray  # (3,) m/s, in base_link
    angular_velocity: np.ndarray  # (3,) rad/s, in base_link


class NaoSimulation:
    """MuJoCo NAO H25 with its world. Not thread-safe: call from one thread."""

    def __init__(self, params: SimParams | None = None) -> None:
        self.params = params or SimParams()
        self.params.validate()
        self.model: mujoco.MjModel | None = None
        self.data: mujoco.MjData | None = None
        self.world: World | None = None
        self.tick = 0
        self.reset()

    # --- set-up ---------------------------------------------------------------------------
    def reset(self, world: str | None = None, keyframe: str | None = None,
              base_pose: tuple[float, float, float] | None = None, seed: int | None = None,
              start_tick: int = 0) -> None:
        """Rebuild the scene and start over at tick 0.

        Args:
            world: world name or path (default: keep the current one).
            keyframe: initial posture (MJCF keyframe name; default: ``params.keyframe``).
            base_pose: (x [m], y [m], yaw [rad]) of the robot on the floor (default: the
                world's spawn pose).
            seed: noise seed (default: ``params.seed``).
            start_tick: tick number to continue from (sim time never needs to run backwards).

        Raises:
            WorldError, ValueError: unknown world or keyframe; the old scene is kept then.
        """
        new_world = load_world(world) if world else (self.world or load_world(self.params.world))
        spec = mujoco.MjSpec.from_file(str(scene_path()))
        add_to_spec(spec, new_world)
        model = spec.compile()
        model.opt.timestep = self.params.timestep
        # MuJoCo resets the data to qpos0 by itself when a state goes NaN or huge (a silent
        # teleport to the world's origin); the node's own reset (the world's spawn, a gap in
        # sim time the controllers see) needs the NaN kept
        model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET
        key_name = keyframe or self.params.keyframe
        key_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, key_name)
        if key_id < 0:
            keys = [model.key(i).name for i in range(model.nkey)]
            raise ValueError(f"unknown keyframe '{key_name}' (known: {', '.join(keys)})")
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, key_id)
        x, y, yaw = base_pose if base_pose is not None else new_world.spawn
        data.qpos[0:2] = (x, y)
        data.qpos[3:7] = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
        mujoco.mj_forward(model, data)

        self.model, self.data, self.world = model, data, new_world
        self.seed = self.params.seed if seed is None else int(seed)
        self.rng = np.random.default_rng(self.seed)
        self.tick = start_tick
        self._index_model()
        self.targets = data.ctrl.copy()
        self.stiffness = np.ones(model.nu)
        self._apply_stiffness()
        noise = self.params.noise
        self.encoder_offsets = self.rng.normal(0.0, noise.joint_offset_std, len(JOINT_NAMES)) \
            if noise.joint_offset_std > 0 else np.zeros(len(JOINT_NAMES))
        self.depth = DepthSensor(model, self.params.depth, noise.depth_std)
        self._spare_data: list[mujoco.MjData] = []
        self._imu = ImuSensor(model, noise)
        self._foot_pressure = FootPressureSensor(model, noise)
        self._contact_log: list[np.ndarray] = []

    def _index_model(self) -> None:
        m = self.model
        self.joint_qpos = np.array([m.joint(n).qposadr[0] for n in JOINT_NAMES])
        self.joint_dof = np.array([m.joint(n).dofadr[0] for n in JOINT_NAMES])
        self.actuator_of = {n: m.actuator(n).id for n in ACTUATED_JOINT_NAMES}
        act_joints = [m.actuator(n).trnid[0] for n in ACTUATED_JOINT_NAMES]
        self.ctrl_range = m.actuator_ctrlrange.copy()
        self.joint_range = m.jnt_range[act_joints].copy()
        self.max_speed = np.array([JOINTS_BY_NAME[n].velocity for n in ACTUATED_JOINT_NAMES])
        self.kp = m.actuator_gainprm[:, 0].copy()
        self.kv = -m.actuator_biasprm[:, 2].copy()
        self.base_body = m.body("base_link").id
        self.geom_names = [m.geom(g).name or f"body:{m.body(m.geom_bodyid[g]).name}"
                           for g in range(m.ngeom)]
        self._command_plans: dict[tuple[str, ...], _CommandPlan | str] = {}
        self.robot_bodies = {self.base_body} | {
            b for b in range(m.nbody) if m.body_rootid[b] == self.base_body}

    def _apply_stiffness(self) -> None:
        m = self.model
        m.actuator_gainprm[:, 0] = self.kp * self.stiffness
        m.actuator_biasprm[:, 1] = -self.kp * self.stiffness
        m.actuator_biasprm[:, 2] = -self.kv * self.stiffness

    # --- commands ---------------------------------------------------------------------------
    def apply_command(self, names: list[str], positions: np.ndarray,
                      stiffness: np.ndarray | None = None) -> CommandResult:
        """Set new targets [rad] (and stiffness in [0, 1]) for the named joints.

        Rejected (nothing changes): unknown joint names, duplicated names, arrays whose lengths
        differ from ``names``, non-finite values. Clipped (applied, reported): targets outside
        the joint limits, stiffness outside [0, 1].
        """
        positions = np.asarray(positions, dtype=float)
        if len(positions) != len(names):
            return CommandResult(False, error=f"{len(names)} names but {len(positions)} positions")
        if stiffness is not None and len(stiffness) not in (0, len(names)):
            return CommandResult(False, error=f"{len(names)} names but {len(stiffness)} stiffness")
        plan = self._command_plan(tuple(names))
        if isinstance(plan, str):
            return CommandResult(False, error=plan)
        stiffness = None if stiffness is None or len(stiffness) == 0 else np.asarray(
            stiffness, dtype=float)
        if not np.all(np.isfinite(positions)) or (
                stiffness is not None and not np.all(np.isfinite(stiffness))):
            return CommandResult(False, error="non-finite position or stiffness")
        requested = positions[plan.source]
        low, high = self.ctrl_range[plan.actuator].T
        target = np.minimum(np.maximum(requested, low), high)
        clipped = bool(np.any(target != requested))
        new_targets = self.targets.copy()
        new_targets[plan.actuator] = target
        new_stiffness = self.stiffness.copy()
        if stiffness is not None:
            requested = stiffness[plan.source]
            limited = np.minimum(np.maximum(requested, 0.0), 1.0)
            clipped |= bool(np.any(limited != requested))
            new_stiffness[plan.actuator] = limited
        self.targets = new_targets
        if not np.array_equal(new_stiffness, self.stiffness):
            self.stiffness = new_stiffness
            self._apply_stiffness()
        return CommandResult(True, clipped, "target or stiffness clipped to limits" if clipped
                             else "")

    def _command_plan(self, names: tuple[str, ...]) -> _CommandPlan | str:
        """Where each named joint's value goes (or why the names are rejected), cached per
        name list: controllers send the same names every tick."""
        plan = self._command_plans.get(names)
        if plan is not None:
            return plan
        if len(set(names)) != len(names):
            plan = "duplicate joint names"
        elif unknown := [n for n in names if n not in JOINTS_BY_NAME]:
            plan = f"unknown joint names {unknown[:3]}"
        else:
            source, actuator = [], []
            for i, name in enumerate(names):
                if name in MIMIC_JOINTS:
                    if MIMIC_JOINTS[name] in names:
                        continue
                    name = MIMIC_JOINTS[name]
                source.append(i)
                actuator.append(self.actuator_of[name])
            plan = _CommandPlan(np.array(source, dtype=int), np.array(actuator, dtype=int))
        if len(self._command_plans) >= MAX_COMMAND_PLANS:
            self._command_plans.clear()
        self._command_plans[names] = plan
        return plan

    # --- time -------------------------------------------------------------------------------
    @property
    def time(self) -> float:
        """Sim time of the current tick [s]."""
        return self.tick * self.params.control_period

    def step(self) -> None:
        """Advance one control period: move the servo set points toward the targets within
        the speed limits, then run the physics substeps.

        ``mj_step`` integrates after its forward pass, so the sensors (IMU, FSRs), actuator
        forces, contacts and body poses it leaves are those of the state one substep (2 ms)
        before the new qpos/qvel that joint_states and ground truth report. That is kept on
        purpose: an ``mj_forward`` after the substeps makes them all of one instant without
        changing the trajectory, but the walk is tuned on these readings, and with the fresh
        ones it fell more often in /cmd_vel walking at 0.32 m/s (7 of 30 start times, against
        3 of 30) and its landings and ZMP tracking got slightly worse (2026-12-17). A real
        NAO's readings are older still: they come once per motion cycle (V6 with LoLA: 12 ms,
        B-Human's `naoMotionCycleTime`; NAOqi's DCM: 10 ms)."""
        d = self.data
        max_delta = self.max_speed * self.params.control_period
        d.ctrl[:] = d.ctrl + np.clip(self.targets - d.ctrl, -max_delta, max_delta)
        mujoco.mj_step(self.model, d, nstep=self.params.substeps)
        self.tick += 1
        if d.ncon:
            self._contact_log.append(d.contact.geom[:d.ncon].copy())
            if len(self._contact_log) > 200:  # nobody asks (no status): keep the distinct pairs
                self._contact_log = [np.unique(np.concatenate(self._contact_log), axis=0)]

    # --- readings ---------------------------------------------------------------------------
    def joint_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(positions [rad], velocities [rad/s], efforts [N m]) in ``JOINT_NAMES`` order, with
        the encoder offsets and noise of ``params.noise``."""
        d = self.data
        q = d.qpos[self.joint_qpos] + self.encoder_offsets
        std = self.params.noise.joint_position_std
        if std > 0:
            q = q + self.rng.normal(0.0, std, q.shape)
        return q, d.qvel[self.joint_dof].copy(), d.qfrc_actuator[self.joint_dof].copy()

    def imu(self) -> ImuReading:
        return self._imu.read(self.data, self.rng)

    def foot_pressure(self) -> PressureReading:
        return self._foot_pressure.read(self.data, self.rng)

    def depth_points(self) -> np.ndarray:
        """(N, 3) float32 points [m] in ``CameraDepth_optical_frame`` (see :meth:`depth_frame`)."""
        return self.depth_frame()()

    def depth_frame(self) -> Callable[[], np.ndarray]:
        """The depth frame of the current tick as a deferred computation: it casts on a copy
        of the current state, so it may run in another thread while the simulation steps on.

        The range noise comes from a generator seeded with (seed, tick), not from ``rng``: a
        frame depends only on the seed and the state, whether or not earlier frames were cast
        (the node skips frames nobody subscribes to), and the other sensors' noise streams do
        not depend on it."""
        spares = self._spare_data  # copies of the state to cast on (allocating one: ~1 ms)
        data = spares.pop() if spares else mujoco.MjData(self.model)
        mujoco.mj_copyData(data, self.model, self.data)
        rng = np.random.default_rng((self.seed, DEPTH_STREAM, self.tick))
        depth = self.depth

        def cast() -> np.ndarray:
            try:
                return depth.cast(data, rng)
            finally:
                spares.append(data)

        return cast

    def check_camera(self, name: str, width: int, height: int) -> None:
        """Raise ValueError unless ``name`` is a camera of the model and ``width`` x
        ``height`` [px] fits its offscreen buffer (MuJoCo's renderer refuses larger images)."""
        model = self.model
        try:
            model.camera(name)
        except KeyError:
            names = [model.camera(i).name for i in range(model.ncam)]
            raise ValueError(f"camera.name '{name}' is not a camera of the model "
                             f"(known: {', '.join(names)})") from None
        limit = (model.vis.global_.offwidth, model.vis.global_.offheight)
        if not (0 < width <= limit[0] and 0 < height <= limit[1]):
            raise ValueError(f"camera.width x camera.height {width} x {height} must fit the "
                             f"offscreen buffer {limit[0]} x {limit[1]}")

    def ground_truth(self) -> GroundTruth:
        d = self.data
        quat = d.qpos[3:7].copy()
        rotation = np.zeros(9)
        mujoco.mju_quat2Mat(rotation, quat)
        world_to_base = rotation.reshape(3, 3).T
        return GroundTruth(d.qpos[0:3].copy(), quat, world_to_base @ d.qvel[0:3],
                           d.qvel[3:6].copy())

    def torso_tilt(self) -> float:
        """Angle between the torso's z axis and the world's vertical [rad]."""
        z_axis_z = self.data.xmat[self.base_body].reshape(3, 3)[2, 2]
        return math.acos(min(max(z_axis_z, -1.0), 1.0))

    def fallen(self) -> bool:
        return (math.degrees(self.torso_tilt()) > self.params.fall_tilt
                or self.data.qpos[2] < self.params.fall_height)

    def contacts(self) -> list[str]:
        """Active contacts as ``geom_a|geom_b`` (unnamed geoms as ``body:<name>``)."""
        d, names = self.data, self.geom_names
        return [f"{names[g1]}|{names[g2]}" for g1, g2 in d.contact.geom[:d.ncon]]

    def contacts_since_last_call(self) -> list[str]:
        """Distinct contact pairs (``geom_a|geom_b``, sorted) active after any control tick
        since the previous call (or the reset); the current contacts are always included.

        A status published at 10 Hz reports every pair of the ticks in between, so a brief
        touch (a hand brushing a door frame for 30 ms) is not missed.
        """
        d, names = self.data, self.geom_names
        log = self._contact_log + [d.contact.geom[:d.ncon]]
        self._contact_log = []
        pairs = np.unique(np.concatenate(log), axis=0) if any(len(a) for a in log) else []
        return sorted(f"{names[g1]}|{names[g2]}" for g1, g2 in pairs)

    def has_nan(self) -> bool:
        """Whether the state diverged: a NaN, an infinity, or a value beyond MuJoCo's
        ``mjMAXVAL`` (1e10) in qpos or qvel, what MuJoCo's own (disabled) auto-reset tests."""
        d = self.data
        return not (np.all(np.abs(d.qpos) <= mujoco.mjMAXVAL)
                    and np.all(np.abs(d.qvel) <= mujoco.mjMAXVAL))  # False for NaN too
