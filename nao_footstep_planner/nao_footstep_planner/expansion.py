"""Successor generation on one map: step tables compiled to flat indices, checked with
:mod:`~nao_footstep_planner.cell_cover` disc tests on the distance map (2D) or with the
height-map checks of :class:`~nao_footstep_planner.collision.FootstepChecker`.

State keys are ``2 * (cell * bins + b) + side`` with ``cell = iy * width + ix`` the flat index
of the lattice cell in the padded map arrays, so a table entry is a constant key offset and a
constant cell offset from its stance state. The adaptive node expansion is the lattice's
(:mod:`~nao_footstep_planner.lattice`): per action, the nominal entry or else the nearest viable
alternative. Landing results are cached per state key for the life of the map. The sweeps
(2D: covers of the hull cells outside the two footprints) of a table's candidate entries are
built in one batch when the table is first compiled (:meth:`FootstepPlanner.warm_up` builds
them all up front), and a map width's tables are compiled once, when its first map arrives.
"""

from __future__ import annotations

from array import array
from dataclasses import dataclass

from nao_footstep_planner.cell_cover import FlatCover, cells_free, flatten, row_prefix
from nao_footstep_planner.collision import FootstepChecker
from nao_footstep_planner.lattice import StepTable

_MISSING = object()


@dataclass
class CompiledTable:
    """The entries of a step table that the adaptive expansion can pick, for one map width.

    Candidate ``c`` is table entry ``entries[c]``; ``groups`` lists per action its candidates,
    nominal first. The swing foot lands at stance cell + ``cell_offsets[c]`` with yaw bin
    ``bins[c]``, state key stance base key + ``key_offsets[c]``.
    """

    table: StepTable
    swing: int
    groups: list[tuple[int, ...]]
    entries: list[int]
    key_offsets: list[int]
    cell_offsets: list[int]
    costs: list[float]
    bins: list[int]
    landing: list[FlatCover | None]
    sweeps: list[FlatCover] | list[None]  # 2D only


class Expander:
    """Viable successors of lattice states on one terrain (shared by all requests on it)."""

    def __init__(self, checker: FootstepChecker) -> None:
        self.checker = checker
        self.lattice = checker.lattice
        self.terrain = checker.terrain
        self.width = self.terrain.shape[1]
        self.bins = self.lattice.bins
        self.is_2d = checker.is_2d
        self.swept = checker.swept
        self.adaptive = self.lattice.params.actions.adaptive
        self.landings = checker.landings
        shared = self.lattice.compiled.setdefault((self.width, self.terrain.kind),
                                                  {"tables": {}})
        self._compiled: dict[tuple[int, int], CompiledTable] = shared["tables"]
        if self.is_2d:
            self.distance = array("f", self.terrain.distance.ravel().tolist())
            self.prefix = row_prefix(self.terrain.blocked)
            if "footprints" not in shared:
                covers = checker.footprint_covers()
                shared["footprints"] = dict(zip(covers, flatten(list(covers.values()),
                                                                self.width), strict=True))
            self._footprints: dict[tuple[int, int], FlatCover] = shared["footprints"]

    # --- keys ---------------------------------------------------------------------------------
    def key(self, cell: int, b: int, side: int) -> int:
        return 2 * (cell * self.bins + b) + side

    def cell(self, ix: int, iy: int) -> int:
        return iy * self.width + ix

    def footprint_free(self, cell: int, b: int, side: int) -> bool:
        """Whether the 2D footprint of a lattice pose (the search's landing test) is free."""
        return cells_free(self.distance, self.prefix, cell, self._footprints[(b, side)])

    # --- compilation --------------------------------------------------------------------------
    def compiled(self, stance_side: int, b: int) -> CompiledTable:
        """The compiled lattice table of a stance of ``stance_side`` with yaw bin ``b``."""
        found = self._compiled.get((stance_side, b))
        if found is None:
            found = self._compiled[(stance_side, b)] = self.compile(
                self.lattice.table(stance_side, b))
        return found

    def compile_all(self) -> None:
        """Compile every lattice table now (a map width's first map: about 0.1 s)."""
        for side in (0, 1):
            for b in range(self.bins):
                self.compiled(side, b)

    def compile(self, table: StepTable, eager: bool = True) -> CompiledTable:
        """Compile any step table (also the per-request tables of continuous start stances:
        with ``eager=False`` only the nominal entries' 2D sweeps are built now, the
        alternatives' when first needed)."""
        swing = 1 - table.stance_side
        entries = table.candidates(self.adaptive)
        index = {e: c for c, e in enumerate(entries)}
        groups = [tuple(index[e] for e in [entry] + (table.alternatives[i] if self.adaptive
                                                     else []))
                  for i, entry in enumerate(table.nominal) if entry >= 0]
        w, bins = self.width, self.bins
        cell_offsets, key_offsets, costs, target_bins = [], [], [], []
        for e in entries:
            dix, diy, tb, cost = table.rows[e]
            cell_offsets.append(diy * w + dix)
            key_offsets.append(2 * ((diy * w + dix) * bins + tb) + swing)
            costs.append(cost)
            target_bins.append(tb)
        if self.is_2d:
            nominal = len(set(table.nominal) - {-1})  # the nominal entries come first
            now = entries if eager else entries[:nominal]
            self.checker.fill_covers(table, now)
            landing = [self._footprints[(tb, swing)] for tb in target_bins]
            sweeps = flatten([table.covers[e] for e in now], self.width)
            sweeps += [None] * (len(entries) - len(now))
        else:
            self.checker.fill_sweeps(table, entries)
            landing, sweeps = [None] * len(entries), [None] * len(entries)
        return CompiledTable(table, swing, groups, entries, key_offsets, cell_offsets, costs,
                             target_bins, landing, sweeps)

    # --- expansion ----------------------------------------------------------------------------
    def expand(self, cell: int, z: float, ct: CompiledTable) -> list[int]:
        """The candidates of ``ct`` picked as viable successors of a stance at flat ``cell``
        with sole height ``z`` [m] (each once, in action order)."""
        if self.is_2d:
            out = self._expand_2d(cell, ct)
        else:
            status: dict[int, bool] = {}
            out = []
            for group in ct.groups:
                for c in group:
                    ok = status.get(c)
                    if ok is None:
                        ok = status[c] = self._viable_height(cell, z, ct, c)
                    if ok:
                        out.append(c)
                        break
        if len(out) > 1 and len(set(out)) < len(out):  # actions sharing an alternative
            out = list(dict.fromkeys(out))
        return out

    def _expand_2d(self, cell: int, ct: CompiledTable) -> list[int]:
        distance, prefix, landings = self.distance, self.prefix, self.landings
        base = 2 * cell * self.bins
        key_offsets, cell_offsets = ct.key_offsets, ct.cell_offsets
        footprints, sweeps, swept = ct.landing, ct.sweeps, self.swept
        status: dict[int, bool] = {}
        out: list[int] = []
        for group in ct.groups:
            for c in group:
                ok = status.get(c)
                if ok is None:
                    key = base + key_offsets[c]
                    z = landings.get(key, _MISSING)
                    if z is _MISSING:
                        target = cell + cell_offsets[c]
                        fp = footprints[c]
                        z = landings[key] = (0.0 if distance[target + fp.centre] > fp.radius
                                             or cells_free(distance, prefix, target, fp)
                                             else None)
                    if z is None:
                        ok = False
                    elif swept:
                        sw = sweeps[c] or self._late_sweep(ct, c)
                        ok = (distance[cell + sw.centre] > sw.radius
                              or cells_free(distance, prefix, cell, sw))
                    else:
                        ok = True
                    status[c] = ok
                if ok:
                    out.append(c)
                    break
        return out

    def _late_sweep(self, ct: CompiledTable, c: int) -> FlatCover:
        self.checker.fill_covers(ct.table, [ct.entries[c]])
        sweep = ct.sweeps[c] = ct.table.covers[ct.entries[c]].flat(self.width)
        return sweep

    def _viable_height(self, cell: int, z: float, ct: CompiledTable, c: int) -> bool:
        key = 2 * cell * self.bins + ct.key_offsets[c]
        checker = self.checker
        z_land = self.landings.get(key, _MISSING)
        if z_land is _MISSING:
            iy, ix = divmod(cell + ct.cell_offsets[c], self.width)
            z_land = checker.landing(ix, iy, ct.bins[c], ct.swing, key)
        if z_land is None or not checker.height_step_ok(z, z_land):
            return False
        iy, ix = divmod(cell, self.width)
        return checker.transition_ok(ix, iy, z, ct.table.sweeps[ct.entries[c]], z_land)
