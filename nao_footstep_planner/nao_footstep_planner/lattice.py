"""The footstep lattice: discretized foot states and precomputed step tables.

A state is the pose of the foot placed last, (ix, iy, b, side): its sole sits at the centre of
lattice cell (ix, iy) (``cell_size`` metres) with yaw ``b * 2π / angle_bins``. The next step
moves the other foot.

For every stance side and yaw bin, a :class:`StepTable` lists **every** lattice cell and yaw bin
the swing foot can reach (the reachability map discretized: exact continuous steps between
lattice poses that pass :class:`~nao_footstep_planner.reachability.Reachability`), with its
cost ‖(dx, dy)‖ + step_cost. Each action of the action set maps to its nearest table entry
(its *nominal* entry), and keeps a list of *alternative* entries nearest to it, for the
adaptive node expansion: when the nominal step collides, the nearest viable alternative is
taken instead. Tables depend on the yaw bin only, so they are built once (lazily) and reused
for every cell and every request.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from nao_footstep_planner.geometry import side_sign, wrap
from nao_footstep_planner.params import PlannerParams
from nao_footstep_planner.reachability import Reachability

ANGLE_WEIGHT = 0.1  # m per rad when measuring distances between steps
NEAR = 2  # cells / yaw bins around each action in the tables of continuous start stances


@dataclass
class StepTable:
    """The reachable steps of the swing foot from one stance orientation.

    ``stance_offset`` is the stance sole (x [m], y [m], θ [rad]) relative to the centre of its
    base cell (zero for lattice states). Entry k moves the swing foot to the base cell +
    (``dix[k]``, ``diy[k]``) with yaw bin ``bins[k]``; ``steps[k]`` is that step (dx, dy, dθ) in
    the stance frame and ``costs[k]`` its cost.
    """

    stance_side: int
    stance_offset: tuple[float, float, float]
    dix: np.ndarray
    diy: np.ndarray
    bins: np.ndarray
    steps: np.ndarray
    costs: np.ndarray
    nominal: list[int]
    alternatives: list[list[int]]
    rows: list[tuple[int, int, int, float]] = field(default_factory=list)
    sweeps: dict = field(default_factory=dict)  # entry -> collision.CellSet, filled lazily
    covers: dict = field(default_factory=dict)  # entry -> cell_cover.CellCover of its sweep

    def __post_init__(self) -> None:
        self.rows = list(zip(self.dix.tolist(), self.diy.tolist(), self.bins.tolist(),
                             self.costs.tolist(), strict=True))

    def __len__(self) -> int:
        return len(self.rows)

    def candidates(self, adaptive: bool = True) -> list[int]:
        """The entries an expansion may pick: the nominal ones (first, in action order), then
        their alternatives if ``adaptive``; each once."""
        seen = dict.fromkeys(entry for entry in self.nominal if entry >= 0)
        if adaptive:
            for i, entry in enumerate(self.nominal):
                if entry >= 0:
                    seen.update(dict.fromkeys(self.alternatives[i]))
        return list(seen)


class Lattice:
    """Discretization and step tables of one parameter set (map independent)."""

    def __init__(self, params: PlannerParams) -> None:
        self.params = params
        self.cell = params.lattice.cell_size
        self.bins = params.lattice.angle_bins
        self.bin_width = 2 * math.pi / self.bins
        self.step_cost = params.cost.step_cost
        self.reach = Reachability(params.reachability, params.foot)
        self.actions = np.asarray(params.actions.steps, float).reshape(-1, 3)
        reach = self.reach.max_reach + self.cell
        self._span = int(math.ceil(reach / self.cell))
        self._tables: dict[tuple[int, int], StepTable] = {}
        # per (map width, terrain kind): the tables compiled by expansion.Expander (and its
        # footprint covers), shared by all maps of that width
        self.compiled: dict[tuple[int, str], dict] = {}

    # --- discretization ---------------------------------------------------------------------
    def angle(self, b: int) -> float:
        """Yaw [rad] of bin ``b``."""
        return wrap(b * self.bin_width)

    def angle_bin(self, theta: float) -> int:
        return int(round(theta / self.bin_width)) % self.bins

    # --- tables -------------------------------------------------------------------------------
    def table(self, stance_side: int, b: int) -> StepTable:
        """The (cached) table of a lattice stance of ``stance_side`` with yaw bin ``b``."""
        key = (stance_side, b)
        table = self._tables.get(key)
        if table is None:
            table = self.build_table(stance_side, (0.0, 0.0, self.angle(b)))
            self._tables[key] = table
        return table

    def warm_up(self) -> None:
        """Build every table now (instead of on first use)."""
        for side in (0, 1):
            for b in range(self.bins):
                self.table(side, b)

    def tables(self) -> list[StepTable]:
        """The tables built so far."""
        return list(self._tables.values())

    def build_table(self, stance_side: int, offset: tuple[float, float, float],
                    near_actions: bool = False) -> StepTable:
        """All reachable swing-foot lattice poses from a stance sole at ``offset`` (x, y, θ)
        relative to the centre of its base cell; with ``near_actions`` only those within
        ``NEAR`` cells and yaw bins of an action (enough for one expansion, much faster: used
        for the continuous start stances)."""
        swing = 1 - stance_side
        sign = side_sign(swing)
        fx, fy, theta = offset
        if near_actions:
            gx, gy, gb = self._near_action_candidates(offset, sign)
        else:
            span = np.arange(-self._span, self._span + 1)
            rp = self.params.reachability
            lo, hi = ((rp.theta_min, rp.theta_max) if sign > 0
                      else (-rp.theta_max, -rp.theta_min))
            first = int(math.floor((theta + lo) / self.bin_width))
            last = int(math.ceil((theta + hi) / self.bin_width))
            target_bins = np.arange(first, last + 1)
            gx, gy, gb = np.meshgrid(span, span, target_bins, indexing="ij")
            gx, gy, gb = gx.ravel(), gy.ravel(), gb.ravel()
        ex, ey = gx * self.cell - fx, gy * self.cell - fy
        c, s = math.cos(theta), math.sin(theta)
        dx, dy = c * ex + s * ey, -s * ex + c * ey
        dtheta = wrap(gb * self.bin_width - theta)
        near = np.hypot(dx, dy) <= self.reach.max_reach + 1e-9
        keep = np.flatnonzero(near)
        keep = keep[self.reach.feasible(dx[keep], dy[keep], dtheta[keep], swing)]
        steps = np.column_stack([dx[keep], dy[keep], dtheta[keep]])
        costs = np.hypot(steps[:, 0], steps[:, 1]) + self.step_cost
        nominal, alternatives = self._match_actions(steps, sign)
        return StepTable(stance_side, offset, gx[keep], gy[keep], gb[keep] % self.bins, steps,
                         costs, nominal, alternatives)

    def _near_action_candidates(self, offset: tuple[float, float, float],
                                sign: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Lattice poses within 2 cells and 2 yaw bins of each action's continuous target."""
        fx, fy, theta = offset
        c, s = math.cos(theta), math.sin(theta)
        ax, ay, at = self.actions[:, 0], sign * self.actions[:, 1], sign * self.actions[:, 2]
        centre = np.column_stack([np.rint((fx + c * ax - s * ay) / self.cell),
                                  np.rint((fy + s * ax + c * ay) / self.cell),
                                  np.rint((theta + at) / self.bin_width)]).astype(int)
        near = np.arange(-NEAR, NEAR + 1)
        box = np.stack(np.meshgrid(near, near, near, indexing="ij"), axis=-1).reshape(-1, 3)
        grid = (centre[:, None, :] + box[None, :, :]).reshape(-1, 3)
        low = grid.min(axis=0)
        size = grid.max(axis=0) - low + 1
        code = np.unique(((grid[:, 0] - low[0]) * size[1] + grid[:, 1] - low[1]) * size[2]
                         + grid[:, 2] - low[2])  # sorted like np.unique(grid, axis=0)
        rest, gb = np.divmod(code, size[2])
        gx, gy = np.divmod(rest, size[1])
        return gx + low[0], gy + low[1], gb + low[2]

    def _match_actions(self, steps: np.ndarray, sign: int) -> tuple[list[int], list[list[int]]]:
        """Nearest table entry per action and the alternatives around it, nearest first."""
        nominal, alternatives = [], []
        if len(steps) == 0:
            return [-1] * len(self.actions), [[] for _ in self.actions]
        ap = self.params.actions
        for ax, ay, at in self.actions:
            d = np.hypot(steps[:, 0] - ax, steps[:, 1] - sign * ay)
            d = np.hypot(d, ANGLE_WEIGHT * wrap(steps[:, 2] - sign * at))
            order = np.argsort(d, kind="stable")
            nominal.append(int(order[0]))
            near = order[1:][d[order[1:]] <= ap.alternative_radius]
            alternatives.append(near[:ap.alternatives].tolist() if ap.adaptive else [])
        return nominal, alternatives
