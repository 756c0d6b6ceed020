"""Learning curves: reward and comfort-violation rate against environment steps.

:class:`agents.model_free.callbacks.LearningCurve` is an SB3 callback that keeps one row per
finished training episode (read from the ``info`` of Monitor and
:class:`~agents.model_free.wrappers.ComfortStats`) and one per evaluation on the held-out
period (``LearningCurve.record_eval``, called after each ``EvalCallback`` run).
:func:`plot_learning_curve` draws both as a PNG.

Columns of ``LearningCurve.to_frame()``: ``source`` (``train`` | ``eval``), ``timesteps``
(env steps so far, all training envs together), ``episode_reward`` (undiscounted, raw env
reward), ``episode_steps``, ``reward_per_day``, ``violation_rate``, ``violation_rate_occupied``,
``energy_kwh_per_day``, ``start_day`` (training episodes: day of the year; eval: NaN),
``wall_seconds`` (since training started).
"""

from __future__ import annotations

from os import PathLike

import pandas as pd

__all__ = ["COLUMNS", "plot_learning_curve"]

COLUMNS = (
    "source",
    "timesteps",
    "episode_reward",
    "episode_steps",
    "reward_per_day",
    "violation_rate",
    "violation_rate_occupied",
    "energy_kwh_per_day",
    "start_day",
    "wall_seconds",
)


def plot_learning_curve(curve: pd.DataFrame, path: str | PathLike[str], title: str = "") -> None:
    """Reward per simulated day and occupied violation rate against env steps, as a PNG.

    Training episodes are dots with a rolling mean over 10 episodes; evaluations on the
    held-out period are a line with markers.

    Args:
        curve: the ``LearningCurve.to_frame()`` table (:data:`COLUMNS`).
        path: the PNG to write.
        title: the figure title (e.g. the run name).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    panels = (
        ("reward_per_day", "reward per day"),
        ("violation_rate_occupied", "violation rate (occupied)"),
    )
    train, held_out = curve[curve.source == "train"], curve[curve.source == "eval"]
    for ax, (column, label) in zip(axes, panels, strict=True):
        if len(train):
            ax.plot(
                train.timesteps, train[column], ".", color="0.6", ms=3, label="training episodes"
            )
            ax.plot(
                train.timesteps,
                train[column].rolling(10, min_periods=1).mean(),
                color="C0",
                label="training (rolling mean of 10)",
            )
        if len(held_out):
            ax.plot(
                held_out.timesteps, held_out[column], "o-", color="C3", label="held-out evaluation"
            )
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[1].set_ylim(-0.02, 1.02)
    axes[1].set_xlabel("environment steps (15 min each)")
    axes[0].legend(loc="best", fontsize=8)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
