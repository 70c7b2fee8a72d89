"""Mission files and run reports (no rclpy).

A mission names a system file, a world and either a ``duration`` of sim time (the robot just
runs) or a list of ``steps`` done in order::

    steps:
      - stand: 2.0                  # s of sim time
      - walk:                       # an ExecuteFootsteps goal
          course: [{forward: 1.2}, {turn: 90}, {forward: 0.8}]   # m, deg (left positive)
          # or waypoints: [[1.2, 0.0], [1.2, 0.8, 90]]          # odom frame: m, m[, deg]
          speed: 0.1                # m/s, optional (default: the walking limit)
          turn_speed: 20            # deg/s, optional (default: the walking limit)
      - goto:                       # plan with /plan_footsteps, walk the plan
          pose: [2.4, 1.6, -90]     # map frame: x [m], y [m], yaw [deg] of the feet centre
          planner: arastar          # astar | weighted_astar | arastar
          time_limit: 5.0           # s of planning, optional
      - stand: 2.0

A course starts where the previous walk's course ended (the first one at the odom origin,
the feet where the walking controller started); a goto plans from the feet where they are
(:mod:`nao_bringup.mission_goto`), so walks come before gotos. Running a mission (see
:mod:`nao_bringup.orchestrator.mission`) leaves a run folder::

    runs/<YYYYmmdd-HHMMSS>/
      mission.yaml   the mission as run
      bag/           rosbag2 bag (MCAP) of every topic, stamped with sim time
      logs/          one log file per node, and the orchestrator's
      scene.png      the final state, rendered offscreen
      path.png       walks: planned footsteps and path, ground truth, leg odometry (x-y; in
                     map with the world's obstacles when the mission has gotos)
      zmp_com.png    walks: ZMP reference, measured ZMP (CoP) and CoM against time
      report.md      real-time factor, fallen or not, walk and goto results (plan numbers),
                     obstacle contacts, topics and message counts
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from importlib.resources import files
from pathlib import Path
from typing import Any

import yaml

from nao_bringup.mission_course import (
    MIN_AMOUNT,
    CourseError,
    Pose2D,
    Segment,
    course_end,
    course_length,
    course_plan,
    feet_after,
    feet_pose,
    parse_course,
    parse_waypoints,
    waypoints_to_course,
)
from nao_bringup.mission_goto import (
    PLANNER_NODE,
    GotoError,
    GotoStep,
    PlanningInfo,
    body_path_length,
    parse_goto,
    plan_in_odom,
)
from nao_bringup.report.walk_analysis import WalkMetrics, compose, inverse
from nao_bringup.yaml_errors import yaml_problem
from nao_walking.footsteps import FootPose, Footstep
from nao_walking.gait import nominal_feet
from nao_walking.params import WalkParams

MISSION_KEYS = {"name", "description", "system", "world", "duration", "timeout", "record",
                "render", "steps"}
WALK_KEYS = {"course", "waypoints", "speed", "turn_speed"}
PLOTS = {"path.png": "path walked: planned, ground truth, leg odometry",
         "zmp_com.png": "ZMP reference, measured ZMP and CoM"}


class MissionError(ValueError):
    """Unknown or malformed mission."""


@dataclass(frozen=True)
class StandStep:
    """Let the system run for ``seconds`` of sim time (the robot keeps standing)."""

    seconds: float

    def describe(self) -> str:
        return f"stand {self.seconds:g} s"

    def to_data(self) -> dict[str, Any]:
        return {"stand": self.seconds}


@dataclass(frozen=True)
class WalkStep:
    """Walk a course (``segments``, from where the previous course ended) as one footstep plan.

    ``speed`` [m/s] and ``turn_speed`` [rad/s] cap the walk (None: the walking limits);
    ``source`` is the step as written in the mission file.
    """

    segments: tuple[Segment, ...]
    speed: float | None = None
    turn_speed: float | None = None
    source: dict[str, Any] = field(default_factory=dict, compare=False)

    def describe(self) -> str:
        return "walk: " + ", ".join(s.describe() for s in self.segments)

    def to_data(self) -> dict[str, Any]:
        return {"walk": self.source or {"course": [
            {s.kind: math.degrees(s.amount) if s.kind == "turn" else s.amount}
            for s in self.segments]}}


MissionStep = StandStep | WalkStep | GotoStep
STEP_KINDS = ("stand", "walk", "goto")
SIM_NODE = "sim"  # the node every mission needs
WALKING_NODE = "walking"  # the node a system needs for walk and goto steps


@dataclass(frozen=True)
class Mission:
    name: str
    system: str
    world: str = "empty"
    duration: float = 10.0  # s of sim time (a mission without steps)
    timeout: float = 120.0  # s of wall time
    record: bool = True
    render: bool = True
    description: str = ""
    steps: tuple[MissionStep, ...] = ()  # empty: just run for ``duration``

    @property
    def timeline(self) -> tuple[MissionStep, ...]:
        """The steps to run (a mission without steps stands for its duration)."""
        return self.steps or (StandStep(self.duration),)

    @property
    def walks(self) -> bool:
        """The mission has walk steps (courses planned before the start)."""
        return any(isinstance(step, WalkStep) for step in self.steps)

    @property
    def gotos(self) -> bool:
        """The mission has goto steps (planned by the system's footstep planner)."""
        return any(isinstance(step, GotoStep) for step in self.steps)

    def to_data(self) -> dict[str, Any]:
        """The mission as a mission file (what ``mission.yaml`` of a run holds)."""
        data: dict[str, Any] = {"name": self.name, "description": self.description,
                                "system": self.system, "world": self.world}
        if self.steps:
            data["steps"] = [step.to_data() for step in self.steps]
        else:
            data["duration"] = self.duration
        data.update(timeout=self.timeout, record=self.record, render=self.render)
        return data


@dataclass(frozen=True)
class WalkPlan:
    """The footstep plan of the walk or goto step ``index`` of a mission (odom frame)."""

    index: int
    step: WalkStep | GotoStep
    start_left: FootPose
    start_right: FootPose
    footsteps: tuple[Footstep, ...]
    start: Pose2D  # body pose (between the feet) the course starts from
    target: Pose2D  # body pose the course (goto: the goal) leads to
    length: float  # m walked along the course (goto: the feet centre's path)

    @property
    def end_feet(self) -> tuple[FootPose, FootPose]:
        return feet_after(self.start_left, self.start_right, self.footsteps)

    @property
    def end(self) -> Pose2D:
        """Body pose between the feet at the end of the plan."""
        return feet_pose(*self.end_feet)


def plan_walks(mission: Mission, params: WalkParams | None = None) -> list[WalkPlan]:
    """The footstep plans of the mission's walk steps, each from the previous plan's end feet
    (the first from the nominal stance at the odom origin).

    Raises:
        MissionError: a course the walking controller (``params``) cannot walk.
    """
    params = params or WalkParams()
    left, right = nominal_feet()
    plans = []
    for index, step in enumerate(mission.steps):
        if not isinstance(step, WalkStep):
            continue
        start = feet_pose(left, right)
        speed = step.speed if step.speed is not None else params.velocity.max_forward
        turn_speed = step.turn_speed if step.turn_speed is not None else params.velocity.max_turn
        try:
            footsteps = course_plan(left, right, step.segments, speed, turn_speed, params)
        except CourseError as error:
            raise MissionError(f"mission '{mission.name}', step {index + 1}: {error}") from None
        plan = WalkPlan(index, step, left, right, tuple(footsteps), start,
                        course_end(start, step.segments), course_length(step.segments))
        plans.append(plan)
        left, right = plan.end_feet
    return plans


def check_system(mission: Mission, system: str, nodes: set[str]) -> None:
    """Check that the system (named ``system``, with the node names ``nodes``) can run the
    mission's steps: every mission needs the simulator, walks and gotos the walking node,
    gotos the footstep planner.

    Raises:
        MissionError: no simulator, or the first step the system cannot do.
    """
    if SIM_NODE not in nodes:
        raise MissionError(f"system '{system}' has no node named '{SIM_NODE}' (the simulator): "
                           "a mission runs in simulation")
    for index, step in enumerate(mission.steps):
        needs = {WalkStep: (WALKING_NODE,), GotoStep: (WALKING_NODE, PLANNER_NODE)}.get(
            type(step), ())
        for node in needs:
            if node not in nodes:
                kind = "walks" if isinstance(step, WalkStep) else "has a goto step"
                what = "walking controller" if node == WALKING_NODE else "footstep planner"
                raise MissionError(f"mission '{mission.name}' {kind} (step {index + 1}), but "
                                   f"system '{system}' has no node named '{node}' (the "
                                   f"{what})")


def goto_plan(index: int, step: GotoStep, start_left: FootPose, start_right: FootPose,
              footsteps: Sequence[Footstep], info: PlanningInfo) -> WalkPlan:
    """The plan the planner made for the goto step ``index`` (feet and steps in
    ``info.frame``), expressed in odom like the plans of walks."""
    left, right, steps = plan_in_odom(start_left, start_right, footsteps, info.odom_in_frame)
    goal = compose(inverse(info.odom_in_frame), (step.x, step.y, step.yaw))
    return WalkPlan(index, step, left, right, tuple(steps), feet_pose(left, right),
                    Pose2D(*goal), body_path_length(left, right, steps))


def resolve_mission_path(name: str) -> Path:
    """A path, or the name of a mission shipped in ``nao_bringup/missions``."""
    path = Path(name).expanduser()
    if path.suffix in (".yaml", ".yml") or path.exists():
        return path
    shipped = Path(str(files("nao_bringup").joinpath("missions", f"{name}.yaml")))
    if not shipped.exists():
        raise MissionError(f"unknown mission '{name}' (no such file, and not a shipped mission)")
    return shipped


def load_mission(name: str = "default") -> Mission:
    path = resolve_mission_path(name)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise MissionError(f"cannot read mission {path}: {error.strerror}") from None
    except UnicodeDecodeError:
        raise MissionError(f"cannot read mission {path}: not a UTF-8 text file") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as error:
        where, problem = yaml_problem(error)
        raise MissionError(f"cannot read mission {path}{where}: invalid YAML: {problem}"
                           ) from None
    return parse_mission(data, str(path))


def parse_mission(data: Any, source: str = "<mission>") -> Mission:
    if not isinstance(data, dict):
        raise MissionError(f"{source}: a mission is a mapping")
    unknown = set(data) - MISSION_KEYS
    if unknown:
        raise MissionError(f"{source}: unknown keys {sorted(unknown)}")
    for key in ("name", "system"):
        if not isinstance(data.get(key), str) or not data[key]:
            raise MissionError(f"{source}: '{key}' must be a non-empty string")
    values: dict[str, Any] = {"name": data["name"], "system": data["system"],
                              "description": str(data.get("description", "")).strip()}
    if "world" in data:
        values["world"] = str(data["world"])
    for key in ("duration", "timeout"):
        if key in data:
            value = data[key]
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
                    math.isfinite(value) and value > 0):
                raise MissionError(f"{source}: '{key}' must be a positive number of seconds")
            values[key] = float(value)
    for key in ("record", "render"):
        if key in data:
            if not isinstance(data[key], bool):
                raise MissionError(f"{source}: '{key}' must be true or false")
            values[key] = data[key]
    if "steps" in data:
        if "duration" in data:
            raise MissionError(f"{source}: give either 'duration' or 'steps', not both")
        values["steps"] = parse_steps(data["steps"], source)
    return Mission(**values)


def _positive(value: Any, where: str, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
            math.isfinite(value) and value > 0):
        raise MissionError(f"{where} must be a positive number [{unit}]")
    return float(value)


def parse_steps(data: Any, source: str = "<mission>") -> tuple[MissionStep, ...]:
    """The ``steps`` list of a mission file (see the module doc)."""
    if not isinstance(data, list) or not data:
        raise MissionError(f"{source}: 'steps' must be a non-empty list of {{stand: s}}, "
                           "{walk: {...}} and {goto: {...}} entries")
    steps: list[MissionStep] = []
    pose = Pose2D()  # where the courses have led so far (odom frame)
    goto: int | None = None  # index of the first goto step
    for i, item in enumerate(data):
        where = f"{source}: steps[{i}]"
        if not isinstance(item, dict) or len(item) != 1 or next(iter(item)) not in STEP_KINDS:
            raise MissionError(f"{where} must be {{stand: seconds}}, {{walk: {{...}}}} or "
                               "{goto: {pose: [x, y, yaw_deg], ...}}")
        ((kind, value),) = item.items()
        if kind == "stand":
            steps.append(StandStep(_positive(value, f"{where}.stand", "s of sim time")))
            continue
        if kind == "goto":
            try:
                steps.append(parse_goto(value, f"{where}.goto"))
            except GotoError as error:
                raise MissionError(str(error)) from None
            goto = i if goto is None else goto
            continue
        if goto is not None:
            raise MissionError(f"{where}: a walk cannot follow a goto (steps[{goto}]): walk "
                               "courses are planned before the start, from the odom origin; "
                               "use a goto instead")
        step = _parse_walk(value, pose, f"{where}.walk")
        pose = course_end(pose, step.segments)
        steps.append(step)
    return tuple(steps)


def _parse_walk(data: Any, pose: Pose2D, where: str) -> WalkStep:
    if not isinstance(data, dict):
        raise MissionError(f"{where} must be a mapping with 'course' or 'waypoints'")
    unknown = set(data) - WALK_KEYS
    if unknown:
        raise MissionError(f"{where}: unknown keys {sorted(unknown)} (expected "
                           f"{', '.join(sorted(WALK_KEYS))})")
    if ("course" in data) == ("waypoints" in data):
        raise MissionError(f"{where}: give exactly one of 'course' and 'waypoints'")
    try:
        if "course" in data:
            segments = parse_course(data["course"], f"{where}.course")
        else:
            points = parse_waypoints(data["waypoints"], f"{where}.waypoints")
            segments = waypoints_to_course(pose, points)
    except CourseError as error:
        raise MissionError(str(error)) from None
    if all(abs(s.amount) <= MIN_AMOUNT for s in segments):
        raise MissionError(f"{where}: the walk does not move the robot")
    speed = _positive(data["speed"], f"{where}.speed", "m/s") if "speed" in data else None
    turn_speed = (math.radians(_positive(data["turn_speed"], f"{where}.turn_speed", "deg/s"))
                  if "turn_speed" in data else None)
    return WalkStep(tuple(segments), speed, turn_speed, dict(data))


def new_run_dir(root: str | Path = "runs") -> Path:
    """A fresh ``<root>/<YYYYmmdd-HHMMSS>`` folder (suffixed if that second is taken)."""
    root = Path(root)
    stamp = time.strftime("%Y%m%d-%H%M%S")
    for suffix in [""] + [f"-{i}" for i in range(1, 100)]:
        run = root / f"{stamp}{suffix}"
        try:
            run.mkdir(parents=True)
            return run
        except FileExistsError:
            continue
        except OSError as error:  # a file in the way, no permission, ...
            raise MissionError(f"cannot create the run folder {run}: {error.strerror}"
                               ) from None
    raise MissionError(f"cannot create a run folder in {root}")


@dataclass
class TopicCount:
    name: str
    type: str
    count: int


@dataclass
class WalkResult:
    """How a walk step went: the action's result and, from the bag, what was measured."""

    plan: WalkPlan
    start_time: float  # s of sim time when the goal was sent
    end_time: float | None = None  # s of sim time when the result came (None: it did not)
    success: bool = False
    steps_done: int = 0
    message: str = ""
    metrics: WalkMetrics | None = None
    planning: PlanningInfo | None = None  # goto: what the planner answered
    goal_error: tuple[float, float] | None = None  # goto: feet centre vs goal: m, rad


@dataclass(frozen=True)
class ObstacleContact:
    """A contact pair with an obstacle of the world seen on ``/sim/status``: first and last
    sim time [s] it was seen, and in how many status messages."""

    pair: str  # "geom_a|geom_b"
    first: float
    last: float
    count: int


@dataclass
class RunSummary:
    """What a mission measured; ``report.md`` is written from it."""

    mission: Mission
    run_dir: Path
    sim_time: float = 0.0  # s of sim time reached
    wall_time: float = 0.0  # s of wall time from the first to the last sim tick seen
    measured_sim_time: float | None = None  # s of sim time within wall_time (None: sim_time)
    fallen: bool = False
    completed: bool = False
    error: str = ""
    final_torso_height: float | None = None  # m
    topics: list[TopicCount] = field(default_factory=list)
    files: list[str] = field(default_factory=list)
    steps_done: int = 0  # mission steps completed
    walks: list[WalkResult] = field(default_factory=list)
    status_count: int = 0  # /sim/status messages seen (their contacts were checked)
    obstacles: tuple[str, ...] = ()  # names of the world's obstacle geoms
    contacts: list[ObstacleContact] = field(default_factory=list)  # with those obstacles

    @property
    def real_time_factor(self) -> float:
        """Sim time per wall time over the ticks the runner saw."""
        span = self.sim_time if self.measured_sim_time is None else self.measured_sim_time
        return span / self.wall_time if self.wall_time > 0 else 0.0

    @property
    def success(self) -> bool:
        return (self.completed and not self.fallen and not self.error
                and all(w.success for w in self.walks))


def format_report(summary: RunSummary) -> str:
    m = summary.mission
    lines = [
        f"# Mission `{m.name}`", "",
        m.description, "",
        "| | |", "|---|---|",
        f"| result | {'success' if summary.success else 'FAILED'} |",
        f"| system | `{m.system}` |",
        f"| world | `{m.world}` |",
        (f"| steps | {summary.steps_done} of {len(m.steps)} done: "
         + ", ".join(step.describe() for step in m.steps) + " |" if m.steps else
         f"| sim time | {summary.sim_time:.2f} s of {m.duration:.2f} s |"),
        *([f"| sim time | {summary.sim_time:.2f} s |"] if m.steps else []),
        *([f"| wall time | {summary.wall_time:.2f} s (for the sim time seen by the runner) |",
           f"| real-time factor | {summary.real_time_factor:.2f} |"] if summary.wall_time > 0
          else ["| wall time | n/a (fewer than two sim ticks seen) |",
                "| real-time factor | n/a |"]),
        f"| fallen | {'yes' if summary.fallen else 'no'} |",
    ]
    if summary.final_torso_height is not None:
        lines.append(f"| final torso height | {summary.final_torso_height:.4f} m |")
    lines.append(f"| obstacle contacts | {_contacts_text(summary)} |" if summary.status_count
                 else "| obstacle contacts | not checked (no /sim/status received) |")
    if summary.error:
        lines.append(f"| error | {summary.error} |")
    for number, walk in enumerate(summary.walks, 1):
        lines += ["", *format_walk(walk, number, m.record)]
    if summary.contacts:
        lines += ["", "## Obstacle contacts (`/sim/status`)", "",
                  "| contact | first seen | last seen | status messages |", "|---|---|---|---|"]
        lines += [f"| {' with '.join(f'`{g}`' for g in c.pair.split('|'))} | {c.first:.2f} s | "
                  f"{c.last:.2f} s | {c.count} |" for c in summary.contacts]
    for name, alt in PLOTS.items():
        if name in summary.files:
            lines += ["", f"![{alt}]({name})"]
    if summary.topics:
        lines += ["", "## Recorded topics (`bag/`)", "", "| topic | type | messages |",
                  "|---|---|---|"]
        lines += [f"| `{t.name}` | `{t.type}` | {t.count} |" for t in summary.topics]
    if summary.files:
        lines += ["", "## Files", ""] + [f"- `{f}`" for f in summary.files]
    return "\n".join(lines) + "\n"


def _contacts_text(summary: RunSummary) -> str:
    seen = (f"{summary.status_count} /sim/status messages, {len(summary.obstacles)} obstacle "
            f"geoms in `{summary.mission.world}`")
    if not summary.contacts:
        return f"none ({seen})"
    pairs = len(summary.contacts)
    return f"{pairs} pair{'s' if pairs > 1 else ''}, first at {summary.contacts[0].first:.2f} s " \
           f"of sim time ({seen}; listed below)"


def _pose_text(x: float, y: float, yaw: float) -> str:
    return f"({x:.3f}, {y:.3f}) m, {math.degrees(yaw):.1f} deg"


def format_walk(walk: WalkResult, number: int, recorded: bool = True) -> list[str]:
    """The report section of one walk (lines of Markdown); ``recorded``: the mission recorded
    a bag (the measurements come from it)."""
    plan, m = walk.plan, walk.metrics
    count = len(plan.footsteps)
    if walk.end_time is None:
        result = f"not finished (interrupted at step {walk.steps_done + 1} of {count})"
    elif walk.success:
        result = f"success ({walk.steps_done} of {count} steps)"
    else:
        result = f"FAILED ({walk.steps_done} of {count} steps: {walk.message})"
    lines = [f"## Walk {number}: {walk.plan.step.describe().removeprefix('walk: ')}", "",
             "| | |", "|---|---|", f"| result | {result} |"]
    info = walk.planning
    if info is None:
        lines.append(f"| plan | {count} steps, {plan.length:.2f} m along the course, ends at "
                     f"{_pose_text(plan.end.x, plan.end.y, plan.end.yaw)} (odom) |")
    else:
        end = compose(info.odom_in_frame, (plan.end.x, plan.end.y, plan.end.yaw))
        tries = (f" ({info.attempts} requests: the first came before the feet were on /tf)"
                 if info.attempts > 1 else "")
        lines.append(f"| plan | {info.describe()}{tries}; {plan.length:.2f} m along the feet "
                     f"centre's path, ends at {_pose_text(*end)} ({info.frame}) |")
        if walk.goal_error is not None:
            distance, heading = walk.goal_error
            lines.append(f"| goal error | {distance:.3f} m, heading {math.degrees(heading):.1f} "
                         f"deg (feet centre at the end vs the goal, {info.frame}: the "
                         f"ground-truth torso less its offset at the start) |")
    if m is None:
        lines.append("| measured | no ground truth / odometry in the bag |" if recorded
                     else "| measured | not measured (record: false) |")
    else:
        lines += [
            f"| walked (ground truth) | {m.distance:.3f} m along the torso path (sway averaged "
            f"over a gait cycle), {m.displacement:.3f} m start to end, {m.walking_time:.1f} s "
            "of sim time stepping |",
            f"| final position error | {m.final_error:.3f} m, heading "
            f"{math.degrees(m.final_yaw_error):.1f} deg (ground-truth torso vs the plan's end) |",
            f"| leg-odometry drift | {m.odometry_drift:.3f} m "
            f"({100.0 * m.drift_fraction:.1f} % of the distance walked) |",
        ]
        if m.zmp_rms is not None:
            lines.append(f"| ZMP tracking | RMS {1000.0 * m.zmp_rms:.1f} mm (measured CoP vs "
                         "reference while stepping) |")
        lines.append(f"| fallen | {'yes' if m.fallen else 'no'} |")
    return lines


def write_run_files(summary: RunSummary) -> Path:
    """Write ``mission.yaml`` and ``report.md`` into the run folder; return the report path."""
    (summary.run_dir / "mission.yaml").write_text(yaml.safe_dump(summary.mission.to_data(),
                                                                 sort_keys=False))
    report = summary.run_dir / "report.md"
    report.write_text(format_report(summary))
    return report
