"""The simulated NAO standing, its sensors against the physics, determinism, bad commands."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from nao_description.joints import ACTUATED_JOINT_NAMES, JOINT_NAMES
from nao_sim.params import NoiseParams, SimParams
from nao_sim.simulation import NaoSimulation
from nao_sim.world import WorldError

GRAVITY = 9.81
SOLE_X = (-0.055, 0.101)  # sole outline of the left foot in l_sole [m] (mirrored for the right)
SOLE_Y = (-0.039, 0.052)


@pytest.fixture(scope="module")
def standing():
    """30 s of standing in `empty`, sampled every tick."""
    sim = NaoSimulation(SimParams())
    m, d = sim.model, sim.data
    soles = [m.site("l_sole").id, m.site("r_sole").id]
    samples = {"z": [], "soles": [], "imu": [], "fsr": [], "fallen": []}
    for _ in range(3000):
        sim.step()
        samples["z"].append(d.qpos[2])
        samples["soles"].append(d.site_xpos[soles].copy())
        samples["imu"].append(sim.imu())
        samples["fsr"].append(sim.foot_pressure())
        samples["fallen"].append(sim.fallen())
    return sim, samples


def test_standing_30_s_is_steady(standing):
    sim, samples = standing
    z = np.array(samples["z"])
    assert not any(samples["fallen"])
    assert z.max() - z.min() < 0.005, f"torso height varied by {z.max() - z.min():.4f} m"
    soles = np.array(samples["soles"])
    slip = np.linalg.norm(soles - soles[0], axis=2).max()
    assert slip < 0.002, f"feet slipped {slip * 1e3:.2f} mm"


def test_imu_reads_gravity_within_noise(standing):
    _, samples = standing
    accel = np.array([r.linear_acceleration for r in samples["imu"]])
    gyro = np.array([r.angular_velocity for r in samples["imu"]])
    noise = NoiseParams()
    assert np.all(np.abs(np.linalg.norm(accel, axis=1) - GRAVITY) < 5 * max(noise.accel_std))
    assert abs(np.linalg.norm(accel.mean(axis=0)) - GRAVITY) < 0.05
    assert np.all(np.abs(gyro.mean(axis=0)) < 0.002)
    # the measured noise is the configured one (within 20%)
    assert np.allclose(accel[100:].std(axis=0), noise.accel_std, rtol=0.2)


def test_fsr_total_is_the_weight_and_cop_is_under_the_feet(standing):
    sim, samples = standing
    weight = mujoco.mj_getTotalmass(sim.model) * GRAVITY
    totals = np.array([r.left_total + r.right_total for r in samples["fsr"][100:]])
    assert np.all(np.abs(totals - weight) < 0.05 * weight)
    for reading in samples["fsr"][100:]:
        for cop, sign in ((reading.left_cop, 1.0), (reading.right_cop, -1.0)):
            assert SOLE_X[0] < cop[0] < SOLE_X[1]
            assert SOLE_Y[0] < sign * cop[1] < SOLE_Y[1]


def _box_sdf(points: np.ndarray, centre: np.ndarray, half: np.ndarray) -> np.ndarray:
    q = np.abs(points - centre) - half
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
    inside = np.minimum(q.max(axis=1), 0.0)
    return outside + inside


def test_depth_points_land_on_a_known_box(tmp_path):
    world = tmp_path / "box.yaml"
    world.write_text("name: box\ngeoms:\n  - {name: box, type: box, pos: [0.9, 0.0, 0.3], "
                     "size: [0.1, 0.4, 0.3]}\n")
    sim = NaoSimulation(SimParams(world=str(world)))
    for _ in range(20):
        sim.step()
    points = sim.depth_points().astype(float)
    site = sim.model.site("CameraDepth_optical_frame").id
    world_points = points @ sim.data.site_xmat[site].reshape(3, 3).T + sim.data.site_xpos[site]
    on_box = np.abs(_box_sdf(world_points, np.array([0.9, 0.0, 0.3]),
                             np.array([0.1, 0.4, 0.3]))) < 0.01
    # range noise grows with range^2 (structured light): far floor points may sit a little off
    # the plane; allow 5 standard deviations of it along the ray's vertical component
    ranges = np.linalg.norm(points, axis=1)
    ray_z = np.abs(world_points[:, 2] - sim.data.site_xpos[site][2]) / ranges
    floor_tolerance = 0.01 + 5 * sim.params.noise.depth_std * ranges**2 * ray_z
    on_floor = np.abs(world_points[:, 2]) < floor_tolerance
    robot = world_points[:, 0] < 0.2  # its own feet and legs, below the head
    assert len(points) > 1000
    assert np.all(on_box | on_floor | robot), "depth points off every known surface"
    assert on_box.sum() > 0.3 * len(points)


def test_same_seed_and_commands_give_identical_readings():
    def run(seed: int):
        sim = NaoSimulation(SimParams(seed=seed))
        rng = np.random.default_rng(7)
        readings = []
        for _ in range(200):
            q = sim.targets + rng.normal(0.0, 0.02, sim.model.nu)
            sim.apply_command(list(ACTUATED_JOINT_NAMES), q)
            sim.step()
            readings.append(np.concatenate([*sim.joint_state(), sim.imu().linear_acceleration,
                                            sim.foot_pressure().left]))
        return np.array(readings)

    assert np.array_equal(run(3), run(3))
    assert not np.array_equal(run(3), run(4))


def test_a_nan_in_the_physics_is_kept_for_the_node_to_see():
    """MuJoCo's own auto-reset (to qpos0, the world's origin) is off: a diverged state stays
    visible to ``has_nan``, and the node's reset puts the robot back on the world's spawn."""
    sim = NaoSimulation(SimParams(mode="fast", world="office"))
    spawn = sim.data.qpos[:2].copy()
    sim.step()
    sim.data.qvel[6] = np.nan
    sim.step()
    assert sim.has_nan()
    sim.reset(start_tick=sim.tick + 200)  # what the node does
    assert not sim.has_nan() and np.allclose(sim.data.qpos[:2], spawn)
    sim.data.qvel[0] = 1e12  # huge but finite: diverged too (MuJoCo's mjMAXVAL)
    assert sim.has_nan()


def test_bad_commands_never_reach_the_physics():
    sim = NaoSimulation(SimParams(mode="fast"))
    rng = np.random.default_rng(0)
    names = list(JOINT_NAMES) + ["Foo", "LHand ", ""]
    rejected = clipped = 0
    for _ in range(400):
        chosen = list(rng.choice(names, size=rng.integers(0, 8), replace=True))
        values = rng.normal(0.0, 5.0, max(0, len(chosen) + rng.integers(-1, 2)))
        values[rng.random(values.shape) < 0.1] = rng.choice([np.nan, np.inf, -np.inf])
        stiffness = rng.normal(0.5, 1.0, len(chosen)) if rng.random() < 0.5 else []
        result = sim.apply_command(chosen, values, stiffness)
        rejected += not result.accepted
        clipped += result.clipped
        if result.accepted:
            assert result.error == "" or "clipped" in result.error
        else:
            assert result.error
        sim.step()
        assert not sim.has_nan()
        low, high = sim.ctrl_range.T
        assert np.all((sim.targets >= low) & (sim.targets <= high))
        assert np.all((sim.stiffness >= 0) & (sim.stiffness <= 1))
    assert rejected > 100 and clipped > 10


def test_hip_yaw_pitch_is_one_motor():
    sim = NaoSimulation(SimParams())
    hyp = sim.actuator_of["LHipYawPitch"]
    sim.apply_command(["LHipYawPitch", "RHipYawPitch"], [-0.3, 0.2])  # left has priority
    assert sim.targets[hyp] == -0.3
    for _ in range(100):
        sim.step()
    q = dict(zip(JOINT_NAMES, sim.joint_state()[0], strict=True))
    # the servo lags under the standing load (the feet resist twisting), but both sides move
    # together: one motor, an equality constraint
    assert q["LHipYawPitch"] < -0.15
    assert q["RHipYawPitch"] == pytest.approx(q["LHipYawPitch"], abs=1e-3)
    sim.apply_command(["RHipYawPitch"], [-0.1])  # alone, it drives the shared motor
    assert sim.targets[hyp] == -0.1


def test_stiffness_zero_makes_the_robot_collapse():
    sim = NaoSimulation(SimParams())
    sim.apply_command(list(ACTUATED_JOINT_NAMES), sim.targets, np.zeros(sim.model.nu))
    for _ in range(300):
        sim.step()
    assert sim.fallen() or sim.data.qpos[2] < 0.25


def test_fsrs_feel_a_bar_under_the_middle_of_the_sole(tmp_path):
    """Standing on two bars, one under the heels, one under the middle of the soles (between
    the FSRs' corners): the FSRs carry the robot's weight, as load cells under a stiff sole
    plate do, and each foot's CoP lies between the bars."""
    world = tmp_path / "bars.yaml"
    world.write_text(
        "name: bars\ngeoms:\n"
        "  - {name: heel_bar, type: box, pos: [-0.04, 0.0, 0.005], size: [0.01, 0.3, 0.005]}\n"
        "  - {name: mid_bar, type: box, pos: [0.015, 0.0, 0.005], size: [0.01, 0.3, 0.005]}\n")
    sim = NaoSimulation(SimParams(world=str(world)))
    sim.data.qpos[2] += 0.012  # the feet 2 mm above the bars, which are 1 cm high
    mujoco.mj_forward(sim.model, sim.data)
    totals, cops = [], []
    for tick in range(300):
        sim.step()
        if tick >= 200:
            reading = sim.foot_pressure()
            totals.append(reading.left_total + reading.right_total)
            cops.append((reading.left_cop[0], reading.right_cop[0]))
    assert not sim.fallen()
    assert {"heel_bar|l_foot", "mid_bar|l_foot", "heel_bar|r_foot", "mid_bar|r_foot"} <= set(
        sim.contacts())
    weight = mujoco.mj_getTotalmass(sim.model) * GRAVITY
    assert np.mean(totals) == pytest.approx(weight, rel=0.1)  # the corner boxes read 11 N
    # bars at x in [-0.05, -0.03] and [0.005, 0.025]; the rear FSRs sit at x = -0.03
    cops = np.array(cops)
    assert -0.0305 < cops.min() and cops.max() < 0.03, (cops.min(), cops.max())  # FSR noise


def test_a_contact_between_the_feet_is_offered_to_both():
    sim = NaoSimulation(SimParams())
    left, right, floor = (sim.model.geom(name).id for name in ("l_foot", "r_foot", "floor"))
    sensor = sim._foot_pressure
    # the foot whose sole the contact touches keeps it (the other one's sole test drops it)
    assert sensor._foot_contacts([[left, right], [floor, right], [floor, floor]]) == [
        (0, 0), (0, 1), (1, 1)]


def test_a_sideways_push_between_the_feet_is_no_load():
    """Hips rolled inward (ankles the other way, soles level): the feet press on each other's
    sides at the floor. That contact lies in both sole planes, but its normal is horizontal:
    the FSRs read only what the floor carries."""
    quiet = NoiseParams(gyro_std=(0.0, 0.0, 0.0), accel_std=(0.0, 0.0, 0.0), orientation_std=0.0,
                        fsr_std=0.0, depth_std=0.0)
    sim = NaoSimulation(SimParams(noise=quiet))
    for _ in range(30):
        sim.step()
    m, d = sim.model, sim.data
    for joint, sign in (("LHipRoll", -1), ("RHipRoll", 1), ("LAnkleRoll", 1), ("RAnkleRoll", -1)):
        d.qpos[m.jnt_qposadr[m.joint(joint).id]] += sign * 0.07
    mujoco.mj_forward(m, d)
    feet = {m.geom("l_foot").id: 0, m.geom("r_foot").id: 1}
    force, between, floor = np.zeros(6), 0.0, [0.0, 0.0]
    for i, (g1, g2) in enumerate(d.contact.geom[:d.ncon]):
        mujoco.mj_contactForce(m, d, i, force)
        if g1 in feet and g2 in feet:
            between += force[0]
        else:
            floor[feet.get(g1, feet.get(g2))] += force[0]
    assert between > 1.0  # they do press on each other
    reading = sim.foot_pressure()
    assert (reading.left_total, reading.right_total) == pytest.approx(floor, abs=1e-9)


def test_reset_switches_world_and_pose_and_keeps_time():
    sim = NaoSimulation(SimParams())
    for _ in range(10):
        sim.step()
    sim.reset(world="clutter", base_pose=(0.5, 0.2, 0.3), start_tick=sim.tick)
    assert sim.world.name == "clutter" and sim.tick == 10
    truth = sim.ground_truth()
    assert truth.position[:2] == pytest.approx([0.5, 0.2])
    yaw = 2 * math.atan2(truth.quaternion_wxyz[3], truth.quaternion_wxyz[0])
    assert yaw == pytest.approx(0.3)
    assert sim.model.geom("bar_2cm").id >= 0
    with pytest.raises(WorldError):
        sim.reset(world="moon")
    with pytest.raises(ValueError, match="keyframe"):
        sim.reset(keyframe="dance")
    assert sim.world.name == "clutter"


def test_camera_image_matches_its_camera_info():
    """The top camera renders a real picture, and its camera_info is the pinhole model of the
    MJCF camera (a floor point ahead projects below the image centre)."""
    from nao_sim.conversions import camera_info_to_msg, stamp_from_ns

    sim = NaoSimulation(SimParams())
    renderer = mujoco.Renderer(sim.model, 240, 320)
    renderer.update_scene(sim.data, camera="CameraTop")
    rgb = renderer.render()
    renderer.close()
    assert rgb.shape == (240, 320, 3) and rgb.std() > 5
    fov_y = float(sim.model.cam_fovy[sim.model.camera("CameraTop").id])
    info = camera_info_to_msg(320, 240, fov_y, stamp_from_ns(0), "CameraTop_optical_frame")
    f, cx, cy = info.k[0], info.k[2], info.k[5]
    assert (cx, cy) == (159.5, 119.5)  # pixel centres are integers
    assert f == pytest.approx(120 / math.tan(math.radians(fov_y) / 2))
    # project the floor point 1 m ahead of the camera and check it lies below the centre row
    site = sim.model.site("CameraTop_optical_frame").id
    point = sim.data.site_xpos[site] + np.array([1.0, 0.0, -sim.data.site_xpos[site][2]])
    p_cam = sim.data.site_xmat[site].reshape(3, 3).T @ (point - sim.data.site_xpos[site])
    v = f * p_cam[1] / p_cam[2] + cy
    assert p_cam[2] > 0 and v > cy


def test_contacts_since_last_call_keep_a_brief_touch():
    sim = NaoSimulation(SimParams())
    for _ in range(3):
        sim.step()
    standing = sim.contacts()
    assert standing and all("floor" in pair for pair in standing)
    # lift the robot off the floor: no contact now, but the last call saw the ticks before
    sim.data.qpos[2] += 0.5
    mujoco.mj_forward(sim.model, sim.data)
    assert sim.contacts() == []
    touched = sim.contacts_since_last_call()
    assert set(standing) <= set(touched) and touched == sorted(set(touched))
    assert sim.contacts_since_last_call() == []  # nothing touched since


def test_camera_settings_the_renderer_would_refuse_are_found_at_start():
    sim = NaoSimulation(SimParams())
    sim.check_camera("CameraTop", 640, 480)
    with pytest.raises(ValueError, match="not a camera of the model"):
        sim.check_camera("CameraSide", 320, 240)
    with pytest.raises(ValueError, match="must fit the offscreen buffer 640 x 480"):
        sim.check_camera("CameraTop", 1280, 960)
