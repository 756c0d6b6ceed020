"""What heating and cooling cost the planner believes, against what the episodes show:
``python -m leaderboard.power_fit``.

Every planning agent prices its setpoints with :class:`agents.planning.reward.EffortPowerModel`
(watts per kelvin of heating and cooling effort per zone), fitted once on the metered 7-day
history before the period. ``python -m leaderboard.power_fit --suite paper --city Pittsburgh
--period jul`` fits the same model on that history (collected again, as the agent's seed 0
collects it) and on each agent's episode logs of that city-period (the step's start
temperature is the previous row's; seeds pooled), and prints the coefficients side by side
with the share of steps that had any heating or cooling effort (what the fit could learn
from) and how much of the episode's power each fit explains (R² on the episode).
``--model deadband`` fits :class:`agents.planning.reward.DeadbandPowerModel` instead (its
effort prices printed; the holding terms are its own). A
coefficient learned from a history where an effort is rare is a guess; where the episode's
own fit differs from it, the planner priced that effort wrongly all month. A diagnosis, not a
tuning tool: it reads the months the leaderboard reports. The logs are not committed; a fresh
checkout reruns the jobs first.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

import numpy as np
import pandas as pd

from agents.planning.reward import (
    POWER_MODELS,
    EffortPowerModel,
    dataset_transitions,
    fit_transitions,
    predict_power,
)
from envs import N_ZONES

__all__ = ["episode_transitions", "fit_table", "main"]

_ZONES = range(1, N_ZONES + 1)
EFFORT_SEEN = 0.05
"""K of effort above which a step counts as one the fit could learn that effort from."""


def episode_transitions(log: pd.DataFrame) -> tuple[np.ndarray, ...]:
    """``(temperature (n, 5), next_temperature (n, 5), action (n, 10), outdoor (n,),
    occupied (n, 5), power_w (n,))`` of a per-step log: each row's end temperature, setpoints,
    occupied zones and power with the temperature its step started from (the previous row's
    end; the first row, whose start the log does not hold, is dropped)."""
    temps = log[[f"zone_temperature_{z}" for z in _ZONES]].to_numpy(float)
    heating = log[[f"heating_setpoint_{z}" for z in _ZONES]].to_numpy(float)
    cooling = log[[f"cooling_setpoint_{z}" for z in _ZONES]].to_numpy(float)
    occupied = log[[f"occupied_{z}" for z in _ZONES]].to_numpy(float)
    action = np.hstack([heating, cooling])
    return (
        temps[:-1],
        temps[1:],
        action[1:],
        log["outdoor_temperature"].to_numpy(float)[1:],
        occupied[1:],
        log["power_w"].to_numpy(float)[1:],
    )


def _row(kind: str, data: tuple[np.ndarray, ...], episode: tuple) -> dict:
    model = fit_transitions(kind, *data)
    regressors = EffortPowerModel.design(data[0], data[2], data[3])
    heat, cool = regressors[:, :N_ZONES], regressors[:, N_ZONES : 2 * N_ZONES]
    predicted = predict_power(model, *episode)
    power = episode[-1]
    r2 = 1.0 - float(np.sum((power - predicted) ** 2) / np.sum((power - power.mean()) ** 2))
    heating, cooling = (
        (model.heating, model.cooling)
        if isinstance(model, EffortPowerModel)
        else (model.zone[0], model.zone[1])
    )
    row = {f"heat_{z}": heating[z - 1] for z in _ZONES}
    row |= {f"cool_{z}": cooling[z - 1] for z in _ZONES}
    row["heat_seen"] = 100.0 * float((heat > EFFORT_SEEN).mean())
    row["cool_seen"] = 100.0 * float((cool > EFFORT_SEEN).mean())
    row["r2_episode"] = r2
    return row


def fit_table(
    history: tuple[np.ndarray, ...],
    logs: dict[str, list[pd.DataFrame]],
    reference: str,
    kind: str = "effort",
) -> pd.DataFrame:
    """One row per source (``"history"``, then each label): the ``kind`` power model
    (:data:`~agents.planning.reward.POWER_MODELS`) fitted on it, its W/K of heating and
    cooling effort per zone, the % of steps with each effort, and R² of the fit on the
    episodes of ``reference`` (a label of ``logs``). ``history`` is a tuple as
    :func:`episode_transitions` returns."""
    if kind not in POWER_MODELS:
        raise ValueError(f"kind must be one of {POWER_MODELS}, got {kind!r}")
    episodes = {
        label: tuple(
            np.concatenate(parts) for parts in zip(*map(episode_transitions, group), strict=True)
        )
        for label, group in logs.items()
    }
    if reference not in episodes:
        raise ValueError(f"no logs of {reference!r}; give one of {sorted(episodes)}")
    sources = {"history": history, **episodes}
    rows = {name: _row(kind, data, episodes[reference]) for name, data in sources.items()}
    return pd.DataFrame(rows).T


def main(argv: Sequence[str] | None = None) -> None:
    from agents.data import collect
    from leaderboard import episode_logs

    parser = argparse.ArgumentParser(
        prog="python -m leaderboard.power_fit", description=__doc__.split("\n\n")[0]
    )
    episode_logs.add_arguments(parser)
    parser.add_argument(
        "--labels", nargs="*", default=["clue", "clue-static"], help="Agents (default: CLUE's)."
    )
    parser.add_argument("--days", type=int, default=7, help="Days of history (default: 7).")
    parser.add_argument(
        "--model", choices=POWER_MODELS, default="effort", help="The power model to fit."
    )
    args = parser.parse_args(argv)
    found = episode_logs.city_period_logs(
        args.suite, args.out, args.city, args.period, args.labels, sweeps=True
    )
    logs, env_id = found.logs, found.env_id
    if env_id is None or not logs:
        parser.error(
            f"no per-step logs of {', '.join(args.labels)} for {args.city}, {args.period} in "
            f"{found.directory} (logs are not committed; rerun the jobs first)"
        )
    from clue_gym.harness import parse_period

    before = parse_period(args.period) if ":" in args.period else args.period
    history = dataset_transitions(collect(env_id, days=args.days, before=before, seed=0))
    table = fit_table(history, logs, args.labels[0], args.model)
    print(
        f"{args.model} power model, W per K of effort by zone: {args.city}, {args.period}; the "
        f"{args.days}-day history before it (seed 0) and each agent's episodes "
        f"({', '.join(f'{k} ({len(v)})' for k, v in logs.items())}); heat_seen / cool_seen: % "
        f"of steps with that effort > {EFFORT_SEEN} K; r2_episode: R² of each fit on "
        f"{args.labels[0]}'s episodes"
    )
    print(table.to_string(float_format=lambda v: f"{v:.2f}" if abs(v) < 10 else f"{v:.0f}"))


if __name__ == "__main__":
    main()
