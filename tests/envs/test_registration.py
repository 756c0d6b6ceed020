"""``envs.registration``: ``import envs`` registers every id; ``clue_gym`` re-exports it."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import gymnasium as gym
import pytest

import envs
from envs.registration import (
    CITY_OF_ID,
    ENERGYPLUS_ENTRY_POINT,
    ENERGYPLUS_IDS,
    ENTRY_POINT,
    ENV_IDS,
    VECTOR_ENTRY_POINT,
    register_envs,
)

ROOT = Path(__file__).resolve().parents[2]


def _fresh_python(code: str) -> str:
    """Run ``code`` in a new interpreter on this checkout; its stdout."""
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1"}
    done = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_the_table_names_every_city_once() -> None:
    cities = ("Pittsburgh", "Tucson", "NewYork")
    assert ENV_IDS == (
        *(f"CLUE-5Zone-{city}-v0" for city in cities),
        *(f"CLUE-5Zone-{city}-EnergyPlus-v0" for city in cities),
    )
    assert ENERGYPLUS_IDS == ENV_IDS[3:]
    assert all(i.startswith(f"CLUE-5Zone-{city}-") for i, city in CITY_OF_ID.items())
    assert set(CITY_OF_ID.values()) <= set(envs.CITIES)


def test_every_id_has_string_entry_points_and_its_city() -> None:
    for env_id, city in CITY_OF_ID.items():
        spec = gym.spec(env_id)
        assert spec.kwargs == {"city": city}
        if env_id in ENERGYPLUS_IDS:
            assert spec.entry_point == ENERGYPLUS_ENTRY_POINT
            assert spec.vector_entry_point is None
            continue
        assert spec.entry_point == ENTRY_POINT == "envs.five_zone_env:FiveZoneEnv"
        assert spec.vector_entry_point == VECTOR_ENTRY_POINT == "envs.vector:FiveZoneVectorEnv"


def test_import_envs_registers_without_importing_higher_packages() -> None:
    out = _fresh_python(
        "import sys, gymnasium as gym, envs\n"
        "print(sorted(i for i in gym.registry if i.startswith('CLUE-')))\n"
        "print(sorted(p for p in ('agents', 'clue_gym', 'leaderboard') if p in sys.modules))\n"
    )
    ids, higher = out.splitlines()
    assert ids == repr(sorted(ENV_IDS))
    assert higher == "[]"


@pytest.mark.parametrize("prefix", ["envs", "clue_gym"])
def test_module_prefixed_ids_import_the_package_for_you(prefix: str) -> None:
    out = _fresh_python(
        "import gymnasium as gym\n"
        f"env = gym.make('{prefix}:CLUE-5Zone-Tucson-v0', period=('07-01', 1))\n"
        "print(env.unwrapped.city)\n"
    )
    assert out.strip() == "Tucson"


def test_register_envs_is_idempotent() -> None:
    before = {i: gym.spec(i) for i in ENV_IDS}
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # gymnasium warns when an id is registered over
        register_envs()
        register_envs()
    assert {i: gym.spec(i) for i in ENV_IDS} == before


def test_clue_gym_reexports_the_same_objects() -> None:
    import clue_gym
    import clue_gym.registration as reexport

    for name in ("CITY_OF_ID", "ENV_IDS", "PERIODS", "register_envs"):
        assert getattr(clue_gym, name) is getattr(envs, name)
        assert getattr(reexport, name) is getattr(envs.registration, name)
    assert reexport.ENTRY_POINT is ENTRY_POINT
