"""EnergyPlus env speed: ``python -m envs.energyplus.bench [--city Pittsburgh] [--days 365]``.

A simulated year of ``CLUE-5Zone-<City>-EnergyPlus-v0`` step by step through
``gymnasium.make`` (default wrappers) under the building's own schedule (the rule-based
controller, clipped to the action space's [15, 30] °C, as the RC env's ``DefaultSchedule``
sends it): prints the reset (EnergyPlus's start and warm-up), the steps and their sum, and
the same year of the RC env for comparison. Needs the ``energyplus`` extra.
"""

from __future__ import annotations

import argparse
import os
import time

import gymnasium as gym
import numpy as np

from envs.energyplus.setpoints import SetpointSchedule
from envs.rules import STEPS_PER_DAY


def bench_year(env_id: str, days: int) -> tuple[float, float, int]:
    """(reset s, steps s, steps) of ``days`` days from Jan 1 under the building's schedule."""
    schedule = SetpointSchedule.building_default()
    actions = np.concatenate([schedule.heating, schedule.cooling], axis=1).astype(np.float32)
    t0 = time.perf_counter()
    env = gym.make(env_id, period=("01-01", days))
    env.reset(seed=0)
    reset = time.perf_counter() - t0
    n = days * STEPS_PER_DAY
    t0 = time.perf_counter()
    for i in range(n):
        env.step(actions[i])
    steps = time.perf_counter() - t0
    env.close()
    return reset, steps, n


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--city", default="Pittsburgh", help="Pittsburgh, Tucson or NewYork")
    p.add_argument("--days", type=int, default=365, help="days from Jan 1 (default a year)")
    args = p.parse_args(argv)
    print(f"clue-gym envs.energyplus.bench on {os.cpu_count()} CPUs, {args.days} days from Jan 1")
    for env_id in (f"CLUE-5Zone-{args.city}-EnergyPlus-v0", f"CLUE-5Zone-{args.city}-v0"):
        reset, steps, n = bench_year(env_id, args.days)
        print(
            f"{env_id}: reset {reset:.2f} s, {n:,} steps {steps:.2f} s ({n / steps:,.0f} "
            f"steps/s), {reset + steps:.2f} s in all"
        )


if __name__ == "__main__":
    main()
