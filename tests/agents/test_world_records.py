"""Datasets, policy files and kernel priors record their world; loading another world's warns."""

from __future__ import annotations

import dataclasses
import json
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest

import envs
from agents.data import Dataset, collect
from envs.building import DEFAULT_BUILDING
from envs.fingerprint import WorldMismatchWarning


@pytest.fixture(scope="module")
def day() -> Dataset:
    return collect("Tucson", days=1, seed=0)


def _with(data: Dataset, **provenance: object) -> Dataset:
    return dataclasses.replace(data, provenance={**data.provenance, **provenance})


def test_collect_records_the_world_and_a_same_world_load_is_quiet(day: Dataset, tmp_path) -> None:
    assert day.provenance["world"] == envs.world_fingerprint("Tucson").to_dict()
    day.save(tmp_path / "d.npz")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert Dataset.load(tmp_path / "d.npz") == day


def test_load_warns_for_another_world_and_for_none(day: Dataset, tmp_path) -> None:
    other = envs.world_fingerprint("Pittsburgh")
    _with(day, world=other.to_dict()).save(tmp_path / "other.npz")
    with pytest.warns(WorldMismatchWarning, match=f"was made in {other.label}, this is world v"):
        Dataset.load(tmp_path / "other.npz")
    _with(day, world=None).save(tmp_path / "none.npz")
    with pytest.warns(WorldMismatchWarning, match="records no world fingerprint.*collect it again"):
        Dataset.load(tmp_path / "none.npz")
    gone = tmp_path / "gone.toml"
    shutil.copyfile(DEFAULT_BUILDING, gone)
    _with(day, env_kwargs={"building": str(gone)}).save(tmp_path / "gone.npz")
    gone.unlink()
    with pytest.warns(WorldMismatchWarning, match="cannot tell which world.*gone.toml not found"):
        Dataset.load(tmp_path / "gone.npz")


def test_concatenated_parts_are_each_checked(day: Dataset, tmp_path: Path) -> None:
    both = Dataset.concat([day, _with(day, world=None)])
    both.save(tmp_path / "both.npz")
    with pytest.warns(WorldMismatchWarning) as caught:
        Dataset.load(tmp_path / "both.npz")
    assert len(caught) == 1


POLICY = Path(__file__).resolve().parents[2] / "agents/model_free/pretrained/ppo-pittsburgh.npz"


def test_policy_file_of_another_world_warns(tmp_path: Path) -> None:
    import clue_gym  # noqa: F401  (registers the ids the policy names)
    from agents.model_free.policy_file import load_policy

    with np.load(POLICY, allow_pickle=False) as npz:
        arrays = {k: npz[k] for k in npz.files}
    meta = json.loads(str(arrays["meta"][()]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_policy(POLICY)  # shipped, recorded before World v1: quiet
    other = envs.world_fingerprint("Tucson")  # the policy's env is Pittsburgh
    meta["provenance"]["world"] = other.to_dict()
    np.savez_compressed(tmp_path / "p.npz", **{**arrays, "meta": np.array(json.dumps(meta))})
    with pytest.warns(WorldMismatchWarning, match=f"policy file .*p.npz was made in {other.label}"):
        load_policy(tmp_path / "p.npz")
    meta["provenance"]["world"] = envs.world_fingerprint("Pittsburgh").to_dict()
    np.savez_compressed(tmp_path / "q.npz", **{**arrays, "meta": np.array(json.dumps(meta))})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_policy(tmp_path / "q.npz")


def test_kernel_prior_of_another_world_warns(tmp_path: Path) -> None:
    from agents.clue.meta_kernel import load_prior, prior_worlds, save_prior

    hyper, standardizer = load_prior()
    worlds = prior_worlds(("Chicago", "Helsinki"))
    save_prior(tmp_path / "same.pt", hyper, standardizer, {"worlds": worlds})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_prior(tmp_path / "same.pt")
    stale = {**worlds, "Helsinki": envs.world_fingerprint("Tucson").to_dict()}
    save_prior(tmp_path / "stale.pt", hyper, standardizer, {"worlds": stale})
    with pytest.warns(WorldMismatchWarning, match=r"kernel prior .*stale.pt \(Helsinki\)"):
        load_prior(tmp_path / "stale.pt")
