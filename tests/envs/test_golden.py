"""The world replays its golden trajectories bit for bit (see ``tests/envs/golden.py``).

A failure here means the dynamics, the observation, the reward or an ``info`` key changed. If
that was the intent, bump the world (``envs.fingerprint``), regenerate with
``python -m tests.envs.golden`` and say so in CHANGELOG.md; otherwise it is a regression.
"""

from __future__ import annotations

import numpy as np
import pytest
from golden import CASES, GOLDEN_FILE, record


@pytest.fixture(scope="module")
def golden() -> dict[str, np.ndarray]:
    with np.load(GOLDEN_FILE, allow_pickle=False) as data:
        return dict(data)


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.name)
def test_fixed_actions_replay_the_golden_trajectory_bit_for_bit(case, golden):
    now = record(case)
    prefix = f"{case.name}/"
    want = {k[len(prefix) :]: v for k, v in golden.items() if k.startswith(prefix)}
    assert sorted(now) == sorted(want), "the recorded keys changed (info keys added or removed)"
    for key, value in want.items():
        assert now[key].dtype == value.dtype, f"{case.name}: {key} changed dtype"
        np.testing.assert_array_equal(now[key], value, err_msg=f"{case.name}: {key} changed")
