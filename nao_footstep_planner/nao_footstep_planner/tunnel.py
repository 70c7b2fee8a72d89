"""Tunnel refinement of ARA*'s plan: A* over only the lattice states near the best plan.

ARA* with the default ``dijkstra`` heuristic stalls near the optimum: on the 4 x 4 m wall-gap
benchmark map its plan is the same from 0.17 s until 2.5 s or later, 0.75 % above the optimum,
and proving the optimum on the whole lattice takes 6.6 M expansions (docs/performance.md). The
better plans run close to the one found: their soles are within about 0.1 m and a few yaw
bins of its soles. So, as the *tunnels* of Gochev, Cohen, Butzke, Safonova and Likhachev
("Path planning with adaptive dimensionality", SoCS 2011; there around a low-dimensional
path), the refinement searches the full lattice restricted to a tunnel around the plan:

- **Tunnel** (:func:`tunnel_mask`): the states ``(cell, b)``, either foot, whose cell is within
  ``radius`` [m] of the cell of a state of the plan and whose yaw bin is within ``yaw_bins``
  bins of that state's bin. With 0.12 m and 3 bins that is 0.12 M (cell, bin) pairs for the
  67-step wall-gap plan, against 15.7 M on the whole (padded) map.
- **Search** (:class:`TunnelPass`, :func:`refine`): A* (ε = 1) in the compiled core with the
  admissible ``geodesic`` heuristic (its field over a window around the tunnel), whose plan is
  therefore the optimum *within the tunnel*. A cheaper plan gets a tunnel of its own and the
  next pass; the refinement ends when a plan is optimal within its own tunnel
  (``tunnel_optimal``) or at the deadline. It is a local optimum, not a proof: a cheaper plan
  along another route stays unseen (measured per map in docs/performance.md).
- **Bound**: a plan of ARA* within ``ε`` of the optimum, improved from cost ``c`` to ``c'``, is
  within ``ε c' / c`` of it; each improvement is reported with that bound.

:func:`arastar_with_tunnel` runs ARA* alone while it finds cheaper plans; once it has found
none for ``patience`` s, it and the tunnel passes take turns of a time slice, until ARA* ends
(:func:`refine` then takes the rest) or the time limit.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence

import numpy as np

from nao_footstep_planner.compiled_search import CompiledSearch, lazy_zeros
from nao_footstep_planner.search import (
    GOAL,
    SearchResult,
    Solution,
    anytime_passes,
    next_epsilon,
)


def path_states(problem, path: Sequence[int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(ix, iy, b): the padded cells and yaw bins of ``path``'s lattice states (start keys
    and GOAL skipped), as :meth:`~nao_footstep_planner.planner.FootstepProblem.unpack`."""
    keys = np.array([k for k in path if k >= 0 and k != GOAL], np.int64)
    rest = keys // 2
    cell = rest // problem.bins
    return cell % problem.cols, cell // problem.cols, rest % problem.bins


def tunnel_mask(problem, path: Sequence[int], radius: float, yaw_bins: int) -> np.ndarray:
    """A bool per lattice ``cell * bins + b``: true within ``radius`` [m] (the lattice cells
    whose centres are in the disc around a plan state's cell centre) and ``yaw_bins`` bins of
    a lattice state of ``path`` (start keys and GOAL are skipped)."""
    bins, cols = problem.bins, problem.cols
    rows = problem.terrain.shape[0]
    ix, iy, b = path_states(problem, path)
    reach = int(math.floor(radius / problem.lattice.cell + 1e-9))
    dy, dx = np.mgrid[-reach:reach + 1, -reach:reach + 1]
    inside = dx * dx + dy * dy <= (radius / problem.lattice.cell) ** 2 + 1e-9
    x = ix[:, None] + dx[inside][None, :]
    y = iy[:, None] + dy[inside][None, :]
    on_map = (x >= 0) & (x < cols) & (y >= 0) & (y < rows)
    turns = (b[:, None] + np.arange(-yaw_bins, yaw_bins + 1)[None, :]) % bins
    index = (y * cols + x)[:, :, None] * bins + turns[:, None, :]
    mask = lazy_zeros(rows * cols * bins, np.bool_)
    mask[index[np.broadcast_to(on_map[:, :, None], index.shape)]] = True
    return mask


class TunnelPass:
    """One A* pass (ε = 1, admissible geodesic ``field``) over the tunnel around ``base``, run
    in slices (:meth:`run`); once it has ended, its plan is the optimum within the tunnel."""

    def __init__(self, problem, field, base: Solution, radius: float, yaw_bins: int) -> None:
        self.base = base
        self.search = CompiledSearch(problem, "geodesic", 1.0, -math.inf, 0, field,
                                     tunnel_mask(problem, base.path, radius, yaw_bins))

    @property
    def expansions(self) -> int:
        return self.search.expansions

    def run(self, until: float, max_expansions: int) -> str:
        """Go on until the pass ends (""), ``until`` (perf_counter s: "time_limit") or
        ``max_expansions`` of this pass ("expansion_limit")."""
        self.search.deadline, self.search.max_expansions = until, max_expansions
        return self.search.improve_path()

    def solution(self, started: float, expansions: int) -> Solution | None:
        """The pass's plan if it is cheaper than the base's, with the base's bound scaled by
        the cost ratio; ``started``: the request's perf_counter, ``expansions`` so far."""
        cost = self.search.g_goal
        if not cost < self.base.cost - 1e-9:
            return None
        return Solution(self.search.path(), cost,
                        max(1.0, self.base.epsilon * cost / self.base.cost),
                        time.perf_counter() - started, expansions)


def tunnel_window(problem, path: Sequence[int], margin: float) -> tuple[int, int, int, int]:
    """(row0, row1, col0, col1), end exclusive: the padded lattice cells within ``margin``
    [m] of the bounding box of the cells of ``path``'s lattice states, the start soles and the
    goal soles, clipped to the map."""
    terrain, cols = problem.terrain, problem.cols
    rows = terrain.shape[0]
    ix, iy, _ = path_states(problem, path)
    xs, ys = ix.tolist(), iy.tolist()
    for pose in (*problem.starts.values(), *problem.goals.values()):
        ix, iy = terrain.index(pose[0], pose[1])
        xs.append(ix)
        ys.append(iy)
    grow = math.ceil(margin / problem.lattice.cell)
    return (max(0, min(ys) - grow), min(rows, max(ys) + grow + 1),
            max(0, min(xs) - grow), min(cols, max(xs) + grow + 1))


def refine(problem, field_for: Callable[[Sequence[int]], object], best: Solution,
           radius: float, yaw_bins: int, deadline: float, max_expansions: int, started: float,
           expansions_before: int = 0) -> tuple[list[Solution], int, str]:
    """Tunnel passes around ``best`` and then around each cheaper plan, each to its end;
    ``field_for(path)``: the geodesic field of a pass around ``path``.

    Returns (the improved solutions, cheapest last, with their bounds and times since
    ``started``; the expansions of all passes; why it stopped: ``tunnel_optimal`` (a pass
    found nothing cheaper), ``time_limit`` or ``expansion_limit``)."""
    solutions: list[Solution] = []
    expansions = 0
    while True:
        if time.perf_counter() > deadline:
            return solutions, expansions, "time_limit"
        if expansions >= max_expansions:
            return solutions, expansions, "expansion_limit"
        tunnel = TunnelPass(problem, field_for(best.path), best, radius, yaw_bins)
        reason = tunnel.run(deadline, max_expansions - expansions)
        expansions += tunnel.expansions
        improved = tunnel.solution(started, expansions_before + expansions)
        if improved is not None:
            solutions.append(improved)
            best = improved
        if reason == "exhausted" or (not reason and improved is None):
            return solutions, expansions, "tunnel_optimal"
        if reason:
            return solutions, expansions, reason


def resume(ara: CompiledSearch, epsilon_decrement: float, epsilon_factor: float,
           started: float, known: float = math.inf) -> SearchResult:
    """ARA*'s passes on ``ara`` until its ``deadline`` (:func:`anytime_passes`; ``known``: the
    best cost so far), from where an earlier call stopped: in the pass it was in, at that
    pass's ε, or, if that call stopped at its deadline just after a pass had ended, in the next
    pass of the schedule (else each call would end that pass again, and rescan OPEN for its
    bound, without going on)."""
    epsilon = float(ara.floats[1])
    if ara.pass_over and epsilon > 1.0:
        epsilon = next_epsilon(epsilon, 1.0, epsilon_decrement, epsilon_factor)
        ara.next_pass(epsilon)
    return anytime_passes(ara, epsilon, 1.0, epsilon_decrement, epsilon_factor, ara.deadline,
                          started, known)


def arastar_with_tunnel(problem, heuristic_name: str, initial_epsilon: float,
                        epsilon_decrement: float, epsilon_factor: float, time_limit: float,
                        max_expansions: int, field,
                        field_for: Callable[[Sequence[int]], object],
                        patience: float, time_slice: float, share: float, radius: float,
                        yaw_bins: int, admissible: bool) -> SearchResult:
    """ARA* (compiled core, ``heuristic_name``, its ``field`` as
    :func:`~nao_footstep_planner.compiled_search.compiled_arastar`) and tunnel passes within
    ``time_limit`` [s] and ``max_expansions`` in all.

    ARA* runs alone until it has a plan and then ``patience`` [s] went by without a cheaper
    one. From then on the two take turns of ``time_slice`` [s], ``share`` of each for the
    tunnel pass around the best plan. A pass that ends with a cheaper plan starts a pass
    around it; a pass that ends without one leaves the time to ARA*. A plan of ARA* cheaper
    than the best ends the pass, and ARA* runs alone again until it stalls. Once ARA* has ended,
    :func:`refine` takes the rest. ``field_for(path)`` gives the geodesic field of a pass
    around ``path``. ARA* ending at ε = 1 with an ``admissible`` heuristic has proved its
    plan optimal, and the request ends there."""
    started = time.perf_counter()
    deadline = started + time_limit
    epsilon = max(1.0, initial_epsilon)
    ara = CompiledSearch(problem, heuristic_name, epsilon, deadline, max_expansions, field)
    ara.patience = patience
    result = SearchResult()
    best: Solution | None = None
    tunnel: TunnelPass | None = None  # the pass in progress
    settled = math.inf  # cost of the last plan whose pass found nothing cheaper
    stalled, used = False, 0  # used: the expansions of the tunnel passes that are over

    def spent() -> int:
        return ara.expansions + used + (tunnel.expansions if tunnel is not None else 0)

    def offer(solution: Solution | None) -> None:
        """Keep a solution cheaper than the best (or as cheap, with a lower bound)."""
        nonlocal best
        if solution is None or (best is not None and not (
                solution.cost < best.cost - 1e-9
                or (solution.cost <= best.cost + 1e-9 and solution.epsilon < best.epsilon))):
            return
        best = solution
        result.solutions.append(solution)

    def end_pass() -> None:
        """Take the pass's plan if it is cheaper, and its expansions; the pass is over."""
        nonlocal tunnel, used, settled
        improved = tunnel.solution(started, spent())
        if improved is None and tunnel.base.cost <= best.cost + 1e-9:
            settled = best.cost
        offer(improved)
        used += tunnel.expansions
        tunnel = None

    reason, first = "", True
    while first or (time.perf_counter() < deadline and spent() < max_expansions):
        first = False  # (the first slice runs at least one chunk, as compiled_arastar)
        # ARA* alone: before its first stall, and while no plan is left to refine
        alone = tunnel is None and not (stalled and best.cost < settled)
        ara.deadline = deadline if alone else min(
            deadline, time.perf_counter() + (1.0 - share) * time_slice)
        ara.stop_below = best.cost - 1e-9 if best is not None else -math.inf
        ara.max_expansions = max_expansions - spent() + ara.expansions
        before = best.cost if best is not None else math.inf
        passes = resume(ara, epsilon_decrement, epsilon_factor, started, before)
        for solution in passes.solutions:  # counted with the tunnel passes' expansions
            offer(dataclasses.replace(
                solution, expansions=solution.expansions + spent() - ara.expansions))
        reason = passes.stop_reason
        if best is not None and best.cost < before - 1e-9:
            stalled, ara.patience = False, patience  # ARA* is finding plans: it goes on alone
        if reason == "stalled":
            stalled, ara.patience = True, math.inf
        elif reason not in ("time_limit", "improved"):
            break  # ARA* ended: optimal, exhausted, or the expansion limit
        if tunnel is not None and best.cost < tunnel.base.cost - 1e-9:
            end_pass()  # ARA* found a cheaper plan: the next pass goes around it
        if best is None or not stalled:
            continue
        if tunnel is None and best.cost < settled:
            tunnel = TunnelPass(problem, field_for(best.path), best, radius, yaw_bins)
        if tunnel is not None:
            slice_end = min(deadline, time.perf_counter() + share * time_slice)
            if tunnel.run(slice_end, max_expansions - spent() + tunnel.expansions) != \
                    "time_limit":
                end_pass()
    proved = reason == "optimal" and admissible
    if tunnel is not None:
        if reason == "optimal" and not proved:  # ARA* ended: the pass goes on to its end
            tunnel.run(deadline, max_expansions - spent() + tunnel.expansions)
        end_pass()  # (or it was cut by a limit: its plan, if it has a cheaper one)
    result.stop_reason = reason or "time_limit"
    if best is None or proved:
        result.expansions, result.elapsed = spent(), time.perf_counter() - started
        return result
    if reason == "optimal" and best.cost < settled and time.perf_counter() < deadline \
            and spent() < max_expansions:  # ARA* ended: the tunnel passes take the rest
        solutions, expansions, why = refine(problem, field_for, best, radius, yaw_bins,
                                            deadline, max_expansions - spent(), started,
                                            spent())
        result.solutions += solutions
        used += expansions
        result.stop_reason = why
    elif time.perf_counter() >= deadline:
        result.stop_reason = "time_limit"
    elif spent() >= max_expansions:
        result.stop_reason = "expansion_limit"
    result.expansions, result.elapsed = spent(), time.perf_counter() - started
    return result
