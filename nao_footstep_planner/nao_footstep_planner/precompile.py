"""Compile the planner's numba kernels into their on-disk cache (``__pycache__``).

``make setup`` runs ``python -m nao_footstep_planner.precompile`` once per change of the kernel
sources, as an install step: without it the first planner node of a fresh checkout compiles
them while it starts (about 14 s on an idle 2-core machine, more than twice that beside a
starting simulator), and a system waiting 30 s for ``/plan_footsteps`` gives up. With the cache
a node's warm-up loads them in well under a second. numba re-validates the cache against the
source files' modification times, so a stale cache is never used.
"""

from __future__ import annotations

import time

from nao_footstep_planner import compiled_search, geodesic


def precompile() -> float:
    """Compile (or load) every kernel, once per process (also the first step of
    ``FootstepPlanner.warm_up``); returns the time it took (s)."""
    started = time.perf_counter()
    compiled_search.warm_up()
    geodesic.warm_up()
    return time.perf_counter() - started


def main() -> None:
    print(f"nao_footstep_planner kernels compiled and cached in {precompile():.1f} s")


if __name__ == "__main__":
    main()
