"""Whole-episode timings per agent: ``python -m leaderboard.bench [--agents ...] [--period jan]``.

Each agent runs one episode (default: Pittsburgh's January, seed 0) built as the leaderboard
builds it: setup is :func:`clue_gym.agents_registry.make_agent` (data collection and fitting,
DE-MBRL's training, a policy file's loading), the episode is
:func:`clue_gym.harness.run_episodes` (every decision, and online CLUE's learning, inside the
agent's ``predict``). On ``--threads`` torch threads (default 1, as a leaderboard worker runs).
Run it on an otherwise idle machine: the figures are wall-clock times.

Prints one row per agent: setup and episode seconds, their total, the decision's median and
95th percentile (ms, from the per-step log's ``decision_ms``) and the steps.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

#: (label, registered agent, options): the paper suite's episode agents, PPO and SAC from their
#: shipped policy files (their training is a job of its own, timed by ``clue-gym train``)
AGENTS: tuple[tuple[str, str, dict[str, Any]], ...] = (
    ("default-schedule", "default-schedule", {}),
    ("sinergym-rbc", "sinergym-rbc", {}),
    ("clue", "clue", {}),
    ("clue-static", "clue-static", {}),
    ("clue-no-cb", "clue-no-cb", {}),
    ("de-mbrl-7d", "de-mbrl", {"days": 7}),
    ("oracle-mpc", "oracle-mpc", {}),
    ("ppo (pretrained)", "ppo", {"model": "pretrained:ppo-pittsburgh"}),
    ("sac (pretrained)", "sac", {"model": "pretrained:sac-pittsburgh"}),
)


@dataclass(frozen=True)
class Timing:
    """One agent's episode: seconds of setup and of the episode, decision ms quantiles."""

    label: str
    setup_s: float
    episode_s: float
    decision_ms_median: float
    decision_ms_p95: float
    steps: int
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def total_s(self) -> float:
        return self.setup_s + self.episode_s


def time_agent(
    label: str,
    agent: str,
    options: dict[str, Any],
    city: str,
    period: str,
    seed: int = 0,
    energyplus: bool = False,
    bare: bool = False,
) -> Timing:
    """Build ``agent`` for ``city``'s env over ``period`` and run one episode, timed; on
    EnergyPlus's env (``CLUE-5Zone-<City>-EnergyPlus-v0``) with ``energyplus``; with ``bare``
    as a plain Gymnasium loop (``predict``, ``step``), without the harness's per-step log."""
    import dataclasses

    import gymnasium as gym
    import numpy as np

    from clue_gym.agents_registry import agent_spec
    from clue_gym.harness import parse_period, run_episodes
    from clue_gym.registration import CITY_OF_ID, ENERGYPLUS_IDS, RC_ENV_IDS

    spec = agent_spec(agent)
    config_cls = spec.resolve_config_cls()
    config = config_cls(**options) if dataclasses.is_dataclass(config_cls) else config_cls()
    ids = ENERGYPLUS_IDS if energyplus else RC_ENV_IDS
    env_id = next(i for i in ids if CITY_OF_ID[i] == city)
    env = gym.make(env_id, period=parse_period(period))
    try:
        t0 = time.perf_counter()
        built = spec.make(env, config)
        t1 = time.perf_counter()
        if bare:
            ms = _bare_episode(built, env, seed)
        else:
            log = run_episodes(built, env, seed=seed, episodes=1, progress=False, desc=label)
            ms = log["decision_ms"].to_numpy(dtype=float)
        t2 = time.perf_counter()
    finally:
        env.close()
    return Timing(
        label,
        t1 - t0,
        t2 - t1,
        float(np.median(ms)),
        float(np.percentile(ms, 95)),
        len(ms),
    )


def _bare_episode(agent: Any, env: Any, seed: int) -> Any:
    """One episode as a Gymnasium loop; returns each decision's ms."""
    import numpy as np

    obs, _ = env.reset(seed=seed)
    state, start, done, ms = None, np.ones((1,), dtype=bool), False, []
    while not done:
        t0 = time.perf_counter()
        action, state = agent.predict(obs, state=state, episode_start=start, deterministic=True)
        ms.append((time.perf_counter() - t0) * 1000.0)
        start = np.zeros((1,), dtype=bool)
        obs, _, terminated, truncated, _ = env.step(action)
        done = bool(terminated or truncated)
    return np.array(ms)


def format_rows(rows: Sequence[Timing]) -> str:
    """A plain-text table of the timings."""
    head = (
        f"{'agent':<18} {'setup s':>8} {'episode s':>10} {'total s':>8} "
        f"{'decision ms (median)':>21} {'p95':>7} {'steps':>6}"
    )
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(
            f"{r.label:<18} {r.setup_s:8.1f} {r.episode_s:10.1f} {r.total_s:8.1f} "
            f"{r.decision_ms_median:21.1f} {r.decision_ms_p95:7.1f} {r.steps:6d}"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    import torch

    labels = [a[0] for a in AGENTS]
    parser = argparse.ArgumentParser(
        prog="python -m leaderboard.bench", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument(
        "--agents", nargs="+", choices=labels, default=labels, help="Labels to time."
    )
    from clue_gym.registration import CITY_OF_ID

    parser.add_argument(
        "--city", default="Pittsburgh", choices=sorted(CITY_OF_ID.values()), help="City key."
    )
    parser.add_argument("--period", default="jan", help="Period (default: jan).")
    parser.add_argument("--threads", type=int, default=1, help="Torch threads (default: 1).")
    parser.add_argument(
        "--energyplus",
        action="store_true",
        help="Run on EnergyPlus's env, CLUE-5Zone-<City>-EnergyPlus-v0 (the energyplus extra).",
    )
    parser.add_argument(
        "--bare",
        action="store_true",
        help="Time the episode as a plain predict/step loop, without the harness's step log.",
    )
    args = parser.parse_args(argv)
    if args.threads < 1:
        parser.error(f"--threads must be >= 1, got {args.threads}")
    from clue_gym.harness import parse_period

    try:
        parse_period(args.period)
    except ValueError as error:
        parser.error(f"--period: {error}")
    torch.set_num_threads(args.threads)
    print(
        f"one episode per agent: {args.city}{' (EnergyPlus)' if args.energyplus else ''}, "
        f"{args.period}, seed 0, {args.threads} torch "
        f"thread(s); setup = data collection + fitting (or training, or loading)"
    )
    rows: list[Timing] = []
    print(format_rows(rows), flush=True)
    for label, agent, options in AGENTS:
        if label in args.agents:
            timing = time_agent(
                label,
                agent,
                options,
                args.city,
                args.period,
                energyplus=args.energyplus,
                bare=args.bare,
            )
            rows.append(timing)
            print(format_rows(rows).splitlines()[-1], flush=True)
    print()
    print(format_rows(rows))


if __name__ == "__main__":
    main()
