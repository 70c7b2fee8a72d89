"""One best-first search core for A*, weighted A*, ARA* and aborting A*.

The core is :func:`anytime_search`, ARA* (Likhachev, Gordon, Thrun 2003): repeated weighted A*
passes ("ImprovePath") with a decreasing inflation ε, where a pass does not re-expand states
closed earlier in the same pass but collects them in INCONS, and the next pass starts from
OPEN ∪ INCONS instead of from scratch. Each pass that improves the solution reports it with its
suboptimality bound ``min(ε, cost / min over OPEN ∪ INCONS of (g + h))`` (valid for a
consistent heuristic).

- **A***: one pass with ε = 1.
- **Weighted A***: one pass with ε > 1 (cost <= ε * optimal, consistent heuristic).
- **ARA***: passes from ``initial_epsilon`` down to 1 until the time limit.
- **Aborting A***: one pass that stops at a time budget and, without a solution, returns the
  path to the expanded state closest to the goal (smallest h).

The graph is given by a :class:`SearchProblem`: integer state keys, ``expand(key)`` as
(key, cost, heuristic of key) triples, ``heuristic(key)`` (for the start keys), and a
distinguished ``GOAL`` key that is never expanded (the goal test is "GOAL's g is at most the
smallest f in OPEN", i.e. GOAL would be popped next). OPEN is a binary heap with lazy deletion
(stale entries are skipped when popped), ties broken towards smaller h.
"""

from __future__ import annotations

import gc
import heapq
import math
import time
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Protocol

GOAL = -1


class SearchProblem(Protocol):
    def expand(self, key: int) -> Iterable[tuple[int, float, float]]: ...

    def heuristic(self, key: int) -> float: ...


@dataclass(frozen=True)
class Solution:
    """One solution found by the search."""

    path: list[int]  # keys from a start key to GOAL (GOAL included)
    cost: float
    # suboptimality bound: cost <= epsilon * optimal cost if the heuristic is admissible
    epsilon: float
    time: float  # s since the search started
    expansions: int  # expansions so far


@dataclass
class SearchResult:
    solutions: list[Solution] = field(default_factory=list)
    expansions: int = 0
    elapsed: float = 0.0  # s
    stop_reason: str = ""  # "optimal", "epsilon_reached", "time_limit", "expansion_limit",
    # "exhausted"
    best_path: list[int] | None = None  # aborting A*: path to the expanded state of smallest h
    expanded: list[int] | None = None  # expanded keys in order, if recorded

    @property
    def solution(self) -> Solution | None:
        """The best (last) solution."""
        return self.solutions[-1] if self.solutions else None


def anytime_search(problem: SearchProblem, starts: Iterable[int], initial_epsilon: float = 1.0,
                   final_epsilon: float = 1.0, epsilon_decrement: float = 0.5,
                   time_limit: float = math.inf, max_expansions: int = 10**9,
                   keep_best: bool = False, record_expanded: bool = False,
                   epsilon_factor: float = 1.0, min_expansions: int = 0) -> SearchResult:
    """ARA* from every key in ``starts`` (g = 0) to ``GOAL``; see the module docstring.

    ``initial_epsilon == final_epsilon`` gives a single weighted-A* (or A*) pass. The search
    stops when ε reached ``final_epsilon`` with a solution, when OPEN is empty, or at the time
    limit [s] / expansion limit. Between passes ε becomes
    ``max(final_epsilon, min(ε - epsilon_decrement, 1 + epsilon_factor (ε - 1)))``: with the
    default factor 1 the classic linear schedule, with a factor below 1 a geometric one that
    spends fewer passes at large ε. ``keep_best`` tracks the expanded state of smallest h for
    aborting A*; the time limit applies only after ``min_expansions`` expansions (so that
    aborting A* returns its first steps even when the set-up used up the budget).

    Python's cyclic garbage collector is paused meanwhile: the search allocates hundreds of
    thousands of containers without reference cycles, and the collector's repeated passes
    over them halved the expansion rate.
    """
    with gc_paused():
        return _anytime_search(problem, starts, initial_epsilon, final_epsilon,
                               epsilon_decrement, epsilon_factor, time_limit, max_expansions,
                               keep_best, record_expanded, min_expansions)


@contextmanager
def gc_paused() -> Iterator[None]:
    """Pause Python's cyclic garbage collector (reference counting still frees everything)
    for a bounded piece of work that allocates many containers without cycles."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


class PassCore(Protocol):
    """The state of one search, run in passes by :func:`anytime_passes` (this module's dict
    core, or :class:`~nao_footstep_planner.compiled_search.CompiledSearch`)."""

    expansions: int
    g_goal: float  # cost of the best solution so far (inf: none)

    def improve_path(self) -> str:
        """One pass: "" when GOAL would be expanded next (or OPEN emptied after a solution),
        else "exhausted", "time_limit" or "expansion_limit"."""
        ...

    def lowest_pending(self) -> float:
        """min over OPEN ∪ INCONS of g + h."""
        ...

    def next_pass(self, epsilon: float) -> None:
        """Re-key OPEN ∪ INCONS with ``epsilon``, empty INCONS and CLOSED."""
        ...

    def path(self) -> list[int]:
        """Keys of the best solution, from a start key to GOAL."""
        ...


def next_epsilon(epsilon: float, final_epsilon: float, epsilon_decrement: float,
                 epsilon_factor: float) -> float:
    """ARA*'s ε schedule: max(final, min(ε - decrement, 1 + factor (ε - 1)))."""
    return max(final_epsilon, min(epsilon - epsilon_decrement,
                                  1.0 + epsilon_factor * (epsilon - 1.0)))


def anytime_passes(core: PassCore, epsilon: float, final_epsilon: float,
                   epsilon_decrement: float, epsilon_factor: float, deadline: float,
                   started: float, known: float = math.inf) -> SearchResult:
    """ARA*'s outer loop (see :func:`anytime_search`): passes with decreasing ε, each improved
    solution reported with its bound ``min(ε, cost / min over OPEN ∪ INCONS of (g + h))``.

    ``known``: the caller's best cost so far (a search resumed in slices): an interrupted pass
    whose solution is not cheaper reports nothing (its bound costs a scan of OPEN)."""
    result = SearchResult()
    last_cost = last_bound = math.inf
    while True:
        reason = core.improve_path()
        g_goal = core.g_goal
        if g_goal < math.inf and (g_goal < known or not reason):
            # cost / min over OPEN ∪ INCONS of (g + h) bounds the solution at any time (every
            # state whose g improved since its expansion is pending); ε only once the pass has
            # finished. An interrupted pass also keeps the last proven bound (a cheaper path is
            # still within it).
            lowest = core.lowest_pending()
            ratio = 1.0 if lowest == math.inf or lowest <= 0 else max(1.0, g_goal / lowest)
            b = min(epsilon, ratio) if not reason else min(last_bound, ratio)
            if g_goal < last_cost or b < last_bound:
                last_cost, last_bound = g_goal, min(b, last_bound)
                result.solutions.append(Solution(core.path(), g_goal, last_bound,
                                                 time.perf_counter() - started,
                                                 core.expansions))
        if reason:
            result.stop_reason = reason
            break
        if epsilon <= final_epsilon:
            result.stop_reason = "optimal" if epsilon <= 1.0 else "epsilon_reached"
            break
        if time.perf_counter() > deadline:
            result.stop_reason = "time_limit"
            break
        epsilon = next_epsilon(epsilon, final_epsilon, epsilon_decrement, epsilon_factor)
        core.next_pass(epsilon)
    result.expansions = core.expansions
    result.elapsed = time.perf_counter() - started
    return result


def _anytime_search(problem: SearchProblem, starts: Iterable[int], initial_epsilon: float,
                    final_epsilon: float, epsilon_decrement: float, epsilon_factor: float,
                    time_limit: float,
                    max_expansions: int, keep_best: bool, record_expanded: bool,
                    min_expansions: int = 0) -> SearchResult:
    started = time.perf_counter()
    eps = max(1.0, initial_epsilon)
    final_epsilon = max(1.0, min(final_epsilon, eps))
    core = _DictCore(problem, starts, eps, started + time_limit, max_expansions, keep_best,
                     record_expanded, min_expansions)
    result = anytime_passes(core, eps, final_epsilon, epsilon_decrement, epsilon_factor,
                            started + time_limit, started)
    result.expanded = core.expanded
    if keep_best and core.best_key is not None:
        result.best_path = _path(core.parent, core.best_key)
    return result


class _DictCore:
    """The Python core: g, parents and h in dicts, OPEN a heapq with lazy deletion."""

    def __init__(self, problem: SearchProblem, starts: Iterable[int], epsilon: float,
                 deadline: float, max_expansions: int, keep_best: bool,
                 record_expanded: bool, min_expansions: int = 0) -> None:
        self.expand, self.heuristic = problem.expand, problem.heuristic
        self.deadline, self.max_expansions, self.keep_best = deadline, max_expansions, keep_best
        self.min_expansions = min_expansions
        self.g: dict[int, float] = {}
        self.parent: dict[int, int] = {}
        self.h_cache: dict[int, float] = {}
        self.expanded: list[int] | None = [] if record_expanded else None
        self.eps = epsilon
        self.open_f: dict[int, float] = {}
        self.heap: list[tuple[float, float, int]] = []
        self.closed: set[int] = set()
        self.incons: set[int] = set()
        self.best_key, self.best_h = None, math.inf
        self.expansions = 0
        self.g_goal = math.inf
        # The start states are expanded at once, uncounted, as the compiled core seeds its
        # search: both cores then follow the same OPEN (with ε > 1 the order of the two start
        # stances decided the plan otherwise)
        for key in starts:
            hv = self.heuristic(key)
            self.h_cache[key] = hv
            if hv == math.inf:
                continue
            self.g[key] = 0.0
            self.closed.add(key)
            for s2, cost, h2 in self.expand(key):
                if cost >= self.g.get(s2, math.inf):
                    continue
                self.g[s2], self.parent[s2] = cost, key
                if s2 == GOAL:
                    self.g_goal = cost
                    continue
                self.h_cache[s2] = h2
                self.open_f[s2] = cost + epsilon * h2
                self.heap.append((cost + epsilon * h2, h2, s2))
        self.heap = [entry for entry in self.heap if self.open_f.get(entry[2]) == entry[0]]
        heapq.heapify(self.heap)

    def improve_path(self) -> str:
        pop, push = heapq.heappop, heapq.heappush
        g, parent, h_cache, open_f, heap = self.g, self.parent, self.h_cache, self.open_f, \
            self.heap
        closed, incons, expand, eps, g_get = self.closed, self.incons, self.expand, self.eps, \
            self.g.get
        expanded_log, inf, clock = self.expanded, math.inf, time.perf_counter
        while heap:
            f, hv, s = heap[0]
            if open_f.get(s) != f:
                pop(heap)
                continue
            if self.g_goal <= f:
                return ""
            # the limits before taking the state out of OPEN: a state closed but not expanded
            # would be pending nowhere, and the bound of an interrupted pass too low; the
            # clock at every expansion (0.1 µs of its 25-100 µs)
            if self.expansions >= self.max_expansions:
                return "expansion_limit"
            if self.expansions >= self.min_expansions and clock() > self.deadline:
                return "time_limit"
            pop(heap)
            del open_f[s]
            closed.add(s)
            self.expansions += 1
            if expanded_log is not None:
                expanded_log.append(s)
            if self.keep_best and hv < self.best_h:
                self.best_key, self.best_h = s, hv
            gs = g[s]
            for s2, cost, h2 in expand(s):
                ng = gs + cost
                if ng < g_get(s2, inf):
                    if s2 == GOAL:
                        g[GOAL], parent[GOAL] = ng, s
                        self.g_goal = ng
                        continue
                    g[s2] = ng
                    parent[s2] = s
                    h_cache[s2] = h2
                    if s2 in closed and eps > 1.0:
                        incons.add(s2)  # ARA*: revisited in the next pass
                    else:  # (with ε = 1 a closed state re-opens, as in the compiled core: A*
                        # stays optimal with a heuristic that is admissible, not consistent)
                        closed.discard(s2)
                        f2 = ng + eps * h2
                        open_f[s2] = f2
                        push(heap, (f2, h2, s2))
        return "" if self.g_goal < inf else "exhausted"

    def lowest_pending(self) -> float:
        g, h = self.g, self.h_cache
        return min([g[s] + h[s] for s in self.open_f] + [g[s] + h[s] for s in self.incons],
                   default=math.inf)

    def next_pass(self, epsilon: float) -> None:
        self.eps = epsilon
        members = set(self.open_f) | self.incons
        self.incons.clear()
        self.closed.clear()
        self.open_f.clear()
        g, h = self.g, self.h_cache
        self.heap[:] = [(g[s] + epsilon * h[s], h[s], s) for s in members]
        heapq.heapify(self.heap)
        for f, _, s in self.heap:
            self.open_f[s] = f

    def path(self) -> list[int]:
        return _path(self.parent, GOAL)


def _path(parent: dict[int, int], key: int) -> list[int]:
    path = [key]
    while path[-1] in parent:
        path.append(parent[path[-1]])
    path.reverse()
    return path
