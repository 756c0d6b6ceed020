"""Training throughput of the model-free agents: env steps per second, per algorithm.

``python -m agents.model_free.bench [--steps 3000] [--algos ppo sac td3]`` trains each algorithm
with its shipped hyperparameters (no periodic evaluation, no progress bar, one torch thread)
and prints env steps/s over the whole run and over the part after ``learning_starts`` (SAC/TD3
act randomly and skip updates before it), plus the trained agent's ``predict`` time. One-day
episodes, so the updating rate has several episodes to be measured over; each new episode
costs ~0.14 s of env construction and warm-up (7-day training episodes amortise it 7×). A 30-minute
budget is about ``1800 × steps/s`` steps.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from agents.model_free.hyperparams import Algo

__all__ = ["bench", "main"]


def bench(algo: Algo, steps: int, env_id: str, seed: int = 0) -> dict[str, float]:
    """Train ``algo`` for ``steps`` env steps and time it.

    Returns:
        ``steps``, ``seconds`` (of ``model.learn``), ``steps_per_s`` (overall),
        ``updating_steps_per_s`` (between the first and last training episodes that end after
        ``learning_starts``; NaN with fewer than two), ``learning_starts``, ``predict_ms``
        (one unbatched ``SB3Agent.predict``).
    """
    import gymnasium as gym

    from agents.model_free.train import TrainConfig, train

    result = train(
        TrainConfig(
            algo=algo,
            env=env_id,
            steps=steps,
            seed=seed,
            eval_freq=0,
            progress=False,
            episode_days=1,
        )
    )
    warm = int(getattr(result.hyperparams, "learning_starts", 0))
    late = result.curve[(result.curve.source == "train") & (result.curve.timesteps > warm)]
    updating = float("nan")
    if len(late) >= 2:
        updating = (late.timesteps.iloc[-1] - late.timesteps.iloc[0]) / max(
            late.wall_seconds.iloc[-1] - late.wall_seconds.iloc[0], 1e-9
        )
    obs, _ = gym.make(env_id, period=("01-09", 1)).reset(seed=seed)
    result.agent.predict(obs)
    start = time.perf_counter()
    for _ in range(200):
        result.agent.predict(obs)
    return {
        "steps": float(result.timesteps),
        "seconds": result.seconds,
        "steps_per_s": result.steps_per_second,
        "updating_steps_per_s": updating,
        "learning_starts": float(warm),
        "predict_ms": (time.perf_counter() - start) / 200 * 1000,
    }


def main(argv: Sequence[str] | None = None) -> int:
    """Print the table; returns 0."""
    import torch

    from agents.model_free.hyperparams import ALGOS

    parser = argparse.ArgumentParser(
        prog="python -m agents.model_free.bench", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--steps", type=int, default=3000, help="env steps per algorithm")
    parser.add_argument("--algos", nargs="*", choices=ALGOS, default=list(ALGOS))
    parser.add_argument("--env", default="CLUE-5Zone-Pittsburgh-v0")
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    import envs  # noqa: F401  (registers the env ids)

    print(f"training throughput on {args.env}, one torch thread, 1-day episodes")
    print(
        f"{'algo':5} {'steps':>7} {'seconds':>8} {'steps/s':>8} {'updating steps/s':>16} "
        f"{'learning_starts':>15} {'predict ms':>10}"
    )
    for algo in args.algos:
        row = bench(algo, args.steps, args.env)
        print(
            f"{algo:5} {row['steps']:7.0f} {row['seconds']:8.1f} {row['steps_per_s']:8.0f} "
            f"{row['updating_steps_per_s']:16.0f} {row['learning_starts']:15.0f} "
            f"{row['predict_ms']:10.3f}",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
