"""Actions are checked before anything moves: ``BuildingSimulator.step`` (the oracle's model),
the env and the native vector env refuse a bad action with one ``ValueError`` and leave the
state as it was; every real dtype is accepted and gives what float64 gives."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import clue_gym  # noqa: F401  (registers the ids)
from envs import kernel
from envs.five_zone_env import FiveZoneEnv
from envs.rules import SETPOINT_HIGH, SETPOINT_LOW, resolve_setpoint_conflicts
from envs.simulator import BuildingSimulator

PERIOD = ("01-09", 1)
GOOD = [21.0] * 5 + [24.0] * 5


@pytest.fixture(scope="module")
def env() -> FiveZoneEnv:
    e = FiveZoneEnv("Pittsburgh", period=PERIOD)
    e.reset(seed=0)
    e.step(np.array(GOOD, np.float32))
    return e


def _state(sim: BuildingSimulator) -> tuple:
    return sim.x.copy(), sim.humidity.copy(), sim.k, sim.record.copy(), sim.clipped


def _assert_same_state(a: tuple, b: tuple) -> None:
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    assert a[2] == b[2] and a[4] == b[4]
    np.testing.assert_array_equal(a[3], b[3])


BAD = [
    (np.zeros(0), r"shape \(0,\), expected \(10,\)"),
    (np.full(1, 21.0), r"shape \(1,\), expected \(10,\)"),
    (np.full(5, 21.0), r"shape \(5,\)"),
    (np.full(7, 21.0), r"shape \(7,\)"),
    (np.full(11, 21.0), r"shape \(11,\)"),
    (np.full((1, 10), 21.0), r"shape \(1, 10\)"),
    (np.full((5, 2), 21.0), r"shape \(5, 2\)"),
    (np.float64(21.0), r"shape \(\)"),
    (np.array([np.nan] + GOOD[1:]), "contains NaN or infinity"),
    (np.array(GOOD[:-1] + [np.inf]), "contains NaN or infinity"),
    (np.array([-np.inf] + GOOD[1:]), "contains NaN or infinity"),
    (np.array(GOOD, np.float16) * np.float16(np.inf), "contains NaN or infinity"),
    (np.array(GOOD, complex), "dtype complex128 is not a real number type"),
    (np.array(GOOD, object), "dtype object is not a real number type"),
    (np.array(["21"] * 10), "dtype <U2 is not a real number type"),
    (np.ones(10, bool), "dtype bool is not a real number type"),
    (np.array([21] * 10, "datetime64[s]"), r"dtype datetime64\[s\] is not a real number type"),
    ([21.0, [24.0, 1.0]], "not an array of numbers"),
    (None, r"shape \(\)"),
]


@pytest.mark.parametrize(("action", "message"), BAD, ids=lambda v: repr(v)[:40])
def test_bad_actions_into_the_simulator_raise_and_change_nothing(env, action, message):
    sim = env.building_model()
    before = _state(sim)
    with pytest.raises(ValueError, match=message):
        sim.step(action)
    _assert_same_state(_state(sim), before)
    obs = sim.observation.copy()
    with pytest.raises(ValueError, match=message):
        sim.step(action, observe=True)
    _assert_same_state(_state(sim), before)
    np.testing.assert_array_equal(sim.observation, obs)


@pytest.mark.parametrize(("action", "message"), BAD, ids=lambda v: repr(v)[:40])
def test_bad_actions_into_the_env_raise_and_change_nothing(env, action, message):
    before = (_state(env._sim), env._t, env._clipped_total)
    with pytest.raises(ValueError, match=message):
        env.step(action)
    _assert_same_state(_state(env._sim), before[0])
    assert (env._t, env._clipped_total) == before[1:]
    assert not env._records[env._t].any()  # the step's record row is still unwritten


def _as(dtype: str) -> np.ndarray:
    return np.array([20, 18, 22, 21, 25, 26, 24, 30, 23, 27], dtype=dtype)


ACCEPTED = {
    "float64": _as("float64"),
    "float32": _as("float32"),
    "float16": _as("float16"),
    "int64": _as("int64"),
    "int8": _as("int8"),
    "uint16": _as("uint16"),
    "big-endian float32": _as(">f4"),
    "list of ints": _as("int64").tolist(),
    "non-contiguous view": np.repeat(_as("float64"), 2)[::2],
    "column of a 2-D array": np.tile(_as("float32"), (3, 1)).T[:, 1],
    "read-only": np.frombuffer(_as("float64").tobytes()),
    "out of range (clipped)": _as("float64") * 2.0,
}


@pytest.mark.parametrize("name", ACCEPTED)
def test_every_real_dtype_is_accepted_and_steps_as_float64(env, name):
    action = ACCEPTED[name]
    want, got = env.building_model(), env.building_model()
    want.step(np.array(action, dtype=np.float64), observe=True)
    got.step(action, observe=True)
    _assert_same_state(_state(got), _state(want))
    np.testing.assert_array_equal(got.observation, want.observation)
    assert got.clipped == (10 if "clipped" in name else 0)


def test_the_kernel_only_ever_sees_contiguous_float32_or_float64(env):
    """numba compiles nothing new for other dtypes or layouts (no compile on the hot path)."""
    sim = env.building_model()
    for action in ACCEPTED.values():
        sim.step(action)
    for sig in kernel.step_kernel.signatures:
        action_type = sig[3]
        assert str(action_type.dtype) in ("float32", "float64") and action_type.layout == "C"
        assert action_type.mutable and action_type.aligned


def test_a_shared_action_with_infinity_is_refused_by_the_simulator(env):
    sim = env.building_model()
    before = _state(sim)
    with pytest.raises(ValueError, match=r"contains NaN or infinity: \[-inf, 24.0\]"):
        sim.step(np.array([-np.inf, 24.0]))
    _assert_same_state(_state(sim), before)


def test_the_simulator_refuses_what_it_cannot_do(env):
    sim = env.building_model()
    with pytest.raises(ValueError, match=r"record must be a \(68,\) float64 array"):
        sim.step(np.array(GOOD), np.zeros(10))
    with pytest.raises(ValueError, match=r"record must be a \(68,\) float64 array"):
        sim.step(np.array(GOOD), np.zeros(68, np.float32))
    bare = BuildingSimulator(env.plant, env._arrays, sim.x)
    with pytest.raises(ValueError, match="no observer"):
        bare.step(np.array(GOOD), observe=True)
    bare.k = bare.n_steps - 1
    with pytest.raises(IndexError, match="past the"):
        bare.step(np.array(GOOD))
    sim.k = sim.n_steps - 2  # the next observation's forecast would be past the arrays
    with pytest.raises(IndexError, match="forecast is past the arrays"):
        sim.step(np.array(GOOD), observe=True)
    assert sim.k == sim.n_steps - 2


def test_copies_do_not_share_outputs(env):
    a = env.building_model()
    b = a.copy()
    a.step(np.array(GOOD), observe=True)
    assert a.observation is not b.observation and not np.array_equal(a.record, b.record)


def test_shared_actions_into_the_simulator_are_per_zone_actions(env):
    a, b = env.building_model(), env.building_model()
    a.step(np.array([21.0, 24.0]))
    b.step(np.repeat([21.0, 24.0], 5))
    _assert_same_state(_state(a), _state(b))


def test_the_kernels_midpoint_loop_is_the_domain_rule():
    """``envs.kernel.resolve_setpoints`` (compiled, per zone) equals
    ``envs.rules.resolve_setpoint_conflicts`` on random setpoints, conflicts counted."""
    rng = np.random.default_rng(0)
    for _ in range(500):
        action = rng.uniform(SETPOINT_LOW, SETPOINT_HIGH, 10)
        if rng.random() < 0.2:  # ties: equal setpoints are no conflict
            action[5:] = action[:5]
        hsp, csp = np.empty(5), np.empty(5)
        n = kernel.resolve_setpoints(action, hsp, csp)
        h, c = resolve_setpoint_conflicts(action[:5], action[5:])
        np.testing.assert_array_equal(hsp, h)
        np.testing.assert_array_equal(csp, c)
        assert n == int((action[:5] > action[5:]).sum())


def test_env_vector_env_and_simulator_give_identical_observations():
    """One observation builder: the env, the native vector env and a simulator stepped with an
    observation output agree bit for bit (and the simulator's record with the env's info)."""
    env = FiveZoneEnv("Pittsburgh", period=PERIOD, forecast_steps=3)
    venv = gym.make_vec("CLUE-5Zone-Pittsburgh-v0", num_envs=2, period=PERIOD, forecast_steps=3)
    obs, _ = env.reset(seed=0)
    vobs, _ = venv.reset(seed=0)
    sim = env.building_model()
    np.testing.assert_array_equal(vobs[0], obs)
    np.testing.assert_array_equal(sim.observer.observe(sim.x, sim.k), obs)
    rng = np.random.default_rng(1)
    for _ in range(60):
        a = rng.uniform(14.0, 31.0, 10).astype(np.float32)
        obs, r, _, _, info = env.step(a)
        vobs, vr, _, _, vinfo = venv.step(np.stack([a, a]))
        rec = sim.step(a, observe=True)
        np.testing.assert_array_equal(vobs[0], obs)
        np.testing.assert_array_equal(vobs[1], obs)
        np.testing.assert_array_equal(sim.observation, obs)
        assert vr[0] == r == rec[kernel.REC_REWARD]
        np.testing.assert_array_equal(vinfo["zone_power_w"][0], info["zone_power_w"])
    venv.close()


def _vector_state(venv) -> list:
    return [(_state(e._sim), e._t, e._clipped_total) for e in venv.unwrapped.envs]


@pytest.mark.parametrize("bad_env", [1, 2])
@pytest.mark.parametrize(
    ("bad", "message"),
    [
        (np.nan, r"the action of env \d contains NaN or infinity: .*\(no env stepped\)"),
        (np.inf, r"the action of env \d contains NaN or infinity"),
        (-np.inf, r"the action of env \d contains NaN or infinity"),
    ],
)
def test_a_bad_action_in_one_env_leaves_every_env_unstepped(bad_env, bad, message):
    venv = gym.make_vec("CLUE-5Zone-Pittsburgh-v0", num_envs=3, period=PERIOD)
    venv.reset(seed=0)
    good = np.tile(np.array(GOOD, np.float32), (3, 1))
    venv.step(good)
    before = _vector_state(venv)
    actions = good.copy()
    actions[bad_env, 3] = bad
    with pytest.raises(ValueError, match=message.replace(r"\d", str(bad_env))):
        venv.step(actions)
    for now, then in zip(_vector_state(venv), before, strict=True):
        _assert_same_state(now[0], then[0])
        assert now[1:] == then[1:]
    venv.step(good)  # and it goes on from there
    assert [e._t for e in venv.unwrapped.envs] == [2, 2, 2]
    venv.close()


@pytest.mark.parametrize(
    ("actions", "message"),
    [
        (np.zeros((2, 10), np.float32), r"actions have shape \(2, 10\), expected \(3, 10\)"),
        (np.zeros((3, 2), np.float32), r"actions have shape \(3, 2\), expected \(3, 10\)"),
        (np.zeros((3, 10), complex), "dtype complex128 is not a real number type"),
        (np.full((3, 10), "21"), "dtype <U2 is not a real number type"),
        (np.zeros((3, 10), bool), "dtype bool is not a real number type"),
    ],
)
def test_the_vector_env_checks_the_whole_batch_first(actions, message):
    venv = gym.make_vec("CLUE-5Zone-Pittsburgh-v0", num_envs=3, period=PERIOD)
    venv.reset(seed=0)
    before = _vector_state(venv)
    with pytest.raises(ValueError, match=message):
        venv.step(actions)
    for now, then in zip(_vector_state(venv), before, strict=True):
        _assert_same_state(now[0], then[0])
    ints = np.tile(np.array(GOOD, np.int64), (3, 1))
    obs, *_ = venv.step(ints)  # real dtypes are accepted, as in the single env
    assert np.isfinite(obs).all()
    venv.close()
