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
TIME_CHECK_EVERY = 16  # expansions between two clock reads


class SearchProblem(Protocol):
    def expand(self, key: int) -> Iterable[tuple[int, float, float]]: ...

    def heuristic(self, key: int) -> float: ...


@dataclass(frozen=True)
class Solution:
    """One solution found by the search."""

    path: list[int]  # keys from a start key to GOAL (GOAL included)
    cost: float
    epsilon: float  # suboptimality bound: cost <= epsilon * optimal cost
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
                   epsilon_factor: float = 1.0) -> SearchResult:
    """ARA* from every key in ``starts`` (g = 0) to ``GOAL``; see the module docstring.

    ``initial_epsilon == final_epsilon`` gives a single weighted-A* (or A*) pass. The search
    stops when ε reached ``final_epsilon`` with a solution, when OPEN is empty, or at the time
    limit [s] / expansion limit. Between passes ε becomes
    ``max(final_epsilon, min(ε - epsilon_decrement, 1 + epsilon_factor (ε - 1)))``: with the
    default factor 1 the classic linear schedule, with a factor below 1 a geometric one that
    spends fewer passes at large ε. ``keep_best`` tracks the expanded state of smallest h for
    aborting A*.

    Python's cyclic garbage collector is paused meanwhile: the search allocates hundreds of
    thousands of containers without reference cycles, and the collector's repeated passes
    over them halved the expansion rate.
    """
    with gc_paused():
        return _anytime_search(problem, starts, initial_epsilon, final_epsilon,
                               epsilon_decrement, epsilon_factor, time_limit, max_expansions,
                               keep_best, record_expanded)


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


def _anytime_search(problem: SearchProblem, starts: Iterable[int], initial_epsilon: float,
                    final_epsilon: float, epsilon_decrement: float, epsilon_factor: float,
                    time_limit: float,
                    max_expansions: int, keep_best: bool, record_expanded: bool
                    ) -> SearchResult:
    started = time.perf_counter()
    deadline = started + time_limit
    expand, heuristic = problem.expand, problem.heuristic
    inf = math.inf
    g: dict[int, float] = {}
    parent: dict[int, int] = {}
    h_cache: dict[int, float] = {}
    result = SearchResult(expanded=[] if record_expanded else None)
    expanded_log = result.expanded
    eps = max(1.0, initial_epsilon)
    final_epsilon = max(1.0, min(final_epsilon, eps))
    open_f: dict[int, float] = {}
    heap: list[tuple[float, float, int]] = []
    for key in starts:
        hv = heuristic(key)
        h_cache[key] = hv
        if hv == inf:
            continue
        g[key], open_f[key] = 0.0, eps * hv
        heap.append((eps * hv, hv, key))
    heapq.heapify(heap)
    closed: set[int] = set()
    incons: set[int] = set()
    best_key, best_h = None, inf
    expansions = 0
    g_goal = inf
    last_cost = inf

    def improve_path() -> str:
        nonlocal expansions, g_goal, best_key, best_h
        pop, push, g_get = heapq.heappop, heapq.heappush, g.get
        while heap:
            f, hv, s = heap[0]
            if open_f.get(s) != f:
                pop(heap)
                continue
            if g_goal <= f:
                return ""
            pop(heap)
            del open_f[s]
            closed.add(s)
            expansions += 1
            if expanded_log is not None:
                expanded_log.append(s)
            if keep_best and hv < best_h:
                best_key, best_h = s, hv
            if expansions % TIME_CHECK_EVERY == 0 and time.perf_counter() > deadline:
                return "time_limit"
            if expansions >= max_expansions:
                return "expansion_limit"
            gs = g[s]
            for s2, cost, h2 in expand(s):
                ng = gs + cost
                if ng < g_get(s2, inf):
                    if s2 == GOAL:
                        g[GOAL], parent[GOAL] = ng, s
                        g_goal = ng
                        continue
                    g[s2] = ng
                    parent[s2] = s
                    h_cache[s2] = h2
                    if s2 in closed:
                        incons.add(s2)
                    else:
                        f2 = ng + eps * h2
                        open_f[s2] = f2
                        push(heap, (f2, h2, s2))
        return "" if g_goal < inf else "exhausted"

    def bound() -> float:
        pending = [g[s] + h_cache[s] for s in open_f] + [g[s] + h_cache[s] for s in incons]
        lowest = min(pending, default=inf)
        return 1.0 if lowest == inf or lowest <= 0 else min(eps, max(1.0, g_goal / lowest))

    last_bound = inf
    while True:
        reason = improve_path()
        if g_goal < inf:
            # a finished pass proves its bound; an interrupted one keeps the last proven bound
            # (a cheaper path is still within it), or the OPEN-based estimate if none
            b = bound() if not reason or last_bound == inf else last_bound
            if g_goal < last_cost or b < last_bound:
                last_cost, last_bound = g_goal, min(b, last_bound)
                result.solutions.append(Solution(_path(parent, GOAL), g_goal, last_bound,
                                                 time.perf_counter() - started, expansions))
        if reason:
            result.stop_reason = reason
            break
        if eps <= final_epsilon:
            result.stop_reason = "optimal" if eps <= 1.0 else "epsilon_reached"
            break
        if time.perf_counter() > deadline:
            result.stop_reason = "time_limit"
            break
        eps = max(final_epsilon, min(eps - epsilon_decrement, 1.0 + epsilon_factor * (eps - 1.0)))
        members = set(open_f) | incons
        incons.clear()
        closed.clear()
        open_f.clear()
        heap[:] = [(g[s] + eps * h_cache[s], h_cache[s], s) for s in members]
        heapq.heapify(heap)
        for f, _, s in heap:
            open_f[s] = f
    result.expansions = expansions
    result.elapsed = time.perf_counter() - started
    if keep_best and best_key is not None:
        result.best_path = _path(parent, best_key)
    return result


def _path(parent: dict[int, int], key: int) -> list[int]:
    path = [key]
    while path[-1] in parent:
        path.append(parent[path[-1]])
    path.reverse()
    return path
