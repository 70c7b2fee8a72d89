"""The numba kernels `make setup` precompiles load from their cache in a new process."""

from __future__ import annotations

import json
import subprocess
import sys

CACHE_STATS = """
import json
from numba.core.registry import CPUDispatcher
from nao_footstep_planner import compiled_search, geodesic, precompile
precompile.precompile()
stats = {}
for module in (compiled_search, geodesic):
    for name, value in vars(module).items():
        if isinstance(value, CPUDispatcher) and value.signatures:
            stats[name] = [sum(value.stats.cache_hits.values()),
                           sum(value.stats.cache_misses.values())]
print(json.dumps(stats))
"""


def run_in_new_process(code: str) -> str:
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=300, check=False)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_precompile_fills_the_cache_the_next_process_loads():
    printed = run_in_new_process("from nao_footstep_planner.precompile import main; main()")
    assert "compiled and cached" in printed
    stats = json.loads(run_in_new_process(CACHE_STATS).splitlines()[-1])
    for kernel in ("search_kernel", "rebuild_open", "push_seed", "grid_dijkstra"):
        assert kernel in stats, f"{kernel} was not compiled by precompile()"
    misses = {name: hm for name, hm in stats.items() if hm[1] or not hm[0]}
    assert not misses, f"kernels compiled again instead of loaded from the cache: {misses}"
