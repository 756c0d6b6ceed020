"""CLUE's speed and accuracy figures: ``python -m agents.clue.bench [--accuracy]``.

Prints, for Pittsburgh with 7 days of history before January (672 points per zone):

* fine-tuning time from the shipped meta prior (200 Adam steps) and the meta-training time
  recorded with the prior (``python -m agents.clue.meta_kernel`` measures it);
* the decision time of the full configuration (K = 1000, H = 20, 5 zones) over decisions of a
  January day, beside a straightforward GPyTorch implementation in the same run (the same
  planner calling the ExactGP's ``model(x)`` at every horizon step);
* the error of the sparse posterior used after the first step, against the exact posterior on
  the same rollouts;
* online CLUE's own costs, apart from the decision: one transition's posterior update
  (:meth:`PlanningPosterior.append`) as D_B grows from 672 to 1,344 points, and one daily
  re-fine-tune (:meth:`CLUEAgent.refit`: trim, 50 Adam steps, ε, posterior) at 1,344;
* how it scales with the history (``--points``, default 672 and 2,880 points a zone): the
  fit, the decision, the update per transition and the re-fine-tune at each size. 10,000
  points a zone do not fit this machine's 24 GiB with the exact first step: its posterior
  keeps L⁻¹ and L⁻ᵀ in float64 and two float32 copies, 5 × n² each (12 GB at n = 10,000),
  beside the fit's own n² matrices;
* with ``--profile``: each size's decisions again under cProfile, the planner's and the
  posterior's functions by cumulative time (where a decision's time goes);
* with ``--accuracy``: one-step MAE over the 30 following days for persistence, GP from
  scratch, GP-M zero-shot and fine-tuned (both losses), and change vs next-temperature targets.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import torch

from agents.clue.agent import CLUEAgent, CLUEConfig
from agents.clue.gp import GPDynamics, KernelHyperparameters
from agents.clue.meta_kernel import load_prior, prior_metadata
from agents.clue.posterior import PlanningPosterior
from agents.features import transitions, zone_inputs
from envs import FiveZoneEnv
from envs.rules import STEPS_PER_DAY

CITY = "Pittsburgh"  # agents import envs only: the env by city, not by registered id


class GPyTorchModel:
    """The straightforward path: GPyTorch's ExactGP ``model(x)`` at every horizon step."""

    def __init__(self, gp: GPDynamics) -> None:
        self.gp, self.model = gp, gp.gpytorch_model()

    @torch.no_grad()
    def predict(self, state, action, disturbance, step):
        x = zone_inputs(disturbance.double(), state.double(), action.double())
        f = self.model(self.gp.standardizer.inputs(x))
        s = self.gp.standardizer
        mean = f.mean * s.y_std[:, None] + s.y_mean[:, None]
        var = f.variance * s.y_std[:, None] ** 2
        return (state + mean.T.float()), var.T.float()


class ErrorProbe:
    """Runs the exact posterior beside the fast one and records their differences."""

    def __init__(self, fast: PlanningPosterior, exact: PlanningPosterior) -> None:
        self.fast, self.exact = fast, exact
        self.mean_err: list[float] = []
        self.sigma_err: list[float] = []

    def predict(self, state, action, disturbance, step):
        mean, var = self.fast.predict(state, action, disturbance, step)
        if step > 0:
            m, v = self.exact.predict(state, action, disturbance, 0)
            self.mean_err.append(float((mean - m).abs().mean()))
            self.sigma_err.append(float((var.sqrt() - v.sqrt()).abs().mean()))
        return mean, var


def _day_observations(steps: int) -> list[np.ndarray]:
    env = FiveZoneEnv(city=CITY, period=("01-09", 1))
    obs, _ = env.reset(seed=0)
    out = []
    for _ in range(steps):
        out.append(obs)
        obs, _, _, truncated, _ = env.step(np.array([21.1] * 5 + [23.9] * 5, dtype=np.float32))
        if truncated:
            break
    env.close()
    return out


def _decisions(agent: CLUEAgent, observations: list[np.ndarray]) -> list[float]:
    times, state = [], None
    for i, obs in enumerate(observations):
        t0 = time.perf_counter()
        _, state = agent.predict(obs, state=state, episode_start=np.array([i == 0]))
        times.append(1e3 * (time.perf_counter() - t0))
    return times


def speed(threads: int, decisions: int, baseline_decisions: int) -> None:
    from agents.data import collect

    data = collect(CITY, days=7, before="jan", seed=0)
    x, y = transitions(
        data.observations, data.actions, data.next_zone_temperature, data.forecast_steps
    )
    hyper, standardizer = load_prior()
    gp = GPDynamics(x, y, hyper, standardizer)
    t0 = time.perf_counter()
    gp.learn_kernel(200, loss=CLUEConfig.loss)
    finetune = time.perf_counter() - t0
    meta = prior_metadata()
    print(f"training points per zone: {gp.n}")
    print(f"fine-tuning (200 Adam steps, loss {CLUEConfig.loss}): {finetune:.1f} s")
    print(
        f"meta-training (recorded with the shipped prior): {meta['meta_learning_seconds']} s "
        f"over {meta['tasks']} tasks + {meta['data_seconds']} s data, "
        f"{meta['torch_threads']} thread(s)"
    )
    # static: the bench's observations come from fixed setpoints, not from the agent's actions,
    # so an online agent would learn wrong transitions from them (online costs: online_costs)
    agent = CLUEAgent.from_dataset(data, CLUEConfig(online=False))
    obs = _day_observations(28 + decisions)[28:]  # from 07:00
    fast = _decisions(agent, obs)
    print(
        f"decision, full config (K=1000, H=20, 5 zones, {gp.n} points): median "
        f"{statistics.median(fast):.1f} ms, p90 {np.percentile(fast, 90):.1f} ms over "
        f"{len(fast)} decisions, {threads} thread(s)"
    )
    slow_agent = CLUEAgent.from_dataset(data, CLUEConfig(online=False))
    slow_agent.model = GPyTorchModel(slow_agent.gp)
    slow = _decisions(slow_agent, obs[:baseline_decisions])
    print(
        f"decision, straightforward GPyTorch model(x) per step: median "
        f"{statistics.median(slow):.0f} ms over {len(slow)} decisions"
    )
    print("threshold translation on held-out days of the history (Eq. 11, Table 3):")
    print(agent.threshold_table().to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    probe = ErrorProbe(agent.posterior, PlanningPosterior(agent.gp, exact_steps=10**6))
    agent.model = probe
    _decisions(agent, obs[:10])
    print(
        f"sparse posterior after step 1 (m={agent.posterior.n_inducing}) vs exact, along the "
        f"rollouts: mean |Δμ| {np.mean(probe.mean_err):.4f} °C, mean |Δσ| "
        f"{np.mean(probe.sigma_err):.4f} °C"
    )


def online_costs() -> None:
    """The posterior update per transition from 672 to 1,344 points, and one re-fine-tune."""
    from agents.data import collect

    data = collect(CITY, days=14, before="jan", seed=0)
    agent = CLUEAgent.from_dataset(data, CLUEConfig(days=14))
    x, y = agent.data_x, agent.data_y
    start = GPDynamics(x[:, :672], y[:, :672], agent.gp.hyper, agent.gp.standardizer)
    post = PlanningPosterior(start, capacity=x.shape[1])
    times = []
    for i in range(672, x.shape[1]):
        t0 = time.perf_counter()
        post.append(x[:, i], y[:, i])
        times.append(1e3 * (time.perf_counter() - t0))
    print(
        f"online update per transition: median {statistics.median(times[:50]):.1f} ms at "
        f"672-722 points, {statistics.median(times[-50:]):.1f} ms at {x.shape[1] - 50}-"
        f"{x.shape[1]} points"
    )
    t0 = time.perf_counter()
    agent.refit()
    print(
        f"daily re-fine-tune at {x.shape[1]} points (trim to {agent.posterior.n}, "
        f"{agent.config.refit_iterations} Adam steps, ε, posterior): "
        f"{time.perf_counter() - t0:.1f} s"
    )


def _profiled_decisions(agent: CLUEAgent, observations: list[np.ndarray]) -> None:
    """Where a decision's time goes: the decisions under cProfile, the planner's and the
    posterior's functions by cumulative time (the rest is the interpreter and torch)."""
    import cProfile
    import io
    import pstats

    profiler = cProfile.Profile()
    profiler.enable()
    _decisions(agent, observations)
    profiler.disable()
    out = io.StringIO()
    stats = pstats.Stats(profiler, stream=out).sort_stats("cumulative")
    stats.print_stats(r"agents/(clue|planning)/", 14)
    print("\n".join(line for line in out.getvalue().splitlines() if line.strip()))


def scaling(points: list[int], decisions: int, profile: bool = False) -> None:
    """Fit, decision, online update and re-fine-tune at each history size (points per zone).

    The agent is fitted on ``ceil(n / 96)`` days before January (``n`` rounded up to whole
    days); decisions as in :func:`speed` (static agent, fixed-setpoint observations); the
    update appends the last 50 transitions to a posterior of the others; the re-fine-tune
    keeps all ``n`` (``max_points`` above them). ``profile``: then the same decisions under
    cProfile (:func:`_profiled_decisions`)."""
    import math

    from agents.data import collect

    for n in points:
        days = math.ceil(n / STEPS_PER_DAY)
        data = collect(CITY, days=days, before="jan", seed=0)
        config = CLUEConfig(days=days, online=False, max_points=(days + 2) * STEPS_PER_DAY)
        t0 = time.perf_counter()
        agent = CLUEAgent.from_dataset(data, config)
        fit = time.perf_counter() - t0
        obs = _day_observations(28 + decisions)[28:]
        times = _decisions(agent, obs)
        x, y = agent.data_x, agent.data_y
        m = agent.posterior.n
        post = PlanningPosterior(
            GPDynamics(x[:, : m - 50], y[:, : m - 50], agent.gp.hyper, agent.gp.standardizer),
            capacity=m,
        )
        update = []
        for i in range(m - 50, m):
            t1 = time.perf_counter()
            post.append(x[:, i], y[:, i])
            update.append(1e3 * (time.perf_counter() - t1))
        t2 = time.perf_counter()
        agent.refit()
        refit = time.perf_counter() - t2
        print(
            f"n = {m} points a zone ({days} days): fit {fit:.1f} s; decision median "
            f"{statistics.median(times):.1f} ms (p90 {np.percentile(times, 90):.1f}); online "
            f"update {statistics.median(update):.1f} ms a transition; re-fine-tune "
            f"({config.refit_iterations} Adam steps, ε, posterior) {refit:.1f} s"
        )
        if profile:
            _profiled_decisions(agent, obs)


def accuracy() -> None:
    from agents.data import collect

    train = collect(CITY, days=7, before="jan", seed=0)
    test = collect(CITY, days=30, before=(32, 1), seed=1)
    print("one-step MAE (°C) on Jan 1–30, trained on Dec 25–31 (672 points per zone):")
    for target in ("change", "next"):
        x, y = transitions(
            train.observations,
            train.actions,
            train.next_zone_temperature,
            train.forecast_steps,
            target,
        )
        xt, yt = transitions(
            test.observations, test.actions, test.next_zone_temperature, test.forecast_steps, target
        )
        temp_t = torch.as_tensor(test.zone_temperature, dtype=torch.float64).T
        truth = yt if target == "change" else yt - temp_t
        if target == "change":
            print(f"  persistence (no change): {float(truth.abs().mean()):.3f}")
        runs: list[tuple[str, str | None, int, str]] = [
            ("GP scratch, mse, 800 steps", None, 800, "mse")
        ]
        if target == "change":
            runs += [
                ("GP-M zero-shot", "meta", 0, "mse"),
                ("GP-M + 200 mse", "meta", 200, "mse"),
                ("GP-M + 200 mll", "meta", 200, "mll"),
            ]
        for name, prior, iters, loss in runs:
            hyper, std = load_prior() if prior else (KernelHyperparameters(), None)
            gp = GPDynamics(x, y, hyper, std, target)
            gp.learn_kernel(iters, loss=loss)
            mean, _ = gp.predict_exact(xt)
            pred = mean if target == "change" else mean - temp_t
            print(f"  target {target:6s} {name:28s}: {float((pred - truth).abs().mean()):.3f}")


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description="CLUE speed (and accuracy) benchmark.")
    p.add_argument("--threads", type=int, default=2, help="torch threads (default 2)")
    p.add_argument("--decisions", type=int, default=40)
    p.add_argument("--baseline-decisions", type=int, default=3)
    p.add_argument("--accuracy", action="store_true", help="also the one-step accuracy table")
    p.add_argument(
        "--profile",
        action="store_true",
        help="also profile the decisions at each --points size (cProfile, cumulative time)",
    )
    p.add_argument(
        "--points",
        type=int,
        nargs="*",
        default=[672, 2880],
        help="history sizes (points a zone) for the scaling lines (default: 672 2880; none: "
        "skip them)",
    )
    args = p.parse_args(argv)
    torch.set_num_threads(args.threads)
    print(
        f"clue-gym agents.clue.bench, {CITY}, torch {torch.__version__}, {args.threads} thread(s)"
    )
    speed(args.threads, args.decisions, args.baseline_decisions)
    online_costs()
    if args.points:
        print("scaling with the history (fit, decision, online update, re-fine-tune):")
        scaling(args.points, args.decisions, args.profile)
    if args.accuracy:
        accuracy()


if __name__ == "__main__":
    main()
