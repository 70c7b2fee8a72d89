"""Tunnel refinement of ARA*'s plan: A* over only the lattice states near the best plan.

ARA* with the default ``dijkstra`` heuristic stalls near the optimum: on the 4 x 4 m wall-gap
benchmark map its plan after 0.2 s and after 4 s is the same, 0.75 % above the optimum, and
proving the optimum on the whole lattice takes 6.6 M expansions (docs/performance.md). The
better plans run close to the one found: their soles are within about 0.1 m and a few yaw
bins of its soles. So, as the *tunnels* of Gochev, Cohen, Butzke, Safonova and Likhachev
("Path planning with adaptive dimensionality", SoCS 2011; there around a low-dimensional
path), the refinement searches the full lattice restricted to a tunnel around the plan:

- **Tunnel** (:func:`tunnel_mask`): the states ``(cell, b)``, either foot, whose cell is within
  ``radius`` [m] of the cell of a state of the plan and whose yaw bin is within ``yaw_bins``
  bins of that state's bin. With 0.12 m and 4 bins that is about 0.15 M (cell, bin) pairs for
  the 67-step wall-gap plan, against 11 M on the whole map.
- **Search** (:func:`refine`): A* (ε = 1) in the compiled core with the admissible
  ``geodesic`` heuristic, whose plan is therefore the optimum *within the tunnel*. A cheaper
  plan gets a tunnel of its own and the next pass; the refinement ends when a plan is optimal
  within its own tunnel (``tunnel_optimal``) or at the deadline. It is a local optimum, not a
  proof: a cheaper plan along another route stays unseen (measured per map in
  docs/performance.md).
- **Bound**: a plan of ARA* within ``ε`` of the optimum, improved from cost ``c`` to ``c'``, is
  within ``ε c' / c`` of it; each improvement is reported with that bound.

:func:`arastar_with_tunnel` runs ARA* for ``share`` of the time limit (on to the full limit
while it has no plan), or until it found no cheaper plan for ``patience`` s, then the refinement
with the rest.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence

import numpy as np

from nao_footstep_planner.compiled_search import CompiledSearch, lazy_zeros
from nao_footstep_planner.search import GOAL, SearchResult, Solution, anytime_passes


def tunnel_mask(problem, path: Sequence[int], radius: float, yaw_bins: int) -> np.ndarray:
    """A bool per lattice ``cell * bins + b``: true within ``radius`` [m] (the lattice cells
    whose centres are in the disc around a plan state's cell centre) and ``yaw_bins`` bins of
    a lattice state of ``path`` (start keys and GOAL are skipped)."""
    bins, cols = problem.bins, problem.cols
    rows = problem.terrain.shape[0]
    keys = np.array([k for k in path if k >= 0 and k != GOAL], np.int64)
    rest = keys // 2
    b, cell = rest % bins, rest // bins
    reach = int(math.floor(radius / problem.lattice.cell + 1e-9))
    dy, dx = np.mgrid[-reach:reach + 1, -reach:reach + 1]
    inside = dx * dx + dy * dy <= (radius / problem.lattice.cell) ** 2 + 1e-9
    ix, iy = cell % cols, cell // cols
    x = ix[:, None] + dx[inside][None, :]
    y = iy[:, None] + dy[inside][None, :]
    on_map = (x >= 0) & (x < cols) & (y >= 0) & (y < rows)
    turns = (b[:, None] + np.arange(-yaw_bins, yaw_bins + 1)[None, :]) % bins
    index = (y * cols + x)[:, :, None] * bins + turns[:, None, :]
    mask = lazy_zeros(rows * cols * bins, np.bool_)
    mask[index[np.broadcast_to(on_map[:, :, None], index.shape)]] = True
    return mask


def refine(problem, field, best: Solution, radius: float, yaw_bins: int, deadline: float,
           max_expansions: int, started: float,
           expansions_before: int = 0) -> tuple[list[Solution], int, str]:
    """A* passes (geodesic ``field``) in tunnels around ``best`` and each cheaper plan.

    Returns (the improved solutions, cheapest last, with their bounds and times since
    ``started``; the expansions of all passes; why it stopped: ``tunnel_optimal``,
    ``time_limit``, ``expansion_limit`` or ``exhausted``)."""
    solutions: list[Solution] = []
    path, cost, bound = best.path, best.cost, best.epsilon
    expansions = 0
    while True:
        if time.perf_counter() > deadline:
            return solutions, expansions, "time_limit"
        if expansions >= max_expansions:
            return solutions, expansions, "expansion_limit"
        search = CompiledSearch(problem, "geodesic", 1.0, deadline, max_expansions - expansions,
                                field, tunnel_mask(problem, path, radius, yaw_bins))
        reason = search.improve_path()
        expansions += search.expansions
        improved = search.g_goal < cost - 1e-9
        if improved:
            bound = max(1.0, bound * search.g_goal / cost)
            path, cost = search.path(), search.g_goal
            solutions.append(Solution(path, cost, bound, time.perf_counter() - started,
                                      expansions_before + expansions))
        if reason:
            return solutions, expansions, reason
        if not improved:
            return solutions, expansions, "tunnel_optimal"


def arastar_with_tunnel(problem, heuristic_name: str, initial_epsilon: float,
                        epsilon_decrement: float, epsilon_factor: float, time_limit: float,
                        max_expansions: int, field, tunnel_field: Callable[[], object],
                        patience: float, time_slice: float, share: float, radius: float,
                        yaw_bins: int, admissible: bool) -> SearchResult:
    """ARA* (compiled core, ``heuristic_name``, its ``field`` as
    :func:`~nao_footstep_planner.compiled_search.compiled_arastar`) and tunnel passes
    (:func:`refine`'s, one at a time) within ``time_limit`` [s] and ``max_expansions``.

    ARA* runs alone until it has a plan and then ``patience`` [s] went by without a cheaper
    one. From then on the two take turns of ``time_slice`` [s]: the tunnel pass around the best
    plan, and ARA*. A pass that ends with a cheaper plan, or an ARA* plan cheaper than the
    best, starts a pass around the new best plan; a pass that ends without one leaves the rest
    to ARA* (until it finds a cheaper plan, or ends). ``tunnel_field()`` gives the passes'
    geodesic field (built only if one runs). ARA* ending at ε = 1 with an ``admissible``
    heuristic has proved its plan optimal, and the request ends there."""
    started = time.perf_counter()
    deadline = started + time_limit
    epsilon = max(1.0, initial_epsilon)
    ara = CompiledSearch(problem, heuristic_name, epsilon, deadline, max_expansions, field)
    ara.patience = patience
    result = SearchResult()
    best: Solution | None = None
    tunnel: CompiledSearch | None = None  # the running pass
    geodesic = None
    settled = math.inf  # cost of the last plan whose tunnel pass found nothing cheaper
    ara_running, stalled, used = True, False, 0  # used: expansions of finished tunnel passes

    def offer(solution: Solution) -> bool:
        """Keep a solution that is cheaper than the best (or as cheap, with a lower bound)."""
        nonlocal best
        if best is not None and not (solution.cost < best.cost - 1e-9 or (
                solution.cost <= best.cost + 1e-9 and solution.epsilon < best.epsilon)):
            return False
        cheaper = best is None or solution.cost < best.cost - 1e-9
        best = solution
        result.solutions.append(solution)
        return cheaper

    while time.perf_counter() < deadline:
        spent = ara.expansions + used + (tunnel.expansions if tunnel else 0)
        if spent >= max_expansions:
            result.stop_reason = "expansion_limit"
            break
        if ara_running:
            alone = tunnel is None
            ara.deadline = deadline if alone else min(
                deadline, time.perf_counter() + (1.0 - share) * time_slice)
            ara.stop_below = best.cost - 1e-9 if best is not None else -math.inf
            ara.max_expansions = max_expansions - spent + ara.expansions
            known = best.cost if best is not None else math.inf
            passes = anytime_passes(ara, epsilon, 1.0, epsilon_decrement, epsilon_factor,
                                    ara.deadline, started, known)
            epsilon = float(ara.floats[1])  # the ε of the pass it is in (or would start)
            for solution in passes.solutions:
                if offer(replace_expansions(solution, solution.expansions + used)):
                    tunnel = None  # a cheaper ARA* plan: the next pass goes around it
            reason = passes.stop_reason
            if reason == "stalled":
                stalled, ara.patience = True, math.inf
            elif reason not in ("time_limit", "improved"):
                ara_running = False  # optimal, exhausted or its expansion limit
                result.stop_reason = reason
                if reason == "optimal" and admissible or best is None:
                    break
        if best is None or not (stalled or not ara_running):
            continue
        if tunnel is None and best.cost < settled:
            geodesic = geodesic if geodesic is not None else tunnel_field()
            tunnel = CompiledSearch(problem, "geodesic", 1.0, deadline, 0, geodesic,
                                    tunnel_mask(problem, best.path, radius, yaw_bins))
        if tunnel is None:
            if not ara_running:
                break
            continue
        tunnel.deadline = deadline if not ara_running else min(
            deadline, time.perf_counter() + share * time_slice)
        tunnel.max_expansions = max_expansions - ara.expansions - used
        reason = tunnel.improve_path()
        if reason == "time_limit":
            continue
        cost = tunnel.g_goal
        if cost < best.cost - 1e-9:  # the optimum within the tunnel (or the best of a cut pass)
            offer(Solution(tunnel.path(), cost, max(1.0, best.epsilon * cost / best.cost),
                           time.perf_counter() - started, ara.expansions + used +
                           tunnel.expansions))
        else:
            settled = best.cost
        used += tunnel.expansions
        tunnel = None
        if reason == "expansion_limit":
            result.stop_reason = reason
            break
    else:
        result.stop_reason = "time_limit"
    if tunnel is not None:  # cut by the time limit: its plan, if it has a cheaper one
        if tunnel.g_goal < best.cost - 1e-9:
            offer(Solution(tunnel.path(), tunnel.g_goal,
                           max(1.0, best.epsilon * tunnel.g_goal / best.cost),
                           time.perf_counter() - started,
                           ara.expansions + used + tunnel.expansions))
        used += tunnel.expansions
    if best is not None and best.cost >= settled and not ara_running:
        result.stop_reason = "tunnel_optimal"
    result.expansions = ara.expansions + used
    result.elapsed = time.perf_counter() - started
    return result


def replace_expansions(solution: Solution, expansions: int) -> Solution:
    return dataclasses.replace(solution, expansions=expansions)
