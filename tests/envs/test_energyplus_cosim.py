"""EnergyPlus step by step (envs.energyplus.cosim): the batch replay's results, clear errors,
nothing left behind."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from envs.energyplus.cosim import CoSimulation, cosimulation_available
from envs.energyplus.runner import EnergyPlusError, energyplus_available, find_epw, run_energyplus
from envs.energyplus.setpoints import SetpointSchedule

pytestmark = [
    pytest.mark.energyplus,
    pytest.mark.skipif(
        not (energyplus_available() and cosimulation_available()),
        reason="needs the energyplus extra (EnergyPlus and its Python API)",
    ),
]
WINDOW_START, WINDOW_STEPS = 7 * 96, 2 * 96  # Jan 8-9 under random setpoints


@pytest.fixture(scope="module")
def schedule() -> SetpointSchedule:
    rng = np.random.default_rng(7)
    actions = np.round(rng.uniform(15.0, 30.0, (WINDOW_STEPS, 10)), 1)
    heat, cool = actions[:, :5], actions[:, 5:]
    ordered = np.concatenate([np.minimum(heat, cool), np.maximum(heat, cool)], axis=1)
    return SetpointSchedule.from_actions(ordered, WINDOW_START)


@pytest.fixture(scope="module")
def batch(schedule: SetpointSchedule) -> pd.DataFrame:
    return run_energyplus(find_epw("Pittsburgh"), schedule)


def test_stepping_equals_the_batch_replay_of_the_same_setpoints(schedule, batch) -> None:
    steps = WINDOW_START + WINDOW_STEPS
    with CoSimulation(find_epw("Pittsburgh"), start_step=0, n_steps=steps) as sim:
        outs = [sim.step(schedule.heating[k], schedule.cooling[k]) for k in range(steps)]
    assert [o.step for o in outs] == list(range(steps))
    temps = np.array([o.zone_temperature for o in outs])
    zones = batch[[f"zone_temperature_{z}" for z in range(1, 6)]].to_numpy()[:steps]
    np.testing.assert_allclose(temps, zones, rtol=0, atol=1e-9)
    energy = np.array([o.hvac_energy_kwh for o in outs])
    np.testing.assert_allclose(energy, batch["hvac_energy_kwh"].to_numpy()[:steps], atol=1e-9)


def test_setpoints_held_over_steps_equal_the_batch_replay_of_them() -> None:
    """Only a changed setpoint is written to EnergyPlus (an actuator keeps its value): zones
    holding setpoints unlike the building's schedule for 3-7 steps, each zone changing on its
    own steps, must still give the batch replay's temperatures and energy."""
    rng = np.random.default_rng(3)
    steps = 96
    held = np.empty((steps, 10))
    for zone in range(5):
        every = 3 + zone  # a zone's setpoints change every 3..7 steps, the others' not then
        for column in (zone, 5 + zone):
            levels = np.round(rng.uniform(15.0, 30.0, steps // every + 1), 1)
            held[:, column] = np.repeat(levels, every)[:steps]
    ordered = np.concatenate(
        [np.minimum(held[:, :5], held[:, 5:]), np.maximum(held[:, :5], held[:, 5:])], axis=1
    )
    schedule = SetpointSchedule.from_actions(ordered, WINDOW_START)
    batch = run_energyplus(find_epw("Pittsburgh"), schedule)
    with CoSimulation(find_epw("Pittsburgh"), start_step=WINDOW_START, n_steps=steps) as sim:
        outs = [sim.step(ordered[k, :5], ordered[k, 5:]) for k in range(steps)]
    window = slice(WINDOW_START, WINDOW_START + steps)
    zones = batch[[f"zone_temperature_{z}" for z in range(1, 6)]].to_numpy()[window]
    np.testing.assert_allclose([o.zone_temperature for o in outs], zones, rtol=0, atol=1e-9)
    energy = batch["hvac_energy_kwh"].to_numpy()[window]
    np.testing.assert_allclose([o.hvac_energy_kwh for o in outs], energy, atol=1e-9)


def test_a_later_period_starts_after_the_year_s_earlier_steps_ran_on_the_schedule(
    batch,
) -> None:
    # the building's clipped schedule before Jan 8, so the first controlled step sees the
    # batch run's state: the same step under the same setpoints gives the same temperatures
    default = SetpointSchedule.building_default()
    with CoSimulation(find_epw("Pittsburgh"), start_step=WINDOW_START, n_steps=4) as sim:
        out = sim.step(default.heating[WINDOW_START], default.cooling[WINDOW_START])
    assert out.step == WINDOW_START
    reference = run_energyplus(find_epw("Pittsburgh"), default)
    zones = reference[[f"zone_temperature_{z}" for z in range(1, 6)]].to_numpy()
    np.testing.assert_allclose(out.zone_temperature, zones[WINDOW_START], atol=1e-9)


def test_closing_mid_run_stops_energyplus_and_leaves_nothing(tmp_path: Path) -> None:
    sim = CoSimulation(find_epw("Tucson"), start_step=0, n_steps=10 * 96)
    sim.step(np.full(5, 20.0), np.full(5, 24.0))
    folder, run = sim._folder, sim._run_greenlet
    assert folder.is_dir() and not run.dead  # EnergyPlus suspended between steps
    sim.close()
    assert run.dead and not folder.exists() and sim._state is None


def test_a_broken_building_is_a_clear_error_not_a_hang(tmp_path: Path) -> None:
    broken = tmp_path / "broken.epJSON"
    broken.write_text('{"Version": {"Version 1": {"version_identifier": "25.2"}}}')
    with CoSimulation(find_epw("Pittsburgh"), start_step=0, n_steps=4, building=broken) as sim:
        with pytest.raises(EnergyPlusError, match="EnergyPlus"):
            sim.step(np.full(5, 20.0), np.full(5, 24.0))


@pytest.mark.parametrize(
    ("start", "steps", "match"),
    [(10, 4, "whole number of days"), (364 * 96, 2 * 96, "in the weather's year")],
)
def test_bad_periods_are_refused_before_energyplus_starts(start, steps, match) -> None:
    with pytest.raises(ValueError, match=match):
        CoSimulation(find_epw("Pittsburgh"), start_step=start, n_steps=steps)


def test_two_runs_interleaved_in_one_thread_equal_each_run_alone(schedule) -> None:
    """Each run is a greenlet of the caller's thread, so envs stepped in turn in one process
    (gymnasium's SyncVectorEnv) share that thread: neither may see the other's state."""
    steps = 96
    heat, cool = schedule.heating[:steps], schedule.cooling[:steps]
    with CoSimulation(find_epw("Pittsburgh"), start_step=0, n_steps=steps) as alone:
        reference = np.array([alone.step(heat[k], cool[k]).zone_temperature for k in range(steps)])
    with (
        CoSimulation(find_epw("Pittsburgh"), start_step=0, n_steps=steps) as a,
        CoSimulation(find_epw("Tucson"), start_step=0, n_steps=steps) as b,
    ):
        both = []
        for k in range(steps):
            both.append(a.step(heat[k], cool[k]).zone_temperature)
            b.step(np.full(5, 15.0), np.full(5, 30.0))
    np.testing.assert_array_equal(np.array(both), reference)


def test_an_error_inside_a_step_is_raised_and_stops_the_run(monkeypatch) -> None:
    """A callback's exception would only be printed by ctypes: it must reach the caller,
    stop EnergyPlus and leave nothing behind."""

    def broken(self, state, heating, cooling):
        raise KeyError("a broken actuator")

    sim = CoSimulation(find_epw("Pittsburgh"), start_step=96, n_steps=4)
    monkeypatch.setattr(CoSimulation, "_actuate", broken)
    with pytest.raises(EnergyPlusError, match="a broken actuator"):
        sim.step(np.full(5, 20.0), np.full(5, 24.0))
    assert sim._run_greenlet.dead and not sim._folder.exists()
