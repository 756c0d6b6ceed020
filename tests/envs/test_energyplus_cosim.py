"""EnergyPlus step by step (envs.energyplus.cosim): the batch replay's results, clear errors,
nothing left behind."""

from __future__ import annotations

import threading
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
    folder, thread = sim._folder, sim._thread
    assert folder.is_dir() and isinstance(thread, threading.Thread)
    sim.close()
    assert not thread.is_alive() and not folder.exists()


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


def test_the_hand_over_slot_holds_one_item_in_order_and_times_out() -> None:
    """EnergyPlus's thread and the caller's pass each step through a one-item slot: a put on
    a full slot waits (and says so when it times out), a get on an empty one times out, and
    items arrive in the order they were put, across threads."""
    import queue

    from envs.energyplus.cosim import _Slot

    slot = _Slot()
    with pytest.raises(queue.Empty):
        slot.get(timeout=0.01)
    assert slot.put("a", timeout=0)
    assert not slot.put("b", timeout=0)  # full: refused, not overwritten
    assert not slot.put("b", timeout=0.01)
    assert slot.get(timeout=0.01) == "a"
    received: list[int] = []
    consumer = threading.Thread(target=lambda: received.extend(slot.get(1.0) for _ in range(500)))
    consumer.start()
    assert all(slot.put(i, timeout=1.0) for i in range(500))
    consumer.join(timeout=5.0)
    assert received == list(range(500))
