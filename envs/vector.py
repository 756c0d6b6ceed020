"""A native vector env: many five-zone buildings stepped in one process, infos as arrays.

``gymnasium.make_vec(id, num_envs=N)`` uses it by default (the ids declare it as their
``vector_entry_point``); ``vectorization_mode="sync"|"async"`` still gives Gymnasium's wrappers.
Each sub-env is a :class:`~envs.five_zone_env.FiveZoneEnv` with the same arguments; sub-env i
is reset with ``seed + i``. What makes it cheap is the info: instead of merging N dicts per step
(what ``SyncVectorEnv`` does), the per-step records of all buildings are stacked once and the
info arrays are slices of that stack. Autoreset follows Gymnasium's default ``NEXT_STEP`` mode.
"""

from __future__ import annotations

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from envs import kernel
from envs.five_zone_env import FiveZoneEnv
from envs.schema import RECORD
from envs.step_io import STEP_INFO_BUILDER, as_array, kernel_setpoints, non_finite_error

_REC_REWARD, _REC_CONFLICTS = RECORD.offset("reward"), RECORD.offset("conflicts")


class FiveZoneVectorEnv(VectorEnv):
    """``num_envs`` five-zone buildings with the same arguments (see ``FiveZoneEnv``)."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, **env_kwargs) -> None:
        if not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        if env_kwargs.get("render_mode") is not None:
            raise ValueError(
                "the native vector env does not render; use "
                "vectorization_mode='sync' to render sub-envs"
            )
        self.envs = [FiveZoneEnv(**env_kwargs) for _ in range(num_envs)]
        self.num_envs = num_envs
        first = self.envs[0]
        self.single_observation_space = first.observation_space
        self.single_action_space = first.action_space
        self.observation_space = batch_space(first.observation_space, num_envs)
        self.action_space = batch_space(first.action_space, num_envs)
        self._action_shape = (num_envs, *(first.action_space.shape or ()))
        self._autoreset = np.zeros(num_envs, dtype=bool)
        self._no_record = RECORD.zeros()  # the record row of an env reset instead of stepped

    def reset(
        self, *, seed: int | list[int] | None = None, options: dict | None = None
    ) -> tuple[np.ndarray, dict]:
        seeds = (
            seed
            if isinstance(seed, list)
            else [None if seed is None else seed + i for i in range(self.num_envs)]
        )
        obs = [
            env.reset(seed=s, options=options)[0] for env, s in zip(self.envs, seeds, strict=True)
        ]
        self._autoreset[:] = False
        return np.array(obs), {}

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]:
        actions = self._checked_actions(actions)
        n = self.num_envs
        stepped = ~self._autoreset
        obs: list[np.ndarray] = []
        rows: list[np.ndarray] = []
        clipped: list[int] = []
        truncated: list[bool] = []
        # Python lists in the loop, stacked once after it: numpy's per-element access costs
        # more than the rest. Each env's observation buffer and record row stay untouched until
        # its next step.
        for i, (env, reset) in enumerate(zip(self.envs, self._autoreset.tolist(), strict=True)):
            if reset:
                obs.append(env.reset()[0])
                rows.append(self._no_record)
                clipped.append(0)
                truncated.append(False)
                continue
            o, rec, c = env._advance(actions[i])
            obs.append(o)
            rows.append(rec)
            clipped.append(c)
            truncated.append(env._t >= env.n_steps)
        recs = np.array(rows)
        self._autoreset = np.array(truncated)
        rewards = recs[:, _REC_REWARD].copy()
        info: dict = STEP_INFO_BUILDER.batch(recs)
        info["clipped_actions"] = np.array(clipped, dtype=np.int64)
        info["setpoint_conflicts"] = recs[:, _REC_CONFLICTS].astype(np.int64)
        for key in list(info):
            info["_" + key] = stepped
        return np.array(obs), rewards, np.zeros(n, dtype=bool), self._autoreset.copy(), info

    def _checked_actions(self, actions: np.ndarray) -> np.ndarray:
        """The batch ``(num_envs, *single_action_shape)`` checked whole (shape, dtype,
        finiteness) before any env steps, so a bad action leaves every env as it was."""
        a = as_array(actions)
        want = self._action_shape
        if a.shape != want:
            raise ValueError(f"actions have shape {a.shape}, expected {want}")
        a = kernel_setpoints(a, want)
        bad = kernel.first_non_finite_row(a)
        if bad >= 0:
            raise non_finite_error(a[bad], f"the action of env {bad}", "no env stepped")
        return a

    def close_extras(self, **kwargs) -> None:
        for env in self.envs:
            env.close()
