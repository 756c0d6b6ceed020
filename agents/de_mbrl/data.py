"""Histories longer than the TMY year, for DE-MBRL's 183 days to 120,000 steps (~3.4 years).

:func:`agents.data.collect` records at most the year less the evaluated days
(:func:`agents.data.history_limit`: 334 days before January, 334 before July): the weather file
holds one year, and a longer window would wrap around into the evaluated days, which the
episode then replays with the same weather (a leak). Longer histories repeat the year in
chunks of at most that many days (:func:`history_chunks`): chunk 0 is exactly
``collect(env, days=min(days, limit), before=period, seed=seed)`` (the same data CLUE would get
for those days), and every earlier "year" i ≥ 1 records the next days again just before the
evaluated period, with the env's weather noise switched on and seed ``seed + i``, so the
setpoint overrides and the outdoor temperature and humidity (Sinergym-style Ornstein–Uhlenbeck
noise) differ from year to year. No chunk contains an evaluated calendar day (tested for 7,
183, 365 and 1,250 days before January and July). The days just before the period (the env's
warm-up days) are history: the building ran them under its schedule before the agent took
over, as in the paper's 7 days. Chunks are concatenated oldest first, so the history always
ends just before the evaluated period.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from agents.data import Dataset, collect, env_period, history_limit
from envs import CITIES

__all__ = ["YEAR_DAYS", "collect_history", "history_chunks"]

YEAR_DAYS = 365


def _chunk_env(env: Any, repeat: int) -> tuple[Any, dict[str, Any] | None]:
    """What to pass to ``collect`` for year ``repeat``: the env itself for year 0, else its id
    with the env's own arguments and weather noise on. A directly constructed ``FiveZoneEnv``
    (no spec) of the shipped building is remade from its city and main arguments."""
    base, spec = env.unwrapped, env.unwrapped.spec
    if spec is not None:
        if repeat == 0:
            return env, None
        kwargs = {k: v for k, v in spec.kwargs.items() if k not in ("period", "city")}
        return spec.id, {**kwargs, "weather_noise": True}
    if base.building_file is not None or base.city not in CITIES:
        raise TypeError(
            "this env was not made by gymnasium.make and is not the shipped "
            "building in a named city; make it with gymnasium.make so that its "
            "id and arguments can be reused"
        )
    return base.city, {
        "forecast_steps": base.forecast_steps,
        "reward": base.reward_mode,
        "shared_setpoints": base.shared_setpoints,
        "forecast_noise": base.forecast_noise,
        "weather_noise": bool(repeat) or base.weather_noise,
    }


def history_chunks(before: str | tuple, days: int) -> list[int]:
    """The days of each repeated year of a ``days``-day history before ``before``, newest
    first: as many chunks of :func:`agents.data.history_limit` days (at most
    :data:`YEAR_DAYS`) as it takes, so none wraps into the evaluated days."""
    if days < 1:
        raise ValueError(f"days must be >= 1, got {days}")
    cap = min(YEAR_DAYS, history_limit(before))
    if cap < 1:
        raise ValueError(
            f"no day of the TMY year is left before {before!r} that the episode does not "
            f"run; evaluate a shorter period to have a history"
        )
    full, rest = divmod(int(days), cap)
    return [cap] * full + ([rest] if rest else [])


def collect_history(
    env: Any, days: int, seed: int = 0, perturb: bool = True, progress: bool = False
) -> Dataset:
    """``days`` days of transitions ending just before ``env``'s period (any number of days).

    Args:
        env: the evaluated env: made by ``gymnasium.make``, or a ``FiveZoneEnv`` of the
            shipped building and a city's weather.
        days: days of history, >= 1.
        seed: seed of year 0; year i uses ``seed + i``.
        perturb: record with operator overrides (see :mod:`agents.data`).
        progress: show tqdm bars.

    Returns:
        One :class:`~agents.data.Dataset`, oldest rows first; its provenance lists the chunks.
    """
    if days < 1:
        raise ValueError(f"days must be >= 1, got {days}")
    before = env_period(env)
    chunks = []
    for repeat, n in enumerate(history_chunks(before, days)):
        source, kwargs = _chunk_env(env, repeat)
        chunks.append(
            collect(
                source,
                days=n,
                before=before,
                seed=seed + repeat,
                perturb=perturb,
                env_kwargs=kwargs,
                progress=progress,
            )
        )
    if len(chunks) == 1:
        return chunks[0]
    chunks.reverse()  # oldest first
    arrays = {
        name: np.concatenate([getattr(c, name) for c in chunks])
        for name in ("observations", "actions", "next_zone_temperature", "power_w", "reward")
    }
    return Dataset(
        **arrays,
        forecast_steps=chunks[0].forecast_steps,
        provenance={"days": int(days), "chunks": [c.provenance for c in chunks]},
    )
