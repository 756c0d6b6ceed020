"""The world replays its golden trajectories bit for bit (see ``tests/envs/golden.py``).

A failure here means the dynamics, the observation, the reward or an ``info`` key changed. If
that was the intent, bump the world (``envs.fingerprint``), regenerate with
``python -m tests.envs.golden`` and say so in CHANGELOG.md; otherwise it is a regression.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
from golden import CASES, GOLDEN_FILE, RECORDED_AT, record


@pytest.fixture(scope="module")
def golden() -> dict[str, np.ndarray]:
    with np.load(GOLDEN_FILE, allow_pickle=False) as data:
        return {k: data[k] for k in data.files if k != RECORDED_AT}


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.name)
def test_fixed_actions_replay_the_golden_trajectory_bit_for_bit(case, golden):
    now = record(case)
    prefix = f"{case.name}/"
    want = {k[len(prefix) :]: v for k, v in golden.items() if k.startswith(prefix)}
    assert sorted(now) == sorted(want), "the recorded keys changed (info keys added or removed)"
    for key, value in want.items():
        assert now[key].dtype == value.dtype, f"{case.name}: {key} changed dtype"
        np.testing.assert_array_equal(now[key], value, err_msg=f"{case.name}: {key} changed")


@pytest.mark.parametrize("threads", ["1", "2"])
def test_the_trajectory_does_not_depend_on_the_thread_count(threads, golden):
    """A threaded BLAS splits products differently per thread count; the world's matrices are
    computed on one thread (``envs.thermal.single_threaded_blas``), so the bits are the same."""
    script = (
        "import sys, numpy as np; sys.path.insert(0, sys.argv[1]); from golden import CASES, "
        "record; r = record(CASES[0]); np.savez(sys.argv[2], **r)"
    )
    env = {**os.environ, "OMP_NUM_THREADS": threads, "OPENBLAS_NUM_THREADS": threads}
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "replay.npz"
        subprocess.run(
            [sys.executable, "-c", script, str(Path(__file__).parent), str(out)],
            check=True,
            env=env,
        )
        with np.load(out, allow_pickle=False) as now:
            for key in now.files:
                np.testing.assert_array_equal(
                    now[key], golden[f"{CASES[0].name}/{key}"], err_msg=f"{threads} threads: {key}"
                )
