"""The model-based planning agent: any :class:`~agents.planning.mppi.DynamicsModel` + MPPI.

CLUE (:mod:`agents.clue.agent`), DE-MBRL (:mod:`agents.de_mbrl`) and the oracle MPC
(:mod:`agents.oracle`) are this one agent with different dynamics models; everything that
does not depend on the model lives here, once:

* the SB3 ``predict`` contract: one observation ``(obs_dim,)`` or a batch
  ``(n_envs, obs_dim)``, the MPPI warm start carried as recurrent state ``(plans,)`` with
  ``plans (n_envs, H, A)``, ``episode_start`` restarting a row from the fallback action;
* per-decision seeding: the sampling noise is seeded by ``seed`` and the observation's bytes,
  so a decision is a function of (observation, state) and of what the agent has learned and
  checked so far (online CLUE's data, the sensor check's sums): the same calls in the same
  order give the same decisions;
* planning groups: per zone, five groups (zone z owns heating z and cooling z, and its
  temperature); with shared setpoints, one group over (heating, cooling), expanded to every
  zone for the model and the reward (:class:`SharedSetpoints`);
* the confidence filter ``σ₁ > ε`` per zone where a threshold is given (None: no filter, as
  "CLUE w/o CB" and DE-MBRL), and the rule-based fallback (``fallback``: by default the
  building's schedule held inside the occupied comfort band,
  :class:`agents.rule_based.BandedSchedule`) for every group left without a sequence, and
  for the whole action if a shared reading is not finite or planning fails;
* per-zone sensor safety: a zone whose temperature reading is NaN or outside the observation
  space falls back alone (reason ``"sensor"``) while the others plan. Each zone's model sees
  only its own temperature (:mod:`agents.features`), so the bad reading is replaced by the
  middle of the comfort band for planning and that zone's plan is discarded; with shared
  setpoints one action serves every zone, so the whole action falls back;
* the sensor check (:mod:`agents.planning.sensor_check`, a departure from the paper): called
  one observation at a time with the state carried, each zone's reading is compared with the
  model's one-step prediction of it (the pending transition below) by a two-sided CUSUM of
  the residual standardised by ``sqrt(σ² + r²)`` (``residual_scale`` r ``(5,)`` °C, default
  :data:`~agents.planning.sensor_check.DEFAULT_RESIDUAL_SCALE`; an agent with held-out
  one-step errors sets its own). A zone whose evidence passes the threshold is distrusted
  (:attr:`PlanningAgent.distrusted`) and falls back alone (reason ``"distrust"``) until its
  readings agree again; with shared setpoints the whole action falls back. A second test, the
  shadow test (:attr:`PlanningAgent.shadow_check`, scale ``shadow_scale`` r_s), compares each
  reading with the model's open-loop prediction from the reading ``shadow_steps`` n_s steps
  ago, chained through the applied setpoints and observed disturbances (the n_s open-loop
  chains started in the last n_s steps advance together, one batched model call a step, each
  step with the model of its time; skipped by an agent that overrides :meth:`decision_model`,
  whose model of a past step is gone); a zone is distrusted if either test alarms. The checks
  (replaceable) start afresh with each episode;
* ``last_decision``: ``fallback``, ``fallback_reason``, ``fallback_zones``,
  ``n_trajectories``, ``sigma``, ``threshold``, ``decision_ms``, ``learn_ms`` (the part of it
  spent on the sensor check and :meth:`PlanningAgent.learn`), ``planning_errors``, and for
  one observation the model's one-step prediction of the action it returns:
  ``predicted_temperature`` and ``predicted_sigma`` ``(5,)`` °C and ``flagged`` ``(5,)``
  (``predicted_sigma > ε``; all False without a filter); for any call, ``distrusted``
  ``(5,)`` (the zones the sensor check distrusted for this decision; all False for a batch).
  The harness compares the prediction with the temperature the step ends at, which is how
  every episode measures the filter's precision and recall (:mod:`clue_gym.metrics`);
* learning from what happens: called one observation at a time with the recurrent state
  carried (as the harness and SB3's ``evaluate_policy`` do), the agent hands each executed
  transition ``(observation, action) → next observation`` to :meth:`PlanningAgent.learn`
  before deciding on the next one (a no-op here; online CLUE adds it to its data), after the
  sensor check has judged the new readings, so ``learn`` can skip the distrusted zones. A new
  episode (``episode_start``, or no state) starts with no pending transition;
* no silent failures: an exception in planning still acts safely (the fallback), but it is a
  fallback of reason ``"error"``, counted in :attr:`PlanningAgent.planning_errors`, and its
  first traceback is logged (``logging``, at ERROR) with the observation's time, so a bug never
  passes for a filter decision.

A subclass supplies the model and may override :meth:`PlanningAgent.decision_model` (the
oracle takes a fresh snapshot of the simulator there).
"""

from __future__ import annotations

import logging
import time
import zlib
from typing import Any

import numpy as np
import torch

from agents.data import applied_action
from agents.features import disturbance_horizon
from agents.planning.mppi import (
    DynamicsModel,
    MPPIConfig,
    MPPIPlanner,
    PlannerFields,
    RewardFn,
)
from agents.planning.reward import PlanningReward, PowerModel
from agents.planning.sensor_check import (
    DEFAULT_RESIDUAL_SCALE,
    DEFAULT_SHADOW_H,
    DEFAULT_SHADOW_K,
    DEFAULT_SHADOW_SCALE,
    DEFAULT_SHADOW_STEPS,
    SensorCheck,
)
from agents.protocol import FALLBACK_NAMES, FALLBACK_REASONS
from agents.rule_based import BandedSchedule, DefaultSchedule
from envs import N_ZONES, SETPOINT_HIGH, SETPOINT_LOW, observation_layout

__all__ = [
    "FALLBACK_REASONS",
    "PlanningAgent",
    "SharedSetpoints",
    "load_checkpoint",
    "summed_reward",
]

LOG = logging.getLogger(__name__)


def load_checkpoint(path: Any, file_format: str, what: str, saver: str) -> dict[str, Any]:
    """A saved agent's tensors and metadata, read with ``weights_only`` and checked.

    Args:
        path: the file.
        file_format: the ``"format"`` tag the saver wrote.
        what: the agent's name in messages (``"CLUE agent"``).
        saver: the call that writes such a file (``"CLUEAgent.save(path)"``).

    Raises:
        FileNotFoundError: no file at ``path``.
        ValueError: the file is unreadable or not of ``file_format``.
    """
    from pathlib import Path

    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"no {what} file at {p}; write one with {saver}")
    try:
        blob = torch.load(p, weights_only=True)
    except Exception as exc:  # noqa: BLE001 - any unreadable file gets the same advice
        why = " ".join(str(exc).split())[:200]  # torch's message spans lines: one line here
        raise ValueError(f"{p} is not a {what} file ({why}); write one with {saver}") from exc
    if not isinstance(blob, dict) or blob.get("format") != file_format:
        raise ValueError(
            f"{p} is not a {what} file (format {file_format!r} expected); write one with {saver}"
        )
    return blob


class SharedSetpoints:
    """A per-zone model seen through a shared (heating, cooling) action ``(K, 2)``."""

    def __init__(self, model: DynamicsModel) -> None:
        self.inner = model

    def predict(
        self, state: torch.Tensor, action: torch.Tensor, disturbance: torch.Tensor, step: int
    ) -> tuple[torch.Tensor, torch.Tensor]:
        full = action.repeat_interleave(N_ZONES, dim=-1)  # (K, 10): heating ×5, cooling ×5
        return self.inner.predict(state, full, disturbance, step)


def summed_reward(reward: RewardFn) -> RewardFn:
    """A per-zone planning reward ``(K, 5)`` summed into one group ``(K, 1)`` with the shared
    action expanded like :class:`SharedSetpoints`."""

    def total(
        step: int,
        state: torch.Tensor,
        next_state: torch.Tensor,
        action: torch.Tensor,
        sigma: torch.Tensor,
    ) -> torch.Tensor:
        full = action.repeat_interleave(N_ZONES, dim=-1)
        return reward(step, state, next_state, full, sigma).sum(-1, keepdim=True)

    return total


FALLBACKS: dict[str, type[DefaultSchedule]] = {
    "schedule": DefaultSchedule,
    "banded": BandedSchedule,
}
"""The safe controllers a planning agent can fall back to, by name."""
assert set(FALLBACKS) == set(FALLBACK_NAMES)


class PlanningAgent:
    """MPPI over a dynamics model with a rule-based fallback; see the module docstring.

    Args:
        model: the dynamics model, per-zone actions ``(K, 10)``.
        power: the planning reward's power model.
        threshold: the first-step σ threshold ε per zone ``(5,)`` (°C) or one for all; None
            plans without the filter (fallback only for non-finite observations or failures).
        mppi: the planner's hyperparameters.
        forecast_steps: F of the env's observations (at least ``mppi.horizon - 1``).
        reward_mode: the env's reward mode.
        shared_setpoints: act with 2 values (the env's ``shared_setpoints=True``).
        seed: seeds the sampling noise (with each observation).
        device: torch device of planning.
        comfort_margin: °C the planning reward narrows the comfort band by on each side.
        fallback: the safe controller, one of :data:`FALLBACKS`: ``"schedule"`` (the
            building's, :class:`~agents.rule_based.DefaultSchedule`) or ``"banded"`` (it,
            with occupied zones held inside the comfort band,
            :class:`~agents.rule_based.BandedSchedule`).
        band_sample: one of the K samples is the nominal plan held inside the planning band on
            forecast-occupied steps (:meth:`~agents.planning.mppi.MPPIPlanner.band_sample`).
        hemisphere: the comfort band's seasons, the env's ``hemisphere`` (``"north"`` or
            ``"south"``): the planning reward's band and the banded fallback's follow it.
        margin_sigmas: κ, the planning band narrowed by κ times the predicted σ as well.
    """

    def __init__(
        self,
        model: DynamicsModel,
        power: PowerModel,
        threshold: float | np.ndarray | None,
        mppi: MPPIConfig,
        forecast_steps: int = 20,
        reward_mode: str = "clue",
        shared_setpoints: bool = False,
        seed: int = 0,
        device: str | torch.device = "cpu",
        comfort_margin: float = 0.0,
        fallback: str = PlannerFields.fallback,
        band_sample: bool = PlannerFields.band_sample,
        *,
        hemisphere: str = "north",
        margin_sigmas: float = PlannerFields.margin_sigmas,
    ) -> None:
        if fallback not in FALLBACKS:
            raise ValueError(f"fallback must be one of {tuple(FALLBACKS)}, got {fallback!r}")
        if forecast_steps < mppi.horizon - 1:
            raise ValueError(
                f"horizon {mppi.horizon} needs forecast_steps >= "
                f"{mppi.horizon - 1}, got {forecast_steps}"
            )
        self.model, self.power, self.mppi = model, power, mppi
        self.threshold = (
            None
            if threshold is None
            else np.broadcast_to(np.asarray(threshold, dtype=np.float64), (N_ZONES,)).copy()
        )
        self.forecast_steps, self.reward_mode = int(forecast_steps), reward_mode
        self.layout = observation_layout(forecast_steps)
        self.shared_setpoints = bool(shared_setpoints)
        self.seed = int(seed)
        self.fallback = FALLBACKS[fallback](
            forecast_steps=forecast_steps, shared_setpoints=shared_setpoints, hemisphere=hemisphere
        )
        self.hemisphere = self.fallback.hemisphere  # checked by the fallback
        self.reward = PlanningReward(
            power, reward_mode, comfort_margin, self.hemisphere, margin_sigmas
        )
        self.band_sample = bool(band_sample)
        self.planner = self._make_planner(torch.device(device))
        self._last: dict[str, Any] | None = None
        zones = self.layout.groups["zone_temperature"]
        self._temp_low, self._temp_high = self.layout.low[zones], self.layout.high[zones]
        #: the readings every zone plans with (all but the zone temperatures)
        self._shared_readings = np.ones(self.layout.dim, bool)
        self._shared_readings[zones] = False
        #: planning calls that raised (each acted with the fallback, reason ``"error"``)
        self.planning_errors = 0
        #: the last single-observation decision, awaiting the observation it leads to:
        #: ``(observation, applied action, predicted mean (5,), predicted σ (5,))``
        self._pending: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None
        #: the sensor check (its ``k``, ``h``); ``SensorCheck(h=math.inf)`` switches it off
        self.sensor_check = SensorCheck()
        #: r_z ``(5,)`` °C, the one-step residual the model's σ leaves out (the hook for an
        #: agent to set from its held-out one-step errors:
        #: :func:`agents.planning.sensor_check.residual_scale_from_errors`)
        self.residual_scale = np.full(N_ZONES, DEFAULT_RESIDUAL_SCALE)
        #: the shadow check (:mod:`agents.planning.sensor_check`, "The shadow test"): the same
        #: CUSUM rule over the n_s-step open-loop residual; ``SensorCheck(h=math.inf)`` or
        #: ``shadow_steps = 0`` switches it off
        self.shadow_check = SensorCheck(k=DEFAULT_SHADOW_K, h=DEFAULT_SHADOW_H)
        #: n_s, the steps the shadow prediction runs open loop
        self.shadow_steps = DEFAULT_SHADOW_STEPS
        #: r_s ``(5,)`` °C, the n_s-step residual scale of a clean sensor
        self.shadow_scale = np.full(N_ZONES, DEFAULT_SHADOW_SCALE)
        #: ``(5,)`` °C the last shadow residual, reading − n_s-step prediction (NaN: skipped)
        self.shadow_error = np.full(N_ZONES, np.nan)
        #: the open-loop chains of the shadow test, oldest first: ``(c, 5)`` °C, chain i
        #: started ``c − i`` steps ago from that step's readings
        self._shadow = np.empty((0, N_ZONES))
        #: ``(5,)`` consecutive good readings per zone, up to the newest observation
        self._good = np.zeros(N_ZONES, int)

    def _make_planner(self, device: torch.device) -> MPPIPlanner:
        """Per zone: five groups (zone z owns heating z and cooling z). Shared setpoints: one
        group over the two values."""
        c, zones = self.mppi, np.arange(N_ZONES)
        if self.shared_setpoints:
            return MPPIPlanner(
                c,
                np.full(2, SETPOINT_LOW),
                np.full(2, SETPOINT_HIGH),
                state_groups=np.zeros(N_ZONES, int),
                conflict_pairs=np.array([[0, 1]]),
                device=device,
            )
        return MPPIPlanner(
            c,
            np.full(2 * N_ZONES, SETPOINT_LOW),
            np.full(2 * N_ZONES, SETPOINT_HIGH),
            groups=np.concatenate([zones, zones]),
            state_groups=zones,
            conflict_pairs=np.stack([zones, zones + N_ZONES], 1),
            device=device,
        )

    def decision_model(self, observation: np.ndarray) -> DynamicsModel:
        """The per-zone model one decision plans with (default :attr:`model`).

        Args:
            observation: ``(obs_dim,)``, finite.
        """
        return self.model

    def learn(
        self,
        observation: np.ndarray,
        action: np.ndarray,
        next_observation: np.ndarray,
        predicted: np.ndarray,
        predicted_sigma: np.ndarray,
    ) -> None:
        """One executed transition, before the decision on ``next_observation`` (no-op here).

        Args:
            observation: ``(obs_dim,)`` the observation the action was decided on.
            action: ``(10,)`` (or ``(2,)`` shared) the setpoints the env applies: the returned
                action after the env's clipping and conflict rule.
            next_observation: ``(obs_dim,)`` the observation the step ended with.
            predicted, predicted_sigma: ``(5,)`` the model's one-step mean and σ (°C) of the
                zone temperatures for ``action``, made at decision time (NaN if none).
        """

    def start_episode(self) -> None:
        """A single observation starts an episode (``episode_start``, or no state): forget
        what belonged to the last one (a no-op here)."""

    def decision_extras(self) -> dict[str, Any]:
        """Agent-specific entries of ``last_decision`` (none here; online CLUE reports its
        data's size)."""
        return {}

    @property
    def distrusted(self) -> np.ndarray:
        """``(5,)`` bool: the zones whose readings the sensor check distrusts now, by either
        test (one-step or shadow; for :meth:`learn`: after the check has judged
        ``next_observation``)."""
        return self.sensor_check.distrusted | self.shadow_check.distrusted

    # -- the contract -------------------------------------------------------------------
    @property
    def last_decision(self) -> dict[str, Any] | None:
        """``fallback`` (any zone), ``fallback_reason`` (:data:`FALLBACK_REASONS`),
        ``fallback_zones``, ``n_trajectories`` (fewest kept over zones), ``sigma`` (smallest
        first-step σ sampled, °C), ``threshold`` (ε; inf without the filter), ``decision_ms``
        (per observation), ``planning_errors`` (so far, this agent), ``distrusted`` ``(5,)``
        (the sensor check's zones; see the module docstring)."""
        return self._last

    @property
    def action_dim(self) -> int:
        return 2 if self.shared_setpoints else 2 * N_ZONES

    def predict(
        self,
        observation: np.ndarray,
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
        """Setpoints for one observation ``(obs_dim,)`` or a batch ``(n_envs, obs_dim)``.

        The MPPI warm start travels as SB3 recurrent state: ``state = (plans,)`` with ``plans
        (n_envs, H, A)``; None or ``episode_start`` starts a row from the fallback action. The
        sampling noise is seeded by ``seed`` and the observation. With one observation and the
        state carried, the transition since the last call is checked (sensor check) and handed
        to :meth:`learn` first; the same calls in the same order give the same decisions.
        """
        obs = np.asarray(observation, dtype=np.float64)
        if obs.ndim not in (1, 2) or obs.shape[-1] != self.layout.dim:
            raise ValueError(
                f"observation must be (obs_dim,) or (n_envs, obs_dim) with obs_dim "
                f"{self.layout.dim}, got shape {obs.shape}"
            )
        batch = np.atleast_2d(obs)
        n = len(batch)
        if n == 0:  # a vector env with no live rows: nothing to decide, nothing to learn
            empty = np.zeros((0, self.mppi.horizon, self.action_dim), np.float32)
            return np.zeros((0, self.action_dim), np.float32), (empty,)
        starts = (
            np.ones(n, bool)
            if state is None or episode_start is None
            else np.broadcast_to(np.asarray(episode_start, bool).reshape(-1), (n,))
        )
        plans = None if state is None else np.asarray(state[0], dtype=np.float32)
        if plans is not None and plans.shape != (n, self.mppi.horizon, self.action_dim):
            plans, starts = None, np.ones(n, bool)
        t0 = time.perf_counter()
        if n == 1 and not starts[0] and self._pending is not None:
            self._check_sensors(batch[0], *self._pending)
            self.learn(*self._pending[:2], batch[0], *self._pending[2:])
        learn_ms = 1e3 * (time.perf_counter() - t0)
        if n > 1 or starts[0]:
            self.sensor_check.reset()
            self.shadow_check.reset()
            self._shadow = np.empty((0, N_ZONES))
            self._good = self._valid_readings(batch[0]).astype(int)
            self.shadow_error = np.full(N_ZONES, np.nan)
            if n == 1:
                self.start_episode()
        self._pending = None
        distrusted = self.distrusted if n == 1 else np.zeros(N_ZONES, bool)
        actions, records, next_plans = [], [], []
        for row, o in enumerate(batch):
            nominal = None if plans is None or starts[row] else plans[row]
            a, rec, nxt = self._decide(o, nominal, distrusted)
            actions.append(a)
            records.append(rec)
            next_plans.append(nxt)
        out = np.stack(actions).astype(np.float32)
        if n == 1:
            rec = records[0]
            self._pending = (
                batch[0].copy(),
                applied_action(out[0]),
                rec["predicted_temperature"],
                rec["predicted_sigma"],
            )
        self._last = {
            "fallback": any(r["fallback"] for r in records),
            "fallback_reason": min(
                (r["fallback_reason"] for r in records), key=FALLBACK_REASONS.index
            ),
            "fallback_zones": int(sum(r["fallback_zones"] for r in records)),
            "n_trajectories": int(min(r["n_trajectories"] for r in records)),
            "sigma": float(min(r["sigma"] for r in records)),
            "threshold": float("inf") if self.threshold is None else float(self.threshold.min()),
            "decision_ms": 1e3 * (time.perf_counter() - t0) / n,
            "learn_ms": learn_ms,
            "planning_errors": self.planning_errors,
            "distrusted": distrusted,
        }
        if n == 1:
            sigma = records[0]["predicted_sigma"]
            self._last.update(
                predicted_temperature=records[0]["predicted_temperature"],
                predicted_sigma=sigma,
                flagged=(
                    np.zeros(N_ZONES, bool)
                    if self.threshold is None
                    else np.nan_to_num(sigma, nan=0.0) > self.threshold
                ),
            )
        self._last.update(self.decision_extras())
        return (out[0] if obs.ndim == 1 else out), (np.stack(next_plans),)

    def _valid_readings(self, obs: np.ndarray) -> np.ndarray:
        """``(5,)`` bool: the zone temperature readings that are finite and in range."""
        temps = self.layout.get(obs, "zone_temperature")
        with np.errstate(invalid="ignore"):
            return np.isfinite(temps) & (temps >= self._temp_low) & (temps <= self._temp_high)

    def _check_sensors(
        self,
        obs: np.ndarray,
        previous: np.ndarray,
        action: np.ndarray,
        predicted: np.ndarray,
        predicted_sigma: np.ndarray,
    ) -> None:
        """Judge the readings of ``obs``: against the pending one-step prediction, and against
        the shadow prediction from the reading ``shadow_steps`` steps ago (``previous`` and
        ``action``: the step that led to ``obs``)."""
        temps = self.layout.get(obs, "zone_temperature")
        valid = self._valid_readings(obs)
        self.sensor_check.update(
            temps, predicted, predicted_sigma, np.asarray(self.residual_scale, float), valid
        )
        self._good = np.where(valid, self._good + 1, 0)
        self.shadow_error = np.full(N_ZONES, np.nan)
        n_s = int(self.shadow_steps)
        if n_s < 1 or type(self).decision_model is not PlanningAgent.decision_model:
            return  # off, or a model made per decision (the oracle): no model of past steps
        try:
            shadow = self._advance_shadow(previous, action, n_s)
        except Exception:  # noqa: BLE001 - a check's prediction is never a reason to fail
            self._shadow = np.empty((0, N_ZONES))
            return
        use = valid & (self._good > n_s)
        if shadow is None or not use.any():
            return
        self.shadow_error = np.where(use, temps - shadow, np.nan)
        self.shadow_check.update(
            temps, shadow, np.zeros(N_ZONES), np.asarray(self.shadow_scale, float), use
        )

    def _advance_shadow(
        self, previous: np.ndarray, action: np.ndarray, n_s: int
    ) -> np.ndarray | None:
        """Start an open-loop chain from the readings of ``previous`` and advance every chain
        one step through ``action`` and ``previous``'s disturbances (the model's one-step
        means, all chains in one call). Returns the ``(5,)`` °C prediction of the chain that
        has now run ``n_s`` steps (None before there is one). A zone with a bad reading
        starts from the middle of the comfort band; ``use`` keeps it out of the test."""
        temps = self.layout.get(previous, "zone_temperature").astype(np.float64)
        if not np.all(np.isfinite(temps)):
            month = int(round(float(self.layout.get(previous, "month"))))
            temps[~np.isfinite(temps)] = 0.5 * sum(self.reward.band(month))
        chains = np.concatenate([self._shadow, temps[None]])
        device = self.planner.device
        model = self.decision_model(previous)
        dist = disturbance_horizon(previous, self.forecast_steps, 1)[0]
        with torch.no_grad():
            state, _ = model.predict(
                torch.as_tensor(chains, dtype=torch.float32, device=device),
                torch.as_tensor(action, dtype=torch.float32, device=device)[None].expand(
                    len(chains), -1
                ),
                torch.as_tensor(dist, dtype=torch.float32, device=device),
                0,
            )
        chains = state.double().cpu().numpy()
        if len(chains) < n_s:
            self._shadow = chains
            return None
        self._shadow = chains[len(chains) - n_s + 1 :]
        return chains[len(chains) - n_s]

    def _when(self, obs: np.ndarray) -> str:
        """``month-day hh:mm`` of an observation, for messages."""
        month, day, hour = (
            float(self.layout.get(obs, k)) for k in ("month", "day_of_month", "hour")
        )
        return f"{month:02.0f}-{day:02.0f} {int(hour):02d}:{round(hour % 1 * 60):02d}"

    def _generator(self, obs: np.ndarray) -> torch.Generator:
        key = zlib.crc32(np.ascontiguousarray(obs, dtype=np.float32).tobytes())
        return torch.Generator(device=self.planner.device).manual_seed(
            (self.seed * 1_000_003 + key) % 2**63
        )

    def _decide(
        self, obs: np.ndarray, nominal: np.ndarray | None, distrusted: np.ndarray
    ) -> tuple[np.ndarray, dict[str, Any], np.ndarray]:
        safe, _ = self.fallback.predict(obs)

        def fallback(reason: str) -> dict[str, Any]:
            return {
                "fallback": True,
                "fallback_reason": reason,
                "fallback_zones": N_ZONES,
                "n_trajectories": 0,
                "sigma": float("nan"),
                "predicted_temperature": np.full(N_ZONES, np.nan),
                "predicted_sigma": np.full(N_ZONES, np.nan),
            }

        start = self.planner.initial_nominal(safe)
        temps = self.layout.get(obs, "zone_temperature").copy()
        bad_sensor = ~np.isfinite(temps) | (temps < self._temp_low) | (temps > self._temp_high)
        distrust = distrusted & ~bad_sensor  # planned like the others, its plan discarded
        shared = obs[self._shared_readings]
        if not np.all(np.isfinite(shared)) or (self.shared_setpoints and bad_sensor.any()):
            return safe, fallback("sensor" if np.all(np.isfinite(shared)) else "observation"), start
        if bad_sensor.any():
            month = int(round(float(self.layout.get(obs, "month"))))
            temps[bad_sensor] = 0.5 * sum(self.reward.band(month))
        try:
            dist = disturbance_horizon(obs, self.forecast_steps, self.mppi.horizon)
            month = int(round(float(self.layout.get(obs, "month"))))
            reward = self.reward.for_decision(
                month, dist[:, 4:], self.planner.device, outdoor=dist[:, 0]
            )
            model = self.decision_model(obs)
            if self.shared_setpoints:
                reward, model = summed_reward(reward), SharedSetpoints(model)
            nominal = start if nominal is None else nominal
            candidate = (
                self.planner.band_sample(
                    nominal, self.reward.occupied_steps(dist[:, 4:]), *self.reward.band(month)
                )
                if self.band_sample
                else None
            )
            plan = self.planner.plan(
                model,
                temps,
                dist,
                reward,
                self.threshold,
                nominal,
                self._generator(obs),
                candidate,
            )
        except Exception:  # noqa: BLE001 - the control loop must never raise: act safely,
            # but say so: counted, reason "error", the first traceback logged.
            self.planning_errors += 1
            if self.planning_errors == 1:
                LOG.exception(
                    "%s: planning failed at the observation of %s; acting with the fallback "
                    "(fallback_reason='error'; later failures are counted in "
                    "planning_errors, not logged)",
                    type(self).__name__,
                    self._when(obs),
                )
            return safe, fallback("error"), start
        action = plan.action.astype(np.float64)
        groups = np.flatnonzero(plan.fallback | bad_sensor | distrust)
        if self.shared_setpoints and len(groups):
            action = safe.astype(np.float64)
        elif len(groups):
            action[groups], action[groups + N_ZONES] = safe[groups], safe[groups + N_ZONES]
        if not np.all(np.isfinite(action)):
            return safe, fallback("plan"), start
        action = np.clip(action, SETPOINT_LOW, SETPOINT_HIGH)
        try:
            per_zone = model.inner if isinstance(model, SharedSetpoints) else model
            predicted, predicted_sigma = self._one_step(per_zone, temps, action, dist[0])
        except Exception:  # noqa: BLE001 - the prediction is a record, never a reason to fail
            predicted = predicted_sigma = np.full(N_ZONES, np.nan)
        predicted[bad_sensor] = predicted_sigma[bad_sensor] = np.nan
        zones = N_ZONES if self.shared_setpoints and len(groups) else len(groups)
        return (
            action,
            {
                "fallback": bool(len(groups)),
                "fallback_reason": (
                    "sensor"
                    if bad_sensor.any()
                    else "distrust"
                    if distrust.any()
                    else "filter"
                    if len(groups)
                    else "none"
                ),
                "fallback_zones": int(zones),
                "n_trajectories": int(plan.kept.min()),
                "sigma": float(plan.first_sigma.min()),
                "predicted_temperature": predicted,
                "predicted_sigma": predicted_sigma,
            },
            plan.next_nominal,
        )

    def _one_step(
        self, model: DynamicsModel, temps: np.ndarray, action: np.ndarray, disturbance: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """The per-zone model's one-step mean and σ ``(5,)`` °C for the action the agent
        returns, as the env will apply it (per zone, clipped, conflicts resolved)."""
        device = self.planner.device
        state = torch.as_tensor(temps, dtype=torch.float32, device=device)[None]
        act = torch.as_tensor(applied_action(action), dtype=torch.float32, device=device)[None]
        dist = torch.as_tensor(disturbance, dtype=torch.float32, device=device)
        with torch.no_grad():
            mean, var = model.predict(state, act, dist, 0)
        return (
            mean[0].double().cpu().numpy(),
            var[0].clamp_min(0.0).sqrt().double().cpu().numpy(),
        )
