"""Online CLUE: the incremental posterior, D_B's bound, refits, and what is never learned."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import torch

from agents.clue.agent import CLUEAgent, CLUEConfig
from agents.clue.gp import GPDynamics
from agents.clue.online import bounded_indices
from agents.clue.posterior import PlanningPosterior
from agents.data import collect
from agents.planning.sensor_check import DETECTION_STEPS, SensorCheck
from envs import FiveZoneEnv

# max_points is the smallest the config allows for these refit settings (96 + 16 + 192)
ONLINE = CLUEConfig(
    days=2,
    finetune_iterations=5,
    samples=32,
    horizon=4,
    inducing=16,
    max_points=304,
    refit_every=96,
    refit_iterations=2,
    keep_informative=16,
)


@pytest.fixture(scope="module")
def data():
    return collect("Pittsburgh", days=2, before="jan", seed=0)


@pytest.fixture(scope="module")
def fitted(data):
    return CLUEAgent.from_dataset(data, ONLINE)


def _inputs(gp: GPDynamics, k: int = 40) -> tuple[torch.Tensor, ...]:
    g = torch.Generator().manual_seed(0)
    state = 17 + 8 * torch.rand(k, 5, generator=g, dtype=torch.float64)
    action = 15 + 15 * torch.rand(k, 10, generator=g, dtype=torch.float64)
    disturbance = torch.cat([gp.x_raw[0, 50, :4], gp.x_raw[:, 50, 4]])
    return state, action, disturbance


def test_incremental_posterior_equals_a_refit_on_the_same_points(fitted) -> None:
    gp, n0 = fitted.gp, 120
    start = GPDynamics(gp.x_raw[:, :n0], gp.y_raw[:, :n0], gp.hyper, gp.standardizer)
    online = PlanningPosterior(start, inducing=16, capacity=gp.n, dtype=torch.float64)
    for i in range(n0, gp.n):
        online.append(gp.x_raw[:, i], gp.y_raw[:, i])
    refit = PlanningPosterior(gp, inducing=16, dtype=torch.float64)
    state, action, disturbance = _inputs(gp)
    # the exact first step: the same posterior up to rounding
    m1, v1 = online.predict(state, action, disturbance, 0)
    m2, v2 = refit.predict(state, action, disturbance, 0)
    np.testing.assert_allclose(m1, m2, atol=1e-9)
    np.testing.assert_allclose(v1, v2, atol=1e-9)
    # the sparse steps keep the fit's inducing inputs: DTC on them over all points, directly
    s, h = gp.standardizer, gp.hyper
    z_u = online._z[:, :16]
    z_all = online._z[:, : online.n]
    scale, noise = h.outputscale.detach(), h.noise.detach()

    def kern(a, b):
        return scale[:, None, None] * torch.exp(-0.5 * torch.cdist(a, b).square())

    k_uf, k_uu = kern(z_u, z_all), kern(z_u, z_u) + 1e-8 * scale[:, None, None] * torch.eye(16)
    sigma = torch.linalg.inv(k_uu + k_uf @ k_uf.transpose(-1, -2) / noise[:, None, None])
    beta = (sigma @ (k_uf @ online._resid[:, : online.n, None])).squeeze(-1) / noise[:, None]
    # the planner's mapped test inputs, without the two augmented columns
    m3, _ = online.predict(state, action, disturbance, 1)
    zx = online._mapped(disturbance, state, action)[..., :-2]  # (5, K, d)
    k_star = kern(zx.double(), z_u)
    expected = (k_star @ beta.unsqueeze(-1)).squeeze(-1) + h.prior_mean().detach()[:, None]
    expected = state + (expected * s.y_std[:, None] + s.y_mean[:, None]).T
    np.testing.assert_allclose(m3, expected, atol=1e-7)


def test_append_refuses_past_capacity(fitted) -> None:
    gp = fitted.gp
    post = PlanningPosterior(gp, inducing=16)
    with pytest.raises(ValueError, match="capacity"):
        post.append(gp.x_raw[:, 0], gp.y_raw[:, 0])


def test_bounded_indices_keep_the_newest_and_informative_old_points(fitted) -> None:
    gp = fitted.gp
    keep = bounded_indices(gp.hyper, gp.x, 100, 10)
    assert len(keep) == 100 and torch.all(keep[1:] > keep[:-1])
    np.testing.assert_array_equal(keep[10:], np.arange(gp.n - 90, gp.n))
    assert torch.all(keep[:10] < gp.n - 90)
    np.testing.assert_array_equal(bounded_indices(gp.hyper, gp.x, gp.n + 5, 10), np.arange(gp.n))


def _run(agent: CLUEAgent, days: int, fault=None) -> tuple[list, list]:
    env = FiveZoneEnv(city="Pittsburgh", period=("01-09", days))
    obs, _ = env.reset(seed=0)
    state, start, done = None, np.array([True]), False
    actions, sizes = [], []
    step = 0
    while not done:
        seen = obs if fault is None else fault(obs, step)
        action, state = agent.predict(seen, state=state, episode_start=start)
        record = agent.last_decision
        assert 0.0 <= record["learn_ms"] <= record["decision_ms"]  # the update, timed apart
        start = np.array([False])
        obs, _, terminated, truncated, _ = env.step(action)
        actions.append(action)
        sizes.append(agent.posterior.n)
        done = terminated or truncated
        step += 1
    return actions, sizes


def _unchecked(agent: CLUEAgent) -> CLUEAgent:
    """The sensor check off: its alarms (frequent with this small model) drop transitions,
    which is not what these tests count (tests/agents/planning/test_sensor_check.py is)."""
    agent.sensor_check = SensorCheck(h=math.inf)
    agent.shadow_check = SensorCheck(h=math.inf)
    return agent


def test_dataset_grows_every_step_refits_daily_and_never_passes_its_bound(data) -> None:
    agent = _unchecked(CLUEAgent.from_dataset(data, ONLINE))
    n0 = agent.posterior.n
    _, sizes = _run(agent, 3)
    assert max(sizes) <= ONLINE.max_points
    # the first decision has nothing to learn from; each transition waits DETECTION_STEPS
    # steps for the sensor check, then one point a step until the refit trims to
    # max_points − refit_every
    assert set(sizes[: DETECTION_STEPS + 1]) == {n0} and sizes[DETECTION_STEPS + 1] == n0 + 1
    assert agent.refits == (len(sizes) - 1 - DETECTION_STEPS) // ONLINE.refit_every
    assert agent.added == len(sizes) - 1 - DETECTION_STEPS and agent.skipped == 0
    assert min(sizes[100:]) >= ONLINE.max_points - ONLINE.refit_every
    assert agent.data_x.shape[1] == agent.posterior.n == agent.gp.n + agent._since_refit
    assert np.all(np.isfinite(agent.epsilon))


def test_static_agent_never_learns(data) -> None:
    agent = CLUEAgent.from_dataset(data, dataclasses.replace(ONLINE, online=False))
    n0 = agent.posterior.n
    _, sizes = _run(agent, 1)
    assert set(sizes) == {n0} and agent.added == 0 and agent.refits == 0


def test_same_seed_same_online_episode(data) -> None:
    a1, s1 = _run(CLUEAgent.from_dataset(data, ONLINE), 2)
    a2, s2 = _run(CLUEAgent.from_dataset(data, ONLINE), 2)
    np.testing.assert_array_equal(np.stack(a1), np.stack(a2))
    assert s1 == s2


def test_bad_readings_never_join_the_data(data) -> None:
    agent = _unchecked(CLUEAgent.from_dataset(data, ONLINE))

    def dropout(obs, step):
        obs = obs.copy()
        if 10 <= step < 20:
            obs[np.arange(obs.size)[agent.layout.groups["zone_temperature"]][1]] = np.nan
        return obs

    env_steps = 40
    env = FiveZoneEnv(city="Pittsburgh", period=("01-09", 1))
    obs, _ = env.reset(seed=0)
    state, start = None, np.array([True])
    for step in range(env_steps):
        action, state = agent.predict(dropout(obs, step), state=state, episode_start=start)
        start = np.array([False])
        obs, *_ = env.step(action)
    # transitions into, within and out of the dropout (steps 10..20 as ends) are skipped
    assert agent.skipped == 11
    assert agent.added == env_steps - 1 - 11 - DETECTION_STEPS
    assert torch.isfinite(agent.data_x).all()
