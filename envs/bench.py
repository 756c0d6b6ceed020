"""Simulation speed: ``python -m envs.bench [--years 1] [--num-envs 16]``.

Prints steps/s and seconds per simulated year (35,040 steps) through ``gymnasium.make`` with
its default wrappers (order enforcing, passive env checker) under a constant action, and
through ``gymnasium.make_vec`` with 16 envs: the native vector env (one process, infos as
arrays), Gymnasium's sync wrapper, and async across processes. One core:
the vector runs are timed per env-year so they compare with the single env.
"""

from __future__ import annotations

import argparse
import os
import time

import gymnasium as gym
import numpy as np

from envs.rules import STEPS_PER_DAY, YEAR_STEPS

# Registered by ``import envs`` (this module's package).
ENV_ID = "CLUE-5Zone-Pittsburgh-v0"
YEAR = YEAR_STEPS


def bench_single(years: int) -> tuple[float, float]:
    """(steps/s, s per simulated year) for one env through gymnasium.make."""
    env = gym.make(ENV_ID, period=("01-01", 365 * years))
    env.reset(seed=0)
    action = np.array([21.1] * 5 + [23.9] * 5, dtype=np.float32)
    env.step(action)  # first step: the passive checker's one-off checks
    n = YEAR * years - 1
    t0 = time.perf_counter()
    for _ in range(n):
        env.step(action)
    dt = time.perf_counter() - t0
    return n / dt, dt / n * YEAR


def bench_vector(num_envs: int, mode: str, days: int) -> tuple[float, float]:
    """(env-steps/s, s per simulated env-year) for make_vec with ``num_envs`` envs."""
    venv = gym.make_vec(ENV_ID, num_envs=num_envs, vectorization_mode=mode, period=("01-01", days))
    venv.reset(seed=0)
    action = np.tile(np.array([21.1] * 5 + [23.9] * 5, dtype=np.float32), (num_envs, 1))
    venv.step(action)
    n = days * STEPS_PER_DAY - 2
    t0 = time.perf_counter()
    for _ in range(n):
        venv.step(action)
    dt = time.perf_counter() - t0
    venv.close()
    rate = n * num_envs / dt
    return rate, YEAR / rate


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--years", type=int, default=1, help="simulated years for the single env")
    p.add_argument("--num-envs", type=int, default=16, help="envs for make_vec")
    p.add_argument("--vector-days", type=int, default=60, help="days per env for make_vec")
    args = p.parse_args(argv)
    print(f"clue-gym envs.bench on {os.cpu_count()} CPUs ({ENV_ID}, constant action)")
    rate, year = bench_single(args.years)
    print(
        f"gymnasium.make (default wrappers): {rate:,.0f} steps/s, {year:.3f} s per simulated year"
    )
    for mode in ("vector_entry_point", "sync", "async"):
        rate, year = bench_vector(args.num_envs, mode, args.vector_days)
        print(
            f"make_vec {args.num_envs} envs ({mode}): {rate:,.0f} env-steps/s, {year:.3f} s "
            "per simulated env-year"
        )


if __name__ == "__main__":
    main()
