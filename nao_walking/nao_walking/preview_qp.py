r"""ZMP preview control as a quadratic program over a horizon, solved with OSQP.

Per axis (x and y), with the preview matrices of :class:`~nao_walking.cart_table.CartTable`:

.. math::

    \min_{U}\ \tfrac12 Q \lVert P_x \hat x_k + P_u U - Z^{ref}_{k+1} \rVert^2
             + \tfrac12 R \lVert U \rVert^2

over the jerks :math:`U = (u_k \dots u_{k+N-1})`. Without constraints the solution is the
seed's :math:`U = -(P_u^T P_u + R/Q\, I)^{-1} P_u^T (P_x \hat x_k - Z^{ref})`
(:meth:`QpPreview.unconstrained`); OSQP solves the same problem and, as an option, keeps the
predicted ZMP inside a support region per sample: an oriented rectangle (centre
:math:`c_i`, yaw :math:`\psi_i`, half-extents :math:`(a_i, b_i)`),

.. math::

    -a_i \le \cos\psi_i (z^x_i - c^x_i) + \sin\psi_i (z^y_i - c^y_i) \le a_i, \quad
    -b_i \le -\sin\psi_i (z^x_i - c^x_i) + \cos\psi_i (z^y_i - c^y_i) \le b_i,

which couples the axes, so both are solved in one QP of :math:`2N` variables. The matrices
are built once; each call updates only the linear cost, the constraint bounds and the
constraint coefficients (same sparsity), and warm-starts from the previous solution shifted
by one sample. The predicted ZMP of every sample is directly controllable
(:math:`C B \ne 0`), so any non-empty region is feasible; if OSQP still does not report
"solved" (iteration limit) the unconstrained solution is returned and flagged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import osqp
import scipy.sparse as sp

from nao_walking.cart_table import CartTable


@dataclass(frozen=True)
class ZmpRegion:
    """Oriented rectangles, one per horizon sample (in the frame of the ZMP reference).

    Attributes:
        center: (N, 2) rectangle centres [m].
        yaw: (N,) rectangle orientations [rad].
        half_extent: (N, 2) half-lengths along the rectangle's own x and y axes [m].
    """

    center: np.ndarray
    yaw: np.ndarray
    half_extent: np.ndarray

    def contains(self, points: np.ndarray, tolerance: float = 0.0) -> np.ndarray:
        """(N,) bool: is ``points[i]`` (N, 2) inside rectangle i (with ``tolerance`` [m])?"""
        local = self.to_local(points)
        return np.all(np.abs(local) <= self.half_extent + tolerance, axis=1)

    def to_local(self, points: np.ndarray) -> np.ndarray:
        """Points (N, 2) in each rectangle's frame [m]."""
        offset = np.asarray(points, dtype=float) - self.center
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        return np.stack([c * offset[:, 0] + s * offset[:, 1],
                         -s * offset[:, 0] + c * offset[:, 1]], axis=1)


@dataclass(frozen=True)
class PreviewSolution:
    """Result of one preview solve.

    Attributes:
        jerk: (N, 2) optimal jerks [m/s^3] for samples k .. k+N-1 (x, y).
        zmp: (N, 2) predicted ZMP [m] for samples k+1 .. k+N.
        status: Solver status ("solved", "unconstrained", or OSQP's status on fallback).
        iterations: OSQP iterations (0 for the closed form).
        constrained: Whether the ZMP region constraints were active in this solve.
    """

    jerk: np.ndarray
    zmp: np.ndarray
    status: str
    iterations: int
    constrained: bool

    @property
    def first_jerk(self) -> np.ndarray:
        """(2,) jerk to apply now [m/s^3]."""
        return self.jerk[0]


class QpPreview:
    """OSQP preview controller for both horizontal axes.

    Args:
        model: Cart-table model (period and CoM height).
        horizon: Number of preview samples N.
        zmp_weight: Q (ZMP tracking weight) [1/m^2].
        jerk_weight: R (jerk weight) [s^6/m^2].
        constrained: Add the ZMP region constraints (then :meth:`solve` needs a region).
        eps: OSQP absolute and relative tolerance.
    """

    def __init__(self, model: CartTable, horizon: int, zmp_weight: float = 1.0,
                 jerk_weight: float = 1e-6, constrained: bool = False, eps: float = 1e-7,
                 max_iter: int = 4000) -> None:
        if not (zmp_weight > 0.0 and jerk_weight > 0.0):
            raise ValueError("zmp_weight and jerk_weight must be > 0")
        self.model = model
        self.horizon = n = int(horizon)
        self.q_weight, self.r_weight = float(zmp_weight), float(jerk_weight)
        self.constrained = constrained
        self.p_x, self.p_u = model.preview_matrices(n)
        hessian = self.q_weight * self.p_u.T @ self.p_u + self.r_weight * np.eye(n)
        self._gradient_map = self.q_weight * self.p_u.T  # q = Q P_u^T (P_x x - Z_ref)
        self._closed_form = -np.linalg.solve(hessian, self._gradient_map)  # U = K e
        upper = sp.triu(sp.csc_matrix(hessian), format="csc")
        p_full = sp.block_diag([upper, upper], format="csc")
        self._solver = osqp.OSQP()
        self._lower_rows, self._lower_cols = np.tril_indices(n)
        if constrained:
            a_matrix = self._constraint_matrix(np.zeros(n))
            self._a_order = self._csc_order(a_matrix)
            bound = np.full(2 * n, np.inf)
            self._solver.setup(p_full, np.zeros(2 * n), a_matrix, -bound, bound, verbose=False,
                               eps_abs=eps, eps_rel=eps, max_iter=max_iter, warm_starting=True,
                               polishing=False)
        else:
            self._solver.setup(p_full, np.zeros(2 * n), sp.csc_matrix((0, 2 * n)), np.zeros(0),
                               np.zeros(0), verbose=False, eps_abs=eps, eps_rel=eps,
                               max_iter=max_iter, warm_starting=True, polishing=False)
        self._previous: np.ndarray | None = None

    # ----- the matrices ---------------------------------------------------------------------

    def _constraint_matrix(self, yaw: np.ndarray) -> sp.csc_matrix:
        """Rows 2i, 2i+1: the rectangle axes of sample i applied to the predicted ZMP.

        The sparsity pattern is the lower triangle of P_u in all four blocks whatever the yaw
        (a cosine or sine that is exactly 0 is nudged to 1e-12 so no entry disappears).
        """
        n = self.horizon
        rows, cols = self._lower_rows, self._lower_cols
        values_u = self.p_u[rows, cols]
        c, s = self._cos_sin(yaw)
        data = np.concatenate([c[rows] * values_u, s[rows] * values_u,
                               -s[rows] * values_u, c[rows] * values_u])
        row_index = np.concatenate([2 * rows, 2 * rows, 2 * rows + 1, 2 * rows + 1])
        col_index = np.concatenate([cols, cols + n, cols, cols + n])
        return sp.csc_matrix((data, (row_index, col_index)), shape=(2 * n, 2 * n))

    @staticmethod
    def _cos_sin(yaw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        c, s = np.cos(yaw), np.sin(yaw)
        c = np.where(np.abs(c) < 1e-12, 1e-12, c)
        s = np.where(np.abs(s) < 1e-12, 1e-12, s)
        return c, s

    def _csc_order(self, matrix: sp.csc_matrix) -> np.ndarray:
        """Permutation from our (block, row, col) data order to the CSC data order."""
        n = self.horizon
        rows, cols = self._lower_rows, self._lower_cols
        row_index = np.concatenate([2 * rows, 2 * rows, 2 * rows + 1, 2 * rows + 1])
        col_index = np.concatenate([cols, cols + n, cols, cols + n])
        position = {}
        for col in range(matrix.shape[1]):
            for k in range(matrix.indptr[col], matrix.indptr[col + 1]):
                position[(int(matrix.indices[k]), col)] = k
        if len(position) != len(row_index):
            raise RuntimeError("constraint matrix lost structural entries")
        order = np.array([position[(int(r), int(c))] for r, c in zip(row_index, col_index,
                                                                      strict=True)])
        return order

    # ----- solving --------------------------------------------------------------------------

    def unconstrained(self, state: np.ndarray, zmp_ref: np.ndarray) -> PreviewSolution:
        """The seed's closed-form solution (no constraints), for both axes.

        Args:
            state: (3, 2) CoM (position, velocity, acceleration) x (x, y) [m, m/s, m/s^2].
            zmp_ref: (N, 2) reference ZMP for samples k+1 .. k+N [m].
        """
        state, zmp_ref = self._check(state, zmp_ref)
        jerk = self._closed_form @ (self.p_x @ state - zmp_ref)
        return PreviewSolution(jerk, self.p_x @ state + self.p_u @ jerk, "unconstrained", 0,
                               False)

    def solve(self, state: np.ndarray, zmp_ref: np.ndarray,
              region: ZmpRegion | None = None) -> PreviewSolution:
        """Optimal jerks over the horizon (OSQP, warm-started).

        Args:
            state: (3, 2) CoM (position, velocity, acceleration) x (x, y).
            zmp_ref: (N, 2) reference ZMP for samples k+1 .. k+N [m].
            region: Support rectangles per sample (required when ``constrained``; ignored
                otherwise).
        """
        state, zmp_ref = self._check(state, zmp_ref)
        n = self.horizon
        free = self.p_x @ state  # (N, 2) ZMP with zero jerk
        gradient = self._gradient_map @ (free - zmp_ref)
        update = {"q": np.concatenate([gradient[:, 0], gradient[:, 1]])}
        if self.constrained:
            if region is None:
                raise ValueError("a constrained QpPreview needs a ZmpRegion")
            update |= self._region_update(region, free)
        self._solver.update(**update)
        if self._previous is not None:
            shifted = np.concatenate([self._previous[1:], self._previous[-1:]])
            self._solver.warm_start(x=np.concatenate([shifted[:, 0], shifted[:, 1]]))
        result = self._solver.solve(raise_error=False)
        status = str(result.info.status)
        if status != "solved" or result.x is None or not np.all(np.isfinite(result.x)):
            fallback = self.unconstrained(state, zmp_ref)
            self._previous = None
            return PreviewSolution(fallback.jerk, fallback.zmp, status, int(result.info.iter),
                                   False)
        jerk = np.stack([result.x[:n], result.x[n:]], axis=1)
        self._previous = jerk
        return PreviewSolution(jerk, free + self.p_u @ jerk, status, int(result.info.iter),
                               self.constrained)

    def _region_update(self, region: ZmpRegion, free: np.ndarray) -> dict[str, np.ndarray]:
        n = self.horizon
        center = np.asarray(region.center, dtype=float).reshape(n, 2)
        yaw = np.asarray(region.yaw, dtype=float).reshape(n)
        half = np.asarray(region.half_extent, dtype=float).reshape(n, 2)
        if not (np.all(np.isfinite(center)) and np.all(np.isfinite(yaw))
                and np.all(np.isfinite(half))):
            raise ValueError("ZMP region with non-finite centre, yaw or half extent")
        if np.any(half < 0.0):
            raise ValueError(f"ZMP region with a negative half extent ({half.min():.4f} m)")
        c, s = self._cos_sin(yaw)
        offset = free - center  # rectangle coordinates of the zero-jerk ZMP
        along = c * offset[:, 0] + s * offset[:, 1]
        across = -s * offset[:, 0] + c * offset[:, 1]
        lower = np.empty(2 * n)
        upper = np.empty(2 * n)
        lower[0::2], upper[0::2] = -half[:, 0] - along, half[:, 0] - along
        lower[1::2], upper[1::2] = -half[:, 1] - across, half[:, 1] - across
        rows, cols = self._lower_rows, self._lower_cols
        values_u = self.p_u[rows, cols]
        data = np.concatenate([c[rows] * values_u, s[rows] * values_u,
                               -s[rows] * values_u, c[rows] * values_u])
        ordered = np.empty_like(data)
        ordered[self._a_order] = data
        return {"Ax": ordered, "l": lower, "u": upper}

    def _check(self, state: np.ndarray, zmp_ref: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        state = np.asarray(state, dtype=float)
        zmp_ref = np.asarray(zmp_ref, dtype=float)
        if state.shape != (3, 2) or zmp_ref.shape != (self.horizon, 2):
            raise ValueError(f"expected state (3, 2) and zmp_ref ({self.horizon}, 2), got "
                             f"{state.shape} and {zmp_ref.shape}")
        if not (np.all(np.isfinite(state)) and np.all(np.isfinite(zmp_ref))):
            raise ValueError("non-finite state or ZMP reference")
        return state, zmp_ref

    def reset(self) -> None:
        """Forget the warm start."""
        self._previous = None
