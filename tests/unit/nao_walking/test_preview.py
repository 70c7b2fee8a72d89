"""ZMP preview control: cart-table matrices, the OSQP QP, Kajita's LQR gains, on step references."""

from __future__ import annotations

import numpy as np
import pytest

from nao_walking.cart_table import CartTable
from nao_walking.preview_lqr import LqrPreview, lqr_preview_gains
from nao_walking.preview_qp import QpPreview, ZmpRegion

MODEL = CartTable(0.01, 0.26)
N = 100
STEPS = 450


def step_reference() -> np.ndarray:
    """ZMP reference with steps in x and y, padded by the horizon: (STEPS + N + 1, 2)."""
    ref = np.zeros((STEPS + N + 1, 2))
    ref[150:, 0] = 0.05
    ref[300:, 0] = 0.10
    ref[150:300, 1] = 0.05
    ref[300:, 1] = -0.05
    return ref


def run(controller, ref: np.ndarray, region_half: float | None = None) -> tuple[np.ndarray, ...]:
    """Closed loop on the model: returns (ZMP of samples 1..STEPS (STEPS, 2), final state)."""
    x = np.zeros((3, 2))
    zmp = []
    for k in range(STEPS):
        window = ref[k + 1:k + 1 + N]
        if isinstance(controller, LqrPreview):
            u = controller.control(x, ref[k], window)
        else:
            region = None if region_half is None else ZmpRegion(
                window, np.full(N, 0.3), np.full((N, 2), region_half))
            u = controller.solve(x, window, region).first_jerk
        x = MODEL.step(x, u)
        zmp.append(MODEL.zmp(x))
    return np.array(zmp), x


def settled(errors: np.ndarray) -> np.ndarray:
    """Errors away from the reference jumps (+-0.4 s around them)."""
    mask = np.ones(len(errors), dtype=bool)
    for jump in (150, 300):
        mask[jump - 41:jump + 40] = False
    return errors[mask]


def test_preview_matrices_match_the_closed_form_entries():
    p_x, p_u = MODEL.preview_matrices(N)
    p_x_cf, p_u_cf = MODEL.preview_matrices_closed_form(N)
    assert np.allclose(p_x, p_x_cf, atol=1e-14) and np.allclose(p_u, p_u_cf, atol=1e-14)
    # The seed's entries: first row of P_x, first and last row of P_u.
    t, hg = 0.01, 0.26 / 9.81
    assert np.allclose(p_x[0], [1.0, t, t * t / 2 - hg])
    assert p_u[0, 0] == pytest.approx(t ** 3 / 6 - t * hg)
    assert p_u[N - 1, 0] == pytest.approx((1 - 3 * N + 3 * N * N) * t ** 3 / 6 - t * hg)
    assert np.all(np.triu(p_u, 1) == 0.0)


def test_preview_prediction_equals_simulating_the_model():
    rng = np.random.default_rng(3)
    state, jerks = rng.normal(size=(3, 2)), rng.normal(size=(N, 2))
    p_x, p_u = MODEL.preview_matrices(N)
    x, zmp = state, []
    for u in jerks:
        x = MODEL.step(x, u)
        zmp.append(MODEL.zmp(x))
    assert np.allclose(p_x @ state + p_u @ jerks, zmp, atol=1e-12)


def test_osqp_solution_equals_the_seed_closed_form():
    qp = QpPreview(MODEL, N)
    rng = np.random.default_rng(1)
    state = rng.normal(scale=[[0.05], [0.1], [0.5]], size=(3, 2))
    ref = np.cumsum(rng.normal(scale=0.01, size=(N, 2)), axis=0)
    solved = qp.solve(state, ref)
    closed = qp.unconstrained(state, ref)
    assert solved.status == "solved"
    assert np.allclose(solved.zmp, closed.zmp, atol=1e-5)
    assert np.allclose(solved.first_jerk, closed.first_jerk,
                       atol=1e-3 * np.abs(closed.first_jerk).max())


@pytest.mark.parametrize("kind", ["qp", "lqr"])
def test_step_reference_is_tracked(kind):
    ref = step_reference()
    controller = QpPreview(MODEL, N) if kind == "qp" else LqrPreview(MODEL, N)
    zmp, final = run(controller, ref)
    errors = np.linalg.norm(zmp - ref[1:STEPS + 1], axis=1)
    assert settled(errors).max() < 1.5e-3  # settled tracking: 1.5 mm
    assert np.sqrt(np.mean(errors ** 2)) < 6e-3  # including the jumps
    assert errors.max() < 0.06  # a 5 cm jump can not be followed within one sample
    # The CoM comes to rest over the final reference.
    assert np.allclose(final[0], ref[-1], atol=1e-3) and np.allclose(final[1], 0.0, atol=1e-2)
    # Preview: the ZMP starts moving before the reference jumps (anticipation).
    assert zmp[140, 0] < -1e-4 or zmp[145, 0] > 1e-4


def test_qp_and_lqr_agree_closely():
    ref = step_reference()
    zmp_qp, final_qp = run(QpPreview(MODEL, N), ref)
    zmp_lqr, final_lqr = run(LqrPreview(MODEL, N), ref)
    difference = np.linalg.norm(zmp_qp - zmp_lqr, axis=1)
    assert np.sqrt(np.mean(difference ** 2)) < 3e-3
    assert settled(difference).max() < 2e-3
    assert np.allclose(final_qp[0], final_lqr[0], atol=1e-3)


def test_zmp_constraints_keep_the_predicted_zmp_in_the_region():
    ref = step_reference()
    half = 0.02
    zmp_c, _ = run(QpPreview(MODEL, N, constrained=True), ref, region_half=half)
    zmp_u, _ = run(QpPreview(MODEL, N), ref)
    region = ZmpRegion(ref[1:STEPS + 1], np.full(STEPS, 0.3), np.full((STEPS, 2), half))
    assert region.contains(zmp_c, tolerance=2e-4).all()
    assert not region.contains(zmp_u).all()  # the unconstrained QP overshoots the region


def test_constrained_qp_needs_a_region_and_rejects_bad_input():
    qp = QpPreview(MODEL, 20, constrained=True)
    with pytest.raises(ValueError):
        qp.solve(np.zeros((3, 2)), np.zeros((20, 2)))
    with pytest.raises(ValueError):
        QpPreview(MODEL, 20).solve(np.full((3, 2), np.nan), np.zeros((20, 2)))
    with pytest.raises(ValueError):
        QpPreview(MODEL, 20).solve(np.zeros((3, 2)), np.zeros((19, 2)))
    # a region OSQP would refuse (lower bound above upper) is refused here: OSQP only prints
    # an error and solves with the previous bounds
    good = ZmpRegion(np.zeros((20, 2)), np.zeros(20), np.full((20, 2), 0.02))
    assert qp.solve(np.zeros((3, 2)), np.zeros((20, 2)), good).constrained
    for center, half in ((np.full((20, 2), 1.0), np.full((20, 2), -0.01)),
                         (np.full((20, 2), np.nan), np.full((20, 2), 0.02))):
        with pytest.raises(ValueError, match="ZMP region"):
            qp.solve(np.zeros((3, 2)), np.zeros((20, 2)), ZmpRegion(center, np.zeros(20), half))


def test_unfinished_solve_falls_back_to_the_unconstrained_solution():
    # Any region is feasible (the ZMP of each sample is directly controllable), so only the
    # iteration limit makes OSQP fail: then the closed form is used and flagged.
    qp = QpPreview(MODEL, 20, constrained=True, max_iter=2)
    state = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]])
    region = ZmpRegion(np.zeros((20, 2)), np.zeros(20), np.full((20, 2), 1e-4))
    solution = qp.solve(state, np.zeros((20, 2)), region)
    assert solution.status != "solved" and not solution.constrained
    assert np.allclose(solution.jerk, qp.unconstrained(state, np.zeros((20, 2))).jerk)


def test_lqr_gains_are_consistent():
    gains = lqr_preview_gains(MODEL, 160)
    assert gains.integral > 0
    # The preview gains fade out over the horizon (1.6 s >> the LIP time constant of 0.16 s).
    assert abs(gains.preview[-1]) < 1e-3 * abs(gains.preview).max()
    # At rest over a constant reference z the control is zero: G_x[0] z + sum(G_p) z = 0.
    assert gains.state[0] + gains.preview.sum() == pytest.approx(0.0, abs=1e-3 * gains.state[0])
    with pytest.raises(ValueError):
        lqr_preview_gains(MODEL, 0)
