"""Golden trajectories of the world: a fixed action sequence, two weeks in each city.

Recorded once before the world-schema refactor (issue #14), at revision 1fae8fd with one BLAS
thread (``OMP_NUM_THREADS=1``, as the leaderboard's workers run; the world's matrices were
then thread-dependent in their last bits, and are now always computed on one thread), and kept
as ``tests/envs/data/golden_trajectories.npz``; ``tests/envs/test_golden.py`` replays the same
actions and asserts the same observations, rewards and ``info`` bit for bit. Any change of
dynamics, observation or reward must regenerate the file *on purpose*, in the same commit that
changes the world and its fingerprint:

    python -m tests.envs.golden          # rewrites tests/envs/data/golden_trajectories.npz

The cases cover the paths a refactor can break: per-zone and shared actions, both reward
modes, out-of-range values (clipping), heating above cooling (the midpoint rule), a forecast
of another length, weather and forecast noise (the env's random stream), a period that wraps
across New Year, the native vector env and ``BuildingSimulator.step`` (the oracle's model).
"""

from __future__ import annotations

import subprocess
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from envs import FiveZoneEnv

GOLDEN_FILE = Path(__file__).parent / "data" / "golden_trajectories.npz"
DAYS = 14


@dataclass(frozen=True)
class Case:
    """One recorded episode: the env's arguments, its reset seed and the action seed."""

    name: str
    city: str
    start: str
    seed: int
    kwargs: dict = field(default_factory=dict)


CASES = (
    Case("pittsburgh_jan", "Pittsburgh", "01-09", 0),
    Case(
        "tucson_jul_shared",
        "Tucson",
        "07-08",
        1,
        {"shared_setpoints": True, "reward": "sinergym", "forecast_steps": 4},
    ),
    Case(
        "newyork_newyear_noise",
        "NewYork",
        "12-25",
        2,
        {"weather_noise": True, "forecast_noise": True},
    ),
)


def actions(case: Case, n_steps: int, n_act: int) -> np.ndarray:
    """A fixed action sequence ``(n_steps, n_act)`` float32: mostly in-range setpoints drawn
    around the building's schedule, some out of [15, 30] (clipped), some with heating above
    cooling (the midpoint rule)."""
    rng = np.random.default_rng(1000 + case.seed)
    heat = rng.uniform(16.0, 23.0, (n_steps, 1 if n_act == 2 else n_act // 2))
    cool = heat + rng.uniform(0.5, 6.0, heat.shape)
    act = np.concatenate([heat, cool], axis=1)
    wild = rng.random(n_steps) < 0.05
    act[wild] = rng.uniform(10.0, 35.0, (int(wild.sum()), n_act))
    return act.astype(np.float32)


def info_arrays(infos: list[dict]) -> dict[str, np.ndarray]:
    """Stack a list of step infos into one array per key (timestamps as int64 ns)."""
    out = {}
    for key in infos[0]:
        values = [info[key] for info in infos]
        if key == "timestamp":
            out[key] = np.array(values, dtype="datetime64[ns]").astype(np.int64)
        else:
            out[key] = np.array(values)
    return out


def record(case: Case) -> dict[str, np.ndarray]:
    """Replay ``case``: observations ``(n+1, obs_dim)``, rewards ``(n,)``, every info key
    ``(n, ...)``, the vector env's observations and rewards (2 envs, the second one a step
    behind its seed) and the simulator's state (12 nodes and the humidity) under the same
    actions."""
    env = FiveZoneEnv(case.city, period=(case.start, DAYS), **case.kwargs)
    obs, _ = env.reset(seed=case.seed)
    n = env.n_steps
    act = actions(case, n, env.action_space.shape[0])
    model = env.building_model()  # the oracle's model, from the same start state
    observations, rewards, infos, sim_temps = [obs], [], [], []
    for a in act:
        obs, reward, _, _, info = env.step(a)
        observations.append(obs)
        rewards.append(reward)
        infos.append(info)
        if not case.kwargs.get("weather_noise"):  # the model has the clean weather
            full = a if a.shape[0] == 10 else np.repeat(a, 5)
            model.step(full)
            sim_temps.append(np.concatenate([model.x, model.humidity]))
    out = {"obs": np.array(observations), "reward": np.array(rewards)}
    out.update({f"info/{k}": v for k, v in info_arrays(infos).items()})
    if sim_temps:
        out["sim/state"] = np.array(sim_temps)
    out.update(_vector(case, act))
    return out


def _vector(case: Case, act: np.ndarray) -> dict[str, np.ndarray]:
    import gymnasium as gym

    import clue_gym  # noqa: F401  (registers the ids)

    env_id = f"CLUE-5Zone-{case.city}-v0"
    venv = gym.make_vec(env_id, num_envs=2, period=(case.start, 2), **case.kwargs)
    obs, _ = venv.reset(seed=case.seed)
    observations, rewards = [obs], []
    for a in act[: 2 * 96]:
        obs, reward, _, _, _ = venv.step(np.stack([a, a]))
        observations.append(obs)
        rewards.append(reward)
    venv.close()
    return {"vec/obs": np.array(observations), "vec/reward": np.array(rewards)}


def record_all() -> dict[str, np.ndarray]:
    """Every case, keys prefixed with the case's name."""
    out = {}
    for case in CASES:
        out.update({f"{case.name}/{k}": v for k, v in record(case).items()})
    return out


#: The key that records the commit whose code recorded the file (``leaderboard.stamp_world``
#: checks old results' code against it).
RECORDED_AT = "meta/recorded_at"


def _revision() -> str:
    """The commit of this checkout; refuses a tree whose ``envs`` has uncommitted changes."""
    root = Path(__file__).resolve().parents[2]

    def git(*args: str) -> str:
        return subprocess.run(
            ["git", *args], cwd=root, check=True, capture_output=True, text=True
        ).stdout.strip()

    if git("status", "--porcelain", "--", "envs"):
        raise SystemExit("envs/ has uncommitted changes: commit them before recording")
    return git("rev-parse", "HEAD")


def main() -> None:
    data: dict[str, np.ndarray] = record_all()
    data[RECORDED_AT] = np.array(_revision())
    GOLDEN_FILE.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(GOLDEN_FILE, **data)
    size = GOLDEN_FILE.stat().st_size / 1e6
    print(f"wrote {GOLDEN_FILE} ({len(data)} arrays, {size:.1f} MB)")


if __name__ == "__main__":
    main()
