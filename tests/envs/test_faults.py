"""Sensor-fault wrappers: each fault changes exactly its zone's reading in its window, the
world underneath is untouched, the noise is seeded, bad descriptions are refused."""

from __future__ import annotations

import numpy as np
import pytest

from envs import (
    ActuatorFault,
    ActuatorFaults,
    FiveZoneEnv,
    SensorFault,
    SensorFaults,
    observation_layout,
)
from envs.rules import STEP_HOURS

STEPS = 12
LAYOUT = observation_layout()
ZONES = LAYOUT.groups["zone_temperature"]
#: a day with heating at 07:00: the readings move
ACTIONS = [np.full(10, 15.0 + (t % 5), dtype=np.float32) for t in range(STEPS)]
for a in ACTIONS:
    a[5:] = 28.0


def _env() -> FiveZoneEnv:
    return FiveZoneEnv("Pittsburgh", period=("04-10", 1))


def _run(env, seed: int = 0) -> tuple[np.ndarray, np.ndarray, list[dict], list[float]]:
    """observations, true observations ``(STEPS + 1, obs_dim)``, infos, rewards."""
    obs, info = env.reset(seed=seed)
    seen, true, infos, rewards = [obs], [info.get("true_observation", obs)], [info], []
    for a in ACTIONS:
        obs, reward, _, _, info = env.step(a)
        seen.append(obs)
        true.append(info.get("true_observation", obs))
        infos.append(info)
        rewards.append(float(reward))
    return np.stack(seen), np.stack(true), infos, rewards


@pytest.fixture(scope="module")
def clean():
    return _run(_env())


def _window(fault: SensorFault) -> np.ndarray:
    return np.array([fault.active(t) for t in range(STEPS + 1)])


@pytest.mark.parametrize(
    "fault",
    [
        SensorFault("stuck", zone=2, start=3, duration=6),
        SensorFault("drift", zone=3, start=2, magnitude=1.0),
        SensorFault("bias", zone=1, start=4, duration=3, magnitude=-3.0),
        SensorFault("noise", zone=4, start=0, magnitude=0.3),
        SensorFault("dropout", zone=5, start=5, duration=2),
    ],
    ids=lambda f: f.kind,
)
def test_each_fault_changes_exactly_its_zone_in_its_window(clean, fault) -> None:
    seen, true, infos, rewards = _run(SensorFaults(_env(), [fault]))
    c_obs, _, c_infos, c_rewards = clean
    # the world underneath: the same trajectory, reward and physics as the unwrapped env
    np.testing.assert_array_equal(true, c_obs)
    assert rewards == c_rewards
    for info, ref in zip(infos[1:], c_infos[1:], strict=True):
        np.testing.assert_array_equal(info["zone_temperature"], ref["zone_temperature"])
        np.testing.assert_array_equal(info["power_w"], ref["power_w"])
    window = _window(fault)
    z = ZONES.start + fault.zone - 1
    others = np.ones(seen.shape[1], bool)
    others[z] = False
    np.testing.assert_array_equal(seen[:, others], c_obs[:, others])
    np.testing.assert_array_equal(seen[~window, z], c_obs[~window, z])
    assert [bool(i["active_faults"]) for i in infos] == window.tolist()
    got, ref = seen[window, z].astype(np.float64), c_obs[window, z].astype(np.float64)
    k = np.arange(window.sum())
    if fault.kind == "stuck":
        np.testing.assert_array_equal(got, ref[0])
        assert np.ptp(ref) > 0  # the true reading moved while the sensor held
    elif fault.kind == "drift":
        np.testing.assert_allclose(got - ref, fault.magnitude * k * STEP_HOURS, atol=1e-5)
    elif fault.kind == "bias":
        np.testing.assert_allclose(got - ref, fault.magnitude, atol=1e-5)
    elif fault.kind == "noise":
        assert 0.15 < np.std(got - ref) < 0.6 and np.all(got != ref)
    else:
        assert np.all(np.isnan(got))
    if fault.kind != "dropout":
        space = SensorFaults(_env(), [fault]).observation_space
        assert all(space.contains(o) for o in seen)


def test_same_seed_same_noise_other_seed_other_noise() -> None:
    faults = [SensorFault("noise", zone=1, magnitude=0.5), SensorFault("noise", 3, 2, None, 0.2)]
    a, *_ = _run(SensorFaults(_env(), faults), seed=4)
    b, *_ = _run(SensorFaults(_env(), faults), seed=4)
    c, *_ = _run(SensorFaults(_env(), faults), seed=5)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a[:, ZONES], c[:, ZONES])


def test_faults_compose_in_order_and_stay_in_the_observation_space(clean) -> None:
    """Bias then stuck holds the biased reading; a large drift is clipped to the space's top;
    stacked wrappers keep the innermost clean observation."""
    env = SensorFaults(
        SensorFaults(_env(), [SensorFault("drift", zone=5, magnitude=400.0)]),
        [SensorFault("bias", zone=2, magnitude=2.0), SensorFault("stuck", zone=2, start=1)],
    )
    seen, true, _, _ = _run(env)
    c_obs = clean[0]
    np.testing.assert_array_equal(true, c_obs)
    z2, z5 = ZONES.start + 1, ZONES.start + 4
    np.testing.assert_allclose(seen[1:, z2], c_obs[1, z2] + 2.0, atol=1e-5)
    assert seen[-1, z5] == LAYOUT.high[z5]
    assert all(env.observation_space.contains(o) for o in seen)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"kind": "frozen", "zone": 1}, "kind must be one of"),
        ({"kind": "stuck", "zone": 0}, "zone must be an integer 1..5"),
        ({"kind": "stuck", "zone": 6}, "zone must be an integer 1..5"),
        ({"kind": "stuck", "zone": 2.0}, "zone must be an integer 1..5"),
        ({"kind": "stuck", "zone": True}, "zone must be an integer 1..5"),
        ({"kind": "stuck", "zone": 1, "start": -1}, "start must be an integer step >= 0"),
        ({"kind": "stuck", "zone": 1, "duration": 0}, "duration must be an integer >= 1"),
        ({"kind": "bias", "zone": 1, "magnitude": float("nan")}, "magnitude must be a finite"),
        ({"kind": "bias", "zone": 1, "magnitude": "3"}, "magnitude must be a finite"),
        ({"kind": "stuck", "zone": 1, "magnitude": 1.0}, "stuck fault takes no magnitude"),
        ({"kind": "dropout", "zone": 1, "magnitude": 1.0}, "dropout fault takes no magnitude"),
        ({"kind": "noise", "zone": 1, "magnitude": -0.1}, "std in °C and must be > 0"),
        ({"kind": "noise", "zone": 1}, "std in °C and must be > 0"),
    ],
)
def test_bad_descriptions_are_one_line_value_errors(kwargs, message) -> None:
    with pytest.raises(ValueError, match=message) as err:
        SensorFault(**kwargs)
    assert "\n" not in str(err.value)


def test_a_list_of_something_else_is_a_type_error() -> None:
    with pytest.raises(TypeError, match="faults must be SensorFault descriptions"):
        SensorFaults(_env(), [("stuck", 2)])  # type: ignore[list-item]


@pytest.mark.parametrize(
    ("fault", "elements"),
    [
        (SensorFault("constant", 3, 2, 6, 5.0, sensor="occupancy"), ["occupancy_3"]),
        (
            SensorFault("dropout", None, 4, sensor="weather"),
            ["outdoor_temperature", "outdoor_humidity", "wind_speed", "solar_radiation"],
        ),
        (
            SensorFault("bias", None, 0, None, 2.5, sensor="outdoor_temperature"),
            ["outdoor_temperature"],
        ),
        (
            SensorFault("noise", None, 1, None, 3.0, sensor="forecast_outdoor_temperature"),
            [n for n in LAYOUT.names if n.startswith("forecast_outdoor_temperature_")],
        ),
    ],
)
def test_building_sensors_fail_only_where_described(clean, fault, elements) -> None:
    seen, true, infos, rewards = _run(SensorFaults(_env(), [fault]))
    _, clean_true, _, clean_rewards = clean
    np.testing.assert_array_equal(true, clean_true)  # the world is untouched
    assert rewards == clean_rewards
    index = [LAYOUT.index(n) for n in elements]
    other = np.setdiff1d(np.arange(LAYOUT.dim), index)
    np.testing.assert_array_equal(seen[:, other], clean_true[:, other])
    window = [fault.active(t) for t in range(STEPS + 1)]
    changed = ~np.isclose(seen[:, index], clean_true[:, index], equal_nan=False).all(axis=1)
    assert changed[window].all() and not changed[~np.array(window)].any()
    if fault.kind == "constant":
        assert (seen[window][:, index] == 5.0).all()  # reads people in an empty zone


def test_actuator_faults_change_what_the_building_runs() -> None:
    ignore = ActuatorFault("ignore", zone=2, start=3, duration=4)
    clamp = ActuatorFault("clamp", zone=4, start=0, low=18.0, high=20.0)
    env = ActuatorFaults(_env(), [ignore, clamp])
    env.reset(seed=0)
    for t, action in enumerate(ACTIONS):
        _, _, _, _, info = env.step(action)
        np.testing.assert_array_equal(info["commanded_action"], action)
        expected = action.copy()
        expected[[3, 8]] = np.clip(action[[3, 8]], 18.0, 20.0)
        if ignore.active(t):
            expected[[1, 6]] = ACTIONS[2][[1, 6]]  # held at what ran before the fault
        assert info["active_actuator_faults"] == ((0, 1) if ignore.active(t) else (1,))
        # the building ran the faulty setpoints (its info is the truth)
        np.testing.assert_allclose(info["heating_setpoint"], expected[:5])
        np.testing.assert_allclose(info["cooling_setpoint"], expected[5:])
    with pytest.raises(ValueError, match="shared_setpoints=False"):
        ActuatorFaults(FiveZoneEnv("Pittsburgh", period=("04-10", 1), shared_setpoints=True), [])


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: SensorFault("dropout", 2, sensor="weather"), "leave zone None"),
        (lambda: SensorFault("bias", None, magnitude=1.0, sensor="weather"), "takes the kinds"),
        (lambda: SensorFault("stuck", None, sensor="occupancy"), "zone must be an integer"),
        (lambda: SensorFault("stuck", 1, sensor="thermostat"), "sensor must be one of"),
        (lambda: ActuatorFault("stick", 1), "kind must be one of"),
        (lambda: ActuatorFault("clamp", 1, low=22.0, high=20.0), "low <= high"),
        (lambda: ActuatorFault("clamp", 1, low=float("nan"), high=20.0), "low <= high"),
        (lambda: ActuatorFault("ignore", 1, low=18.0), "takes no low/high"),
        (lambda: ActuatorFault("ignore", 6), "zone must be an integer 1..5"),
    ],
)
def test_bad_fault_descriptions_name_the_fix(make, message) -> None:
    with pytest.raises(ValueError, match=message):
        make()
