"""EnergyPlus env speed: ``python -m envs.energyplus.bench [--city Pittsburgh] [--days 365]``.

A simulated year of ``CLUE-5Zone-<City>-EnergyPlus-v0`` step by step through
``gymnasium.make`` (default wrappers) under the building's own schedule (the rule-based
controller, clipped to the action space's [15, 30] °C, as the RC env's ``DefaultSchedule``
sends it): prints the reset (EnergyPlus's start and warm-up), the steps and their sum; then
where the time goes: the same year through :class:`~envs.energyplus.cosim.CoSimulation`
alone (no env, no wrappers), EnergyPlus's batch replay of the same setpoints (no
step-by-step hand-over at all: EnergyPlus's own cost, plus its CSV output), EnergyPlus alone
(the co-simulation's model under the building's own schedule, no callbacks: its floor), the
env's own work with EnergyPlus's outputs of that year replayed to it (no EnergyPlus: what
the env adds per step, measured apart), and the RC env. Needs the ``energyplus`` extra.
"""

from __future__ import annotations

import argparse
import os
import time

import gymnasium as gym
import numpy as np

from envs.energyplus.setpoints import SetpointSchedule
from envs.rules import STEPS_PER_DAY


def _schedule_actions() -> np.ndarray:
    """The year's env actions ``(35040, 10)`` of the building's schedule (heating, cooling)."""
    schedule = SetpointSchedule.building_default()
    return np.concatenate([schedule.heating, schedule.cooling], axis=1).astype(np.float32)


def bench_year(env_id: str, days: int) -> tuple[float, float, int]:
    """(reset s, steps s, steps) of ``days`` days from Jan 1 under the building's schedule."""
    actions = _schedule_actions()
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


def bench_cosimulation(city: str, days: int) -> tuple[float, float, list]:
    """(start s, steps s, the steps' outputs) of ``days`` days through the co-simulation
    alone."""
    from envs.energyplus.cosim import CoSimulation
    from envs.weather import city_epw

    schedule = SetpointSchedule.building_default()
    t0 = time.perf_counter()
    with CoSimulation(city_epw(city), start_step=0, n_steps=days * STEPS_PER_DAY) as sim:
        sim.start()
        start = time.perf_counter() - t0
        outputs = []
        t0 = time.perf_counter()
        for i in range(days * STEPS_PER_DAY):
            outputs.append(sim.step(schedule.heating[i], schedule.cooling[i]))
        return start, time.perf_counter() - t0, outputs


class _Replay:
    """Stands in for an env's co-simulation: returns recorded outputs, runs no EnergyPlus."""

    def __init__(self, outputs: list) -> None:
        self._outputs = iter(outputs)

    def step(self, heating: np.ndarray, cooling: np.ndarray):  # noqa: ANN201 - StepOutput
        return next(self._outputs)

    def close(self) -> None:
        pass


def bench_env_layer(env_id: str, days: int, outputs: list) -> float:
    """Seconds of the env's own work over ``days`` days (reset excluded), its co-simulation's
    outputs replayed from ``outputs`` instead of computed."""
    actions = _schedule_actions()
    env = gym.make(env_id, period=("01-01", days))
    env.reset(seed=0)
    base = env.unwrapped
    base._cosim.close()  # type: ignore[attr-defined]
    base._cosim = _Replay(outputs)  # type: ignore[attr-defined]
    t0 = time.perf_counter()
    for i in range(days * STEPS_PER_DAY):
        env.step(actions[i])
    steps = time.perf_counter() - t0
    env.close()
    return steps


def bench_energyplus_alone(city: str) -> float:
    """Seconds of EnergyPlus's run of the co-simulation's model for a whole year through its
    Python API with no callbacks and no requested variables: what EnergyPlus itself costs,
    without the step-by-step hand-over and readings (the building's own schedule runs)."""
    from pyenergyplus.api import EnergyPlusAPI

    from envs.energyplus.cosim import CoSimulation
    from envs.weather import city_epw

    with CoSimulation(city_epw(city), start_step=0, n_steps=STEPS_PER_DAY) as sim:
        model = sim._write_model()  # the co-simulation's model, in its temporary folder
        api = EnergyPlusAPI()
        state = api.state_manager.new_state()
        api.runtime.set_console_output_status(state, False)
        args = ["-w", str(sim.weather.resolve()), "-d", str(model.parent / "alone"), str(model)]
        t0 = time.perf_counter()
        code = api.runtime.run_energyplus(state, args)
        seconds = time.perf_counter() - t0
        api.state_manager.delete_state(state)
    if code != 0:
        raise RuntimeError(f"EnergyPlus exited with code {code}")
    return seconds


def bench_batch(city: str) -> float:
    """Seconds of EnergyPlus's batch replay of the same setpoints (always a whole year)."""
    from envs.energyplus.runner import run_energyplus
    from envs.weather import city_epw

    schedule = SetpointSchedule.building_default()
    t0 = time.perf_counter()
    run_energyplus(city_epw(city), schedule)
    return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--city", default="Pittsburgh", help="Pittsburgh, Tucson or NewYork")
    p.add_argument("--days", type=int, default=365, help="days from Jan 1 (default a year)")
    args = p.parse_args(argv)
    print(f"clue-gym envs.energyplus.bench on {os.cpu_count()} CPUs, {args.days} days from Jan 1")
    # the process's one-time imports and loading of compiled kernels (~1.3 s), kept out of
    # every figure below
    gym.make(f"CLUE-5Zone-{args.city}-v0", period=("01-01", 1)).close()
    env_id = f"CLUE-5Zone-{args.city}-EnergyPlus-v0"
    reset, steps, n = bench_year(env_id, args.days)
    print(
        f"{env_id}: reset {reset:.2f} s, {n:,} steps {steps:.2f} s ({n / steps:,.0f} "
        f"steps/s), {reset + steps:.2f} s in all"
    )
    start, steps, outputs = bench_cosimulation(args.city, args.days)
    print(f"  of it, the co-simulation alone: start {start:.2f} s, steps {steps:.2f} s")
    layer = bench_env_layer(env_id, args.days, outputs)
    print(f"  the env's own work, EnergyPlus's outputs replayed (no EnergyPlus): {layer:.2f} s")
    batch = bench_batch(args.city)
    print(f"  EnergyPlus's batch replay of the same setpoints, a whole year: {batch:.2f} s")
    alone = bench_energyplus_alone(args.city)
    print(f"  EnergyPlus alone (its own schedule, no callbacks), a whole year: {alone:.2f} s")
    rc_id = f"CLUE-5Zone-{args.city}-v0"
    reset, steps, n = bench_year(rc_id, args.days)
    print(f"{rc_id}: reset {reset:.2f} s, {n:,} steps {steps:.2f} s, {reset + steps:.2f} s in all")


if __name__ == "__main__":
    main()
