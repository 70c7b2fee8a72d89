"""Pendulum models against numeric integration (solve_ivp) and against each other."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from nao_walking.pendulum import (
    CartPole,
    LinearPendulum,
    Lip2D,
    TaylorPendulum,
    pendulum_constant,
    simulate_euler,
)

C = pendulum_constant(0.26)  # a NAO-sized LIP: G / 0.26 m


def integrate(rhs, y0, t_end: float) -> np.ndarray:
    solution = solve_ivp(rhs, (0.0, t_end), y0, method="DOP853", rtol=1e-11, atol=1e-12)
    assert solution.success
    return solution.y[:, -1]


def nonlinear(c: float):
    return lambda _t, y: [y[1], c * math.sin(y[0])]


def test_pendulum_constant_rejects_bad_length():
    with pytest.raises(ValueError):
        pendulum_constant(0.0)
    assert pendulum_constant(0.981, 9.81) == pytest.approx(10.0)


@pytest.mark.parametrize("theta0, theta_dot0", [(0.05, 0.0), (-0.02, 0.3), (0.3, -0.5)])
def test_euler_converges_to_the_nonlinear_solution(theta0, theta_dot0):
    exact = integrate(nonlinear(C), [theta0, theta_dot0], 0.3)
    coarse = np.array(simulate_euler(theta0, theta_dot0, 0.3, C, dt=1e-3))
    fine = np.array(simulate_euler(theta0, theta_dot0, 0.3, C, dt=1e-5))
    assert np.abs(fine - exact).max() < 2e-4 * max(1.0, np.abs(exact).max())
    # First order: 100x smaller dt, about 100x smaller error.
    assert np.abs(fine - exact).max() < np.abs(coarse - exact).max() / 30.0


def test_euler_lands_on_the_duration_exactly():
    theta, theta_dot = simulate_euler(0.0, 0.0, 0.0, C)
    assert (theta, theta_dot) == (0.0, 0.0)
    with pytest.raises(ValueError):
        simulate_euler(0.1, 0.0, -1.0, C)


@pytest.mark.parametrize("theta0, theta_dot0, t", [(0.01, 0.0, 0.5), (-0.02, 0.2, 0.4),
                                                   (0.03, -0.2, 0.7)])
def test_linear_closed_form_solves_the_linear_equation(theta0, theta_dot0, t):
    exact = integrate(lambda _t, y: [y[1], C * y[0]], [theta0, theta_dot0], t)
    pendulum = LinearPendulum(theta0, theta_dot0, C)
    assert np.allclose(pendulum.state(t), exact, rtol=1e-8, atol=1e-10)
    assert pendulum.c1 + pendulum.c2 == pytest.approx(theta0)
    assert pendulum.omega * (pendulum.c1 - pendulum.c2) == pytest.approx(theta_dot0)


def test_linear_matches_nonlinear_for_small_angles_only():
    small = LinearPendulum(0.005, 0.0, C).state(0.4)
    assert np.allclose(small, integrate(nonlinear(C), [0.005, 0.0], 0.4), rtol=1e-3)
    large = LinearPendulum(0.6, 0.0, C).state(0.4)
    assert abs(large[0] - integrate(nonlinear(C), [0.6, 0.0], 0.4)[0]) > 0.05


def test_orbital_energy_is_conserved_and_its_sign_classifies_the_motion():
    pendulum = LinearPendulum(-0.05, 0.4, C)
    ts = np.linspace(0.0, 0.8, 9)
    theta, theta_dot = pendulum.state(ts)
    energy = 0.5 * (theta_dot ** 2 - C * theta ** 2)
    assert np.allclose(energy, pendulum.orbital_energy, atol=1e-12)
    assert pendulum.orbital_energy == pytest.approx(-2.0 * C * pendulum.c1 * pendulum.c2)
    # E > 0 with theta0 < 0 moving towards the top: it passes theta = 0.
    assert pendulum.orbital_energy > 0 and pendulum.time_to_angle(0.0) is not None
    falls_back = LinearPendulum(-0.05, 0.1, C)
    assert falls_back.orbital_energy < 0 and falls_back.time_to_angle(0.0) is None


@pytest.mark.parametrize("theta0, theta_dot0, target", [(0.01, 0.05, 0.08), (-0.05, 0.4, 0.0),
                                                        (0.02, -0.1, 0.015)])
def test_time_to_angle_inverts_the_solution(theta0, theta_dot0, target):
    pendulum = LinearPendulum(theta0, theta_dot0, C)
    t = pendulum.time_to_angle(target)
    assert t is not None and t >= 0.0
    assert pendulum.state(t)[0] == pytest.approx(target, abs=1e-10)
    # It is the earliest such time: before it the angle stays on one side of the target
    # (a crossing in between would change the sign of the difference).
    earlier = pendulum.state(np.linspace(0.0, t, 2000)[:-1])[0] - target
    assert t == 0.0 or np.all(np.sign(earlier) == np.sign(theta0 - target))


def test_time_to_angle_is_none_below_the_turning_point():
    # Moving towards the top without enough energy: the angle turns at 2 sqrt(c1 c2).
    pendulum = LinearPendulum(0.02, -0.1, C)
    turning = 2.0 * math.sqrt(pendulum.c1 * pendulum.c2)
    assert pendulum.time_to_angle(turning * 1.001) is not None
    assert pendulum.time_to_angle(turning * 0.999) is None


def test_time_to_velocity_inverts_the_solution():
    pendulum = LinearPendulum(0.01, 0.05, C)
    t = pendulum.time_to_velocity(0.5)
    assert t is not None
    assert pendulum.state(t)[1] == pytest.approx(0.5, abs=1e-10)
    # The velocity grows monotonically here; a smaller target is in the past.
    assert pendulum.time_to_velocity(0.01) is None


def test_seed_time_formula_equals_the_general_root():
    pendulum = LinearPendulum(0.01, 0.05, C)
    c1, c2, theta = pendulum.c1, pendulum.c2, 0.08
    seed = math.log(theta / (2 * c1) + math.sqrt(theta ** 2 / (4 * c1 ** 2) - c2 / c1))
    assert pendulum.time_to_angle(theta) == pytest.approx(seed / math.sqrt(C))
    theta_dot = 0.5
    seed_v = math.log(theta_dot / (2 * c1 * math.sqrt(C))
                      + math.sqrt(theta_dot ** 2 / (4 * c1 ** 2 * C) + c2 / c1))
    assert pendulum.time_to_velocity(theta_dot) == pytest.approx(seed_v / math.sqrt(C))


def test_taylor_beats_the_plain_linearisation_away_from_zero():
    theta0, theta_dot0, t = 0.5, 0.0, 0.15
    exact = integrate(nonlinear(C), [theta0, theta_dot0], t)
    taylor = np.array(TaylorPendulum(theta0, theta_dot0, C).state(t))
    linear = np.array(LinearPendulum(theta0, theta_dot0, C).state(t))
    assert np.abs(taylor - exact).max() < np.abs(linear - exact).max() / 3.0
    # Locally accurate: the error is second order in the time step.
    short = np.array(TaylorPendulum(theta0, theta_dot0, C).state(0.01))
    assert np.abs(short - integrate(nonlinear(C), [theta0, theta_dot0], 0.01)).max() < 1e-5


def test_taylor_at_zero_is_the_linear_solution():
    taylor = TaylorPendulum(0.02, 0.1, C, theta_lin=0.0)
    assert taylor.a == pytest.approx(C) and taylor.b == pytest.approx(0.0)
    assert np.allclose(taylor.state(0.3), LinearPendulum(0.02, 0.1, C).state(0.3))
    with pytest.raises(ValueError):
        TaylorPendulum(2.0, 0.0, C)


def test_taylor_solution_solves_its_affine_equation():
    taylor = TaylorPendulum(0.4, -0.2, C)
    exact = integrate(lambda _t, y: [y[1], taylor.a * y[0] + taylor.b], [0.4, -0.2], 0.3)
    assert np.allclose(taylor.state(0.3), exact, rtol=1e-8, atol=1e-10)


def test_lip_propagation_matches_integration_and_the_pendulum():
    lip = Lip2D(0.26)
    x0, v0, zmp = np.array([0.03, -0.02]), np.array([0.1, 0.05]), np.array([0.01, 0.0])

    def rhs(_t, y):
        return [y[2], y[3], *lip.acceleration(y[:2], zmp)]

    exact = integrate(rhs, [*x0, *v0], 0.35)
    position, velocity = lip.propagate(x0, v0, zmp, 0.35)
    assert np.allclose(position, exact[:2], atol=1e-10)
    assert np.allclose(velocity, exact[2:], atol=1e-10)
    # Each axis is the linear pendulum in x - z.
    axis = LinearPendulum(x0[0] - zmp[0], v0[0], lip.c).state(0.35)
    assert position[0] - zmp[0] == pytest.approx(axis[0])
    # ZMP equation inverts the dynamics.
    assert np.allclose(lip.zmp(x0, lip.acceleration(x0, zmp)), zmp)


def test_capture_point_brings_the_lip_to_rest():
    lip = Lip2D(0.26)
    x0, v0 = np.array([0.0, 0.0]), np.array([0.3, -0.1])
    capture = lip.capture_point(x0, v0)
    assert np.allclose(lip.orbital_energy(x0, v0, capture), 0.0, atol=1e-12)
    position, velocity = lip.propagate(x0, v0, capture, 3.0)
    assert np.allclose(position, capture, atol=1e-3)
    assert np.allclose(velocity, 0.0, atol=1e-2)


def test_cart_pole_without_acceleration_is_the_pendulum():
    cart = CartPole(0.26)
    assert cart.angular_acceleration(0.2) == pytest.approx(C * math.sin(0.2))
    assert cart.linearisation(0.3) == pytest.approx(
        (TaylorPendulum(0.3, 0.0, C).a, TaylorPendulum(0.3, 0.0, C).b))


@pytest.mark.parametrize("accel", [-1.5, 0.8])
def test_cart_pole_linearisation_is_tangent_and_locally_accurate(accel):
    cart = CartPole(0.26, cart_accel=accel)
    theta_lin = 0.15
    a, b = cart.linearisation(theta_lin)
    assert a * theta_lin + b == pytest.approx(cart.angular_acceleration(theta_lin))
    eps = 1e-6
    slope = (cart.angular_acceleration(theta_lin + eps)
             - cart.angular_acceleration(theta_lin - eps)) / (2 * eps)
    assert a == pytest.approx(slope, rel=1e-6)
    exact = integrate(lambda _t, y: [y[1], cart.angular_acceleration(y[0])], [theta_lin, 0.1],
                      0.02)
    assert np.allclose(cart.solve_linearised(theta_lin, 0.1, 0.02), exact, atol=1e-6)
    # The cart acceleration that holds the pendulum still at theta: x_dd = -G tan(theta).
    holding = CartPole(0.26, cart_accel=-9.81 * math.tan(0.1))
    assert holding.angular_acceleration(0.1) == pytest.approx(0.0, abs=1e-12)
