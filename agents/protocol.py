"""The agent contract: SB3's ``PolicyPredictor`` call plus optional, declared capabilities.

Any object with a ``predict`` of SB3's signature is an :class:`Agent`: our controllers, SB3
models (``PPO``, ``SAC``, their policies) and anything else. So SB3's ``evaluate_policy`` runs our
agents and :func:`clue_gym.harness.evaluate` runs SB3 models, both unchanged.

Optional capabilities are small Protocols of their own, checked with ``isinstance`` (they are
``runtime_checkable``) rather than ``hasattr`` scattered through the code:

* :class:`SupportsLastDecision`: ``last_decision``, a flat record about the latest ``predict``
  call (was a fallback used, how many trajectories were kept, predicted σ, ...). The harness
  logs each key as a ``decision_<key>`` column and reports ``fallback_rate`` from ``"fallback"``.
* :class:`SupportsSave`: ``save(path)`` and the classmethod ``load(path)``.
* :class:`SupportsFit`: ``fit(env, seed=...)``, learning from interaction with an env.

``isinstance`` on a runtime-checkable Protocol checks only that the members exist, not their
signatures; the conformance suite (``tests/agents/test_conformance.py``) checks behaviour.

The contract lives in ``agents`` so that the agents and their data tools can name it without
importing ``clue_gym`` (the arrows run ``clue_gym → agents``); :mod:`clue_gym.agent` re-exports it
under the same names.
"""

from __future__ import annotations

from collections.abc import Mapping
from os import PathLike
from typing import Any, Protocol, Self, runtime_checkable

import numpy as np

__all__ = [
    "DECISION_KEYS",
    "FALLBACK_NAMES",
    "FALLBACK_REASONS",
    "Agent",
    "DecisionValue",
    "SupportsFit",
    "SupportsLastDecision",
    "SupportsSave",
]

DecisionValue = bool | int | float | str | np.ndarray
"""A value of a ``last_decision`` record: a scalar that fits in one log column, or a 1-D
per-zone array (the harness writes it as ``<key>_1 .. <key>_5``)."""

FALLBACK_NAMES = ("banded", "schedule")
"""The rule-based controllers a planning agent can fall back to (``fallback=`` of its config):
``banded`` the building's schedule with occupied zones held inside the comfort band,
``schedule`` the building's schedule as it is (:mod:`agents.rule_based`)."""

FALLBACK_REASONS = ("error", "observation", "plan", "sensor", "distrust", "filter", "none")
"""Why a planning agent fell back, most severe first (a batch reports its most severe row's):
``error`` planning raised; ``observation`` a reading every zone plans with (calendar, weather,
occupancy, forecast) is not finite; ``plan`` the plan is not finite; ``sensor`` a zone's
temperature reading is missing (NaN) or outside the observation space, so that zone alone
falls back; ``distrust`` the sensor check distrusts a zone's readings (they keep disagreeing
with the model's predictions of them); ``filter`` the confidence filter left some zone
without a sequence; ``none`` no fallback."""

DECISION_KEYS: Mapping[str, str] = {
    "fallback": "bool: the agent fell back to its safe controller at this step",
    "fallback_reason": "str: why it fell back, one of FALLBACK_REASONS ('none' if it did not)",
    "n_trajectories": "int: sampled trajectories kept after the safety filter",
    "sigma": "float: predicted standard deviation (°C) of the decisive quantity",
    "threshold": "float: the uncertainty threshold the decision was compared with",
    "predicted_temperature": "(5,) °C: the model's one-step prediction for the returned action",
    "predicted_sigma": "(5,) °C: its standard deviation (the σ the filter compares with ε)",
    "flagged": "(5,) bool: predicted_sigma > ε for the returned action",
    "distrusted": "(5,) bool: zones whose sensor readings the agent distrusts",
    "e_star": "float: the acceptable one-step model error (°C) the filter was translated from",
    "dataset_points": "int: transitions per zone the model conditions on (online CLUE)",
    "learn_ms": "float: ms of the call spent judging and learning from the last transition",
}
"""Conventional ``last_decision`` keys and their meaning; agents may report others too."""


@runtime_checkable
class Agent(Protocol):
    """Anything with SB3's ``PolicyPredictor.predict``.

    Implementations accept a single observation ``(obs_dim,)`` and answer with one action
    ``(action_dim,)``, or a batch ``(n_envs, obs_dim)`` and answer ``(n_envs, action_dim)``.
    """

    def predict(
        self,
        observation: np.ndarray,
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """Choose the action(s) for observation(s).

        Args:
            observation: ``(obs_dim,)`` or ``(n_envs, obs_dim)``.
            state: recurrent state from the previous call, or None at the start.
            episode_start: ``(n_envs,)`` bool, True where an episode has just begun.
            deterministic: act greedily (our controllers are always deterministic).

        Returns:
            ``(action, state)``: ``(action_dim,)`` or ``(n_envs, action_dim)``, and the next
            recurrent state (None for stateless agents).
        """
        ...


@runtime_checkable
class SupportsLastDecision(Protocol):
    """An agent that explains its latest decision.

    ``last_decision`` is None before the first ``predict``; afterwards a flat mapping from
    names (see :data:`DECISION_KEYS`) to scalars or per-zone arrays about the latest call.
    For a batched call the record describes the batch as a whole (e.g. ``fallback`` True if
    any row fell back).
    """

    @property
    def last_decision(self) -> Mapping[str, DecisionValue] | None:
        """The record of the latest ``predict`` call, or None before the first."""
        ...


@runtime_checkable
class SupportsSave(Protocol):
    """An agent that can be written to disk and read back.

    ``type(agent).load(path)`` must return an agent whose ``predict`` answers exactly as the
    saved one did (the conformance suite checks this round trip).
    """

    def save(self, path: str | PathLike[str]) -> None:
        """Write the agent to ``path`` (a file; parent folders must exist)."""
        ...

    @classmethod
    def load(cls, path: str | PathLike[str]) -> Self:
        """Read an agent written by :meth:`save`."""
        ...


@runtime_checkable
class SupportsFit(Protocol):
    """An agent that learns from interaction with an environment.

    The training budget (steps, days, ...) belongs to the agent's frozen config, so the call
    is the same for every learner.
    """

    def fit(self, env: Any, *, seed: int = 0) -> None:
        """Learn from ``env`` (a Gymnasium env), seeding all randomness with ``seed``."""
        ...
