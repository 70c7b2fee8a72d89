"""Parameters of the footstep planner, one dataclass per component, with units.

The planner node declares the same dotted names as ROS parameters (``lattice.angle_bins``,
``search.time_limit``, ...) through ``nao_common.dataclass_params``. Lists (the action set, the
step-range polygon) are tuples of fixed length, because that module keeps the default's length.

Footstep conventions: a step is the pose of the swing sole relative to the stance sole,
(dx [m] forward, dy [m] to the left, dθ [rad] counter-clockwise). Action sets and the
step-range polygon are given for the **left** foot stepping from the right stance foot (dy > 0);
the right foot uses the mirror image (dx, -dy, -dθ).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from nao_description import dimensions

# The 12-step NAO set of humanoid_navigation's footsteps_nao.yaml, as (dx, dy, dθ) triples.
NAO_ACTIONS = (
    0.0, 0.16, 0.0, 0.08, 0.09, 0.0, -0.04, 0.09, 0.0, 0.0, 0.12, 0.0,
    0.05, 0.14, 0.0, 0.01, 0.13, -0.5, 0.015, 0.10, 0.5, 0.04, 0.12, 0.3,
    -0.03, 0.12, 0.5, 0.06, 0.12, 0.0, 0.04, 0.10, 0.0, -0.02, 0.12, 0.0,
)
# Step-range polygon: the convex hull of humanoid_navigation's 12-point NAO step-range polygon
# and of the 12 actions above (the anchor's polygon leaves out its own (0.08, 0.09) and
# (0, 0.16) steps), counter-clockwise.
STEP_POLYGON_X = (-0.04, 0.08, 0.07, 0.05, 0.0, -0.03)
STEP_POLYGON_Y = (0.09, 0.09, 0.12, 0.14, 0.16, 0.13)

PLANNERS = ("astar", "weighted_astar", "arastar")
HEURISTICS = ("euclidean", "euclidean_step", "geodesic", "dijkstra", "rtr")
TERRAINS = ("auto", "2d", "height_map")


@dataclass
class FootParams:
    """Sole rectangle of the left foot in its sole frame (the right one mirrors y) [m].

    Defaults: ``nao_description.dimensions`` (0.15 x 0.0888 m; the anchor's 0.16 x 0.088 m with
    origin shift (0.02, 0.006) is the same foot within a centimetre).
    """

    x_back: float = dimensions.SOLE_X_RANGE[0]
    x_front: float = dimensions.SOLE_X_RANGE[1]
    y_inner: float = -dimensions.SOLE_Y_RANGE_LEFT[0]  # m towards the other foot (> 0)
    y_outer: float = dimensions.SOLE_Y_RANGE_LEFT[1]  # m away from the other foot (> 0)
    separation: float = 2 * dimensions.HIP_OFFSET_Y  # m between the soles when standing


@dataclass
class LatticeParams:
    """State discretization: (x, y) cells and yaw bins of the placed foot."""

    cell_size: float = 0.01  # m (the anchor's NAO value)
    angle_bins: int = 64  # bins over 2π (the anchor uses 128 for the NAO, 64 by default)
    # lattice cells a map may have (about 50 bytes each while it is set: 40 M is 2 GB, a
    # 63 x 63 m map at 1 cm); a larger map is refused with its size instead of exhausting memory
    max_cells: int = 40_000_000


MAX_ACTIONS = 64  # actions per stance: the compiled kernel keeps one successor per action in a
# 64-entry buffer (compiled_search.search_kernel's ``chosen``) and that much heap headroom


@dataclass
class ActionParams:
    """Footstep actions and the adaptive node expansion."""

    steps: tuple[float, ...] = NAO_ACTIONS  # (dx [m], dy [m], dθ [rad]) triples, left foot
    adaptive: bool = True  # replace a colliding action by the nearest viable reachable step
    alternatives: int = 8  # reachable steps tried per colliding action, nearest first
    alternative_radius: float = 0.05  # m; angular differences count 0.1 m per rad


@dataclass
class ReachabilityParams:
    """The set of feasible steps (the reachability map): polygon x yaw range, feet apart.

    The defaults are steps the walking controller executes: ``nao_walking.footsteps.StepLimits``
    allows dx in [-0.06, 0.10] m, a width (sole origins) in [0.088, 0.20] m, an outward turn up
    to 0.7 rad, an inward turn up to 0.15 rad (``max_turn_in``) and a gap of at least 8 mm
    between the soles (``foot_clearance`` 0.008); the polygon below lies inside the first two,
    the yaw range inside the turns, and the clearance keeps 2 mm more than the walk's.
    """

    polygon_x: tuple[float, ...] = STEP_POLYGON_X  # m, convex, counter-clockwise
    polygon_y: tuple[float, ...] = STEP_POLYGON_Y  # m, left foot relative to the right one
    theta_min: float = -0.15  # rad (negative: toes turn inwards; StepLimits.max_turn_in 0.15)
    theta_max: float = 0.5  # rad (NAOqi clips at 0.5; StepLimits.max_turn_out 0.7)
    foot_clearance: float = 0.01  # m of gap between the two soles (StepLimits: 0.008)
    # how far the start feet may lie outside the step range (one foot relative to the other,
    # either way) and still be a stance to plan from: measured feet are not lattice steps, and
    # a cancelled walk leaves the feet where the walk's wider limits put them (StepLimits: dx
    # up to 0.10 m, width up to 0.20 m, turning out up to 0.7 rad), plus tracking error
    start_tolerance: float = 0.06  # m beyond the polygon's edge lines
    start_yaw_tolerance: float = 0.3  # rad beyond [theta_min, theta_max]


@dataclass
class CostParams:
    """Transition cost ‖(dx, dy)‖ + step_cost [m]."""

    step_cost: float = 0.01  # m per step (the anchor's NAO value)


@dataclass
class CollisionParams:
    """Which map is checked, and how."""

    terrain: str = "auto"  # auto (height map if one was received) | 2d | height_map
    # m kept free around each sole (2D): room for the body, whose wrists reach 0.08 m beyond
    # the soles' outer edges (the walk's lateral sway adds to it); on height maps only the
    # swept hulls grow with it (their far cells get the full swing height as clearance)
    margin: float = 0.1
    occupied_threshold: int = 50  # OccupancyGrid values >= this are obstacles
    unknown_is_obstacle: bool = True  # unknown cells (-1, NaN) block; outside the map always
    swept_check: bool = True  # also check the area between the stance and the landing foot


@dataclass
class TerrainParams:
    """Height-map checks: stepping location and the inverse height map (IHM) of each step."""

    planarity: float = 0.005  # m; max height spread under a landing sole
    step_up: float = 0.025  # m; max rise of the landing sole above the stance sole
    step_down: float = 0.025  # m; max drop
    swing_height: float = 0.04  # m; lowest point of the swinging leg above the stance sole
    ihm_slope: float = 2.0  # clearance rise per m of distance from the landing sole
    tolerance: float = 0.003  # m of ground noise accepted under the swing


@dataclass
class SearchParams:
    """Defaults of a planning request."""

    planner: str = "arastar"  # when the request leaves it empty: astar | weighted_astar | arastar
    # euclidean | euclidean_step | geodesic (admissible) | dijkstra | rtr (anchor: 2D path)
    heuristic: str = "dijkstra"
    time_limit: float = 2.0  # s, when the request gives <= 0
    initial_epsilon: float = 3.0  # when the request gives <= 0
    # ARA* after each pass: ε <- max(1, min(ε - decrement, 1 + factor (ε - 1))); factor 1 is the
    # linear schedule, 0.5 halves ε - 1 (3, 2, 1.5, 1.25, ...: better plans within a second)
    epsilon_decrement: float = 0.1
    epsilon_factor: float = 0.5
    max_expansions: int = 2000000  # hard cap per request
    # ARA* in the compiled core, refined in tunnels (tunnel.py): once ARA* found no cheaper
    # plan for tunnel_patience s, it takes turns of tunnel_slice s with A* passes (admissible
    # geodesic heuristic) over only the states within tunnel_radius and tunnel_yaw_bins of
    # the best plan's, each pass around the newest best plan, which get tunnel_share of each
    # turn; tunnel_radius 0: ARA* alone
    tunnel_patience: float = 0.1  # s
    tunnel_slice: float = 0.1  # s
    tunnel_share: float = 0.7
    tunnel_radius: float = 0.12  # m
    tunnel_yaw_bins: int = 3
    # every planner (A*, weighted A*, ARA*) on 2D maps with the euclidean, euclidean_step,
    # geodesic or dijkstra heuristic runs in the compiled core (compiled_search), unless the
    # request records its expanded states; height maps and rtr: the Python core (search.py)
    compiled: bool = True
    dijkstra_resolution: float = 0.05  # m, grid of the 2D Dijkstra heuristic
    # extra cost factor of the Dijkstra heuristic's path through passages narrower than the
    # robot walking forward (clearance below separation / 2 + outer sole edge + margin)
    dijkstra_narrow_penalty: float = 10.0


@dataclass
class LocalParams:
    """The aborting A* local planner (toward an intermediate goal on a global path)."""

    budget: float = 0.015  # s per cycle (50 Hz leaves 20 ms)
    lookahead: float = 0.8  # m along the global path to the intermediate goal
    heuristic: str = "dijkstra"  # rtr: Missura & Bennewitz's, but here obstacle-blind
    epsilon: float = 2.0  # heuristic inflation (1 = plain aborting A*)


@dataclass
class PlannerParams:
    """The footstep planner."""

    foot: FootParams = field(default_factory=FootParams)
    lattice: LatticeParams = field(default_factory=LatticeParams)
    actions: ActionParams = field(default_factory=ActionParams)
    reachability: ReachabilityParams = field(default_factory=ReachabilityParams)
    cost: CostParams = field(default_factory=CostParams)
    collision: CollisionParams = field(default_factory=CollisionParams)
    terrain: TerrainParams = field(default_factory=TerrainParams)
    search: SearchParams = field(default_factory=SearchParams)
    local: LocalParams = field(default_factory=LocalParams)

    def validate(self) -> None:
        """Raise ValueError on inconsistent values."""
        if (self.lattice.cell_size <= 0 or self.lattice.angle_bins < 4
                or self.lattice.max_cells < 1):
            raise ValueError("lattice.cell_size must be > 0, lattice.angle_bins >= 4 and "
                             "lattice.max_cells >= 1")
        if len(self.actions.steps) % 3 or not self.actions.steps:
            raise ValueError("actions.steps must hold (dx, dy, dθ) triples")
        if len(self.actions.steps) // 3 > MAX_ACTIONS:
            raise ValueError(f"actions.steps holds {len(self.actions.steps) // 3} actions; at "
                             f"most {MAX_ACTIONS} (the compiled search's successor buffer)")
        if len(self.reachability.polygon_x) != len(self.reachability.polygon_y) or len(
                self.reachability.polygon_x) < 3:
            raise ValueError("reachability.polygon_x/_y must have the same length >= 3")
        if self.reachability.theta_min > self.reachability.theta_max:
            raise ValueError("reachability.theta_min must not exceed theta_max")
        if self.collision.terrain not in TERRAINS:
            raise ValueError(f"collision.terrain must be one of {TERRAINS}")
        if self.search.planner not in PLANNERS:
            raise ValueError(f"search.planner must be one of {PLANNERS}")
        for name in (self.search.heuristic, self.local.heuristic):
            if name not in HEURISTICS:
                raise ValueError(f"heuristic must be one of {HEURISTICS}, got '{name}'")
        if (self.search.initial_epsilon < 1 or self.search.epsilon_decrement <= 0
                or not 0 < self.search.epsilon_factor <= 1):
            raise ValueError("search.initial_epsilon must be >= 1, epsilon_decrement > 0, "
                             "0 < epsilon_factor <= 1")
        sp = self.search
        if (not sp.tunnel_patience >= 0 or not sp.tunnel_slice > 0
                or not 0 < sp.tunnel_share < 1 or not sp.tunnel_radius >= 0
                or sp.tunnel_yaw_bins < 0):
            raise ValueError("search.tunnel_patience must be >= 0, tunnel_slice > 0, "
                             "0 < tunnel_share < 1, tunnel_radius >= 0 and "
                             "tunnel_yaw_bins >= 0")
        if self.search.time_limit <= 0 or self.local.budget <= 0:
            raise ValueError("time limits must be positive")
