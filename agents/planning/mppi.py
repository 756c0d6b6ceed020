"""The MPPI planner shared by every model-based agent (CLUE, CLUE w/o CB, DE-MBRL, oracle).

One decision (paper §"Confidence-based Control"):

1. **Sample** K action sequences ``a_k = μ + δ_k`` over H steps around the nominal plan μ
   (the previous plan shifted by one step), Gaussian δ with ``noise_std`` per action element,
   clipped to the action bounds; where a heating setpoint exceeds its cooling setpoint both take
   their midpoint (the env's documented rule), and δ is the perturbation actually applied.
2. **Roll out** each sequence through a dynamics model (:class:`DynamicsModel`), propagating
   the predicted mean, with the observation's forecast as the disturbances.
3. **Filter** (confidence on): drop every sequence whose first-step σ exceeds ε.
   *Band sample* (a departure, below): the first sample is not random but the nominal plan
   held inside the planning band on the steps the forecast says are occupied.
4. **Score** the rest by Eq. 12, ``Σ_{t=1..H} γᵗ (r_t − λ σ_t)``.
5. **Update** by Eq. 13: ``μ ← μ + Σ_k w_k δ_k / Σ_k w_k`` with ``w_k = exp(S_k / η)``
   (shifted by max S_k for numerical range), and act on ``μ[0]``.

The band sample. A heating setpoint below the zone's temperature costs nothing and changes
nothing, while one above it is charged as effort, so through the afternoon of a cooling day
MPPI's update walks the nominal heating setpoint down to 16-18 °C; when the evening (or the
morning's first occupied hour) then needs it at the band's 23 °C, that is 3-4 noise standard
deviations away, no sample reaches it, and the plan lets the zone fall out of the band with
the model predicting exactly that (on the August tuning week of Pittsburgh, most of online
CLUE's occupied violations were cold ones at 20:00-20:45 whose *predicted* temperature was
already below the band). So one of the K sequences is the nominal plan with, on each
forecast-occupied step, the heating setpoint raised to at least the planning band's lower
edge and the cooling setpoint lowered to at most its upper edge (:meth:`MPPIPlanner.band_sample`;
``band_sample=False`` in :class:`PlannerFields` turns it off). It is scored, filtered and
weighted like every other sample, so it moves the plan only where it scores best. Injecting a
structured sequence among MPPI's samples is a common practice (the unperturbed nominal, or an
ancillary controller's plan); the paper's MPPI samples only around the nominal.

Groups. When the objective and the model separate into independent parts (CLUE's per-zone GPs
with a per-zone reward), the planner solves each *group* of action elements on its own scores:
``groups[j]`` names the group of action element j, the model's state elements are mapped by
``state_groups``, the reward returns ``(K, G)``, and filtering, weights and fallback are per
group. With one group this is textbook MPPI; with five, each zone keeps the sequences whose own
first step is confident, which is the same optimisation when the parts are independent and
leaves K samples per zone instead of K for all. A group with no sequence left is reported in
:attr:`Plan.fallback` and the agent's fallback controller acts for it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
import torch

from agents.planning.reward import POWER_MODELS, check_comfort_margin, check_margin_sigmas
from agents.protocol import FALLBACK_NAMES
from envs.rules import resolve_setpoint_conflicts


@runtime_checkable
class DynamicsModel(Protocol):
    """A one-step model of the controlled state with its uncertainty."""

    def predict(
        self, state: torch.Tensor, action: torch.Tensor, disturbance: torch.Tensor, step: int
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """``state (K, S)``, ``action (K, A)``, ``disturbance (D,)``, 0-based horizon step →
        next-state mean ``(K, S)`` and variance ``(K, S)`` (zeros for an exact model)."""
        ...


RewardFn = Callable[[int, torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor], torch.Tensor]
"""``reward(step, state, next_state, action, sigma) -> (K, G)`` planning reward of one step;
``sigma`` ``(K, S)`` is the model's predicted standard deviation of ``next_state``."""


@dataclass(frozen=True)
class MPPIConfig:
    """MPPI hyperparameters (paper: K = 1000, H = 20, λ = 1e-2)."""

    samples: int = 1000
    """K, sampled action sequences per decision."""
    horizon: int = 20
    """H, planning horizon in steps."""
    temperature: float = 0.02
    """η of Eq. 13 (in units of the score). Chosen with CLUE on the tuning set
    (``leaderboard/suites/mppi.yaml``, the tuning rule): η = 0.02 / 0.05 / 0.1 gave 4.1 / 4.5 /
    5.5 % occupied violations at 0.944 / 0.942 / 0.950 of the schedule's energy; 0.05 before."""
    gamma: float = 0.99
    """γ, discount of Eq. 12."""
    noise_std: float = 1.5
    """Standard deviation of the action perturbation δ, in action units (°C)."""
    uncertainty_weight: float = 1e-2
    """λ of Eq. 12."""

    def __post_init__(self) -> None:
        if self.samples < 1 or self.horizon < 1:
            raise ValueError(
                f"samples and horizon must be >= 1, got {self.samples}, {self.horizon}"
            )
        if self.temperature <= 0 or self.noise_std <= 0:
            raise ValueError("temperature and noise_std must be > 0")
        if not 0 < self.gamma <= 1:
            raise ValueError(f"gamma must be in (0, 1], got {self.gamma}")
        if self.uncertainty_weight < 0:
            raise ValueError(f"uncertainty_weight must be >= 0, got {self.uncertainty_weight}")


def check_device(device: str) -> None:
    """Raise ``ValueError`` unless torch can use ``device`` here (a CUDA device on a build or
    machine without CUDA fails at once, not after minutes of data collection)."""
    try:
        where = torch.device(device)
    except (RuntimeError, TypeError) as error:
        raise ValueError(f"device {device!r} is not a torch device ({error})") from None
    if where.type == "cuda" and not torch.cuda.is_available():
        raise ValueError(
            f"device {device!r}: this torch has no CUDA device (a CPU build, or no GPU); "
            f"use device=cpu"
        )


@dataclass(frozen=True)
class PlannerFields:
    """The MPPI fields every model-based agent's config carries (inherit from this)."""

    # The planner's own defaults, stated once in MPPIConfig.
    samples: int = MPPIConfig.samples
    """K, MPPI samples."""
    horizon: int = MPPIConfig.horizon
    """H, planning horizon (steps)."""
    temperature: float = MPPIConfig.temperature
    """η of Eq. 13."""
    gamma: float = MPPIConfig.gamma
    """γ of Eq. 12."""
    noise_std: float = MPPIConfig.noise_std
    """MPPI perturbation std (°C)."""
    uncertainty_weight: float = MPPIConfig.uncertainty_weight
    """λ of Eq. 12."""
    comfort_margin: float = 0.4
    """°C by which the planning reward narrows the comfort band on each side (constraint
    tightening against model error; see :mod:`agents.planning.reward`). Chosen with CLUE on
    the tuning set (never January or July of the reported cities), the tuning rule each time:
    with ``e_star`` (``leaderboard/suites/tuning.yaml``: 0.25), then with ``fallback``
    (``leaderboard/suites/fallback.yaml``: 0.1, 0.25 just over the 0.95 energy cap), and again
    at online CLUE's current settings (tuning round 7, ``leaderboard/suites/comfort_margin.yaml``,
    two-week February and August episodes: margin 0.1 / 0.25 / 0.4 gave 3.4 / 2.2 / 1.8 %
    occupied violations at 0.889 / 0.902 / 0.913 of the schedule's energy, reward -147.2 /
    -149.2 / -151.6). Every planning agent shares it, so that DE-MBRL and CLUE differ in their
    model only; the oracle, whose model is exact, plans on the band's edge (0)."""
    margin_sigmas: float = 0.0
    """κ: the planning band is also narrowed by κ times the model's predicted σ of each step's
    temperature, on each side (a chance constraint, :mod:`agents.planning.reward`): the
    tightening grows where the model is unsure, as at the hour occupancy starts. 0 keeps the
    fixed margin alone. Tried with CLUE on the tuning set (``leaderboard/suites/
    margin_sigma.yaml``, the tuning rule): κ = 0 / 1 / 2 gave 4.1 / 3.0 / 2.1 % occupied
    violations at 0.944 / 0.959 / 0.975 of the schedule's energy; the rule kept 0."""
    band_sample: bool = True
    """Replace the first of the K samples with the nominal plan held inside the planning band
    on forecast-occupied steps (the module docstring, "The band sample"). Shared by every
    planning agent. Chosen with CLUE on the tuning set (``leaderboard/suites/band_sample.yaml``,
    the tuning rule): 4.4 % occupied violations with it against 5.2 % without, at 0.947 and
    0.946 of the schedule's energy."""
    fallback: str = "banded"
    """The rule-based controller that takes over a zone the agent does not plan for: "banded"
    (the building's schedule with occupied zones held inside the comfort band,
    :class:`agents.rule_based.BandedSchedule`) or "schedule" (the building's schedule as it
    is). Chosen with CLUE on the tuning set (``leaderboard/suites/fallback.yaml``, February and
    August weeks, the tuning rule): at e* = 1.0 the schedule gave 11.4 % occupied violations
    at 0.942 of its own energy, the banded fallback 5.2 % at 0.946 (margin 0.1). Shared by
    every planning agent, like the margin."""

    power_model: str = "effort"
    """How the planning reward prices a setpoint's energy (:mod:`agents.planning.reward`):
    "effort" (:class:`~agents.planning.reward.EffortPowerModel`, heating and cooling effort, the
    paper's proxy in watts) or "deadband" (:class:`~agents.planning.reward.DeadbandPowerModel`,
    the effort plus the load of holding a zone at its setpoint). Both are fitted on the
    history's metered power. Shared by every planning agent. Tried with CLUE on the tuning set
    (``leaderboard/suites/power_model.yaml``, the tuning rule): the effort / deadband model gave
    1.8 / 2.1 % occupied violations at 0.913 / 0.916 of the schedule's energy, reward -151.6 /
    -156.6; the rule kept the effort model."""

    def __post_init__(self) -> None:
        """Check every planner field now, before an agent collects data or fits a model."""
        self.mppi  # noqa: B018 - MPPIConfig checks its own fields
        if self.power_model not in POWER_MODELS:
            raise ValueError(f"power_model must be one of {POWER_MODELS}, got {self.power_model!r}")
        check_comfort_margin(self.comfort_margin)
        check_margin_sigmas(self.margin_sigmas)
        if self.fallback not in FALLBACK_NAMES:
            raise ValueError(f"fallback must be one of {FALLBACK_NAMES}, got {self.fallback!r}")

    @property
    def mppi(self) -> MPPIConfig:
        """The planner's config from these fields."""
        return MPPIConfig(
            samples=self.samples,
            horizon=self.horizon,
            temperature=self.temperature,
            gamma=self.gamma,
            noise_std=self.noise_std,
            uncertainty_weight=self.uncertainty_weight,
        )


@dataclass(frozen=True)
class Plan:
    """The outcome of one decision.

    Attributes:
        action: ``(A,)`` the first action of the updated plan.
        kept: ``(G,)`` sequences that passed the filter per group.
        fallback: ``(G,)`` bool, True where no sequence passed.
        first_sigma: ``(K, G)`` first-step σ of every sampled sequence.
        best_score: ``(G,)`` the best score per group (−inf where none kept).
        next_nominal: ``(H, A)`` the updated plan shifted by one step: the warm start of the
            next decision.
    """

    action: np.ndarray
    kept: np.ndarray
    fallback: np.ndarray
    first_sigma: np.ndarray
    best_score: np.ndarray
    next_nominal: np.ndarray


class MPPIPlanner:
    """Sampling-based MPC with the confidence filter and Eq. 12 objective.

    Args:
        config: the hyperparameters.
        low, high: ``(A,)`` action bounds.
        groups: ``(A,)`` group index of each action element (default: one group).
        state_groups: ``(S,)`` group index of each state element (default: one group).
        conflict_pairs: ``(P, 2)`` action index pairs (heating, cooling) whose order is
            enforced by the midpoint rule; None for none.
        device: where sampling and scoring run.

    The planner holds no state between decisions: the nominal plan goes in and the next one
    comes out (:attr:`Plan.next_nominal`), and the caller passes the random generator, so a
    decision is a pure function of its inputs (agents carry the plan as SB3 recurrent state).
    """

    def __init__(
        self,
        config: MPPIConfig,
        low: np.ndarray,
        high: np.ndarray,
        groups: np.ndarray | None = None,
        state_groups: np.ndarray | None = None,
        conflict_pairs: np.ndarray | None = None,
        device: torch.device | str = "cpu",
    ) -> None:
        self.config = config
        self.device = torch.device(device)
        self.low = torch.as_tensor(low, dtype=torch.float32, device=self.device)
        self.high = torch.as_tensor(high, dtype=torch.float32, device=self.device)
        a = self.low.shape[0]
        self.groups = torch.as_tensor(
            np.zeros(a, int) if groups is None else groups, device=self.device
        )
        self.n_groups = int(self.groups.max()) + 1
        self.state_groups = (
            None if state_groups is None else torch.as_tensor(state_groups, device=self.device)
        )
        self.pairs = (
            None if conflict_pairs is None else torch.as_tensor(conflict_pairs, device=self.device)
        )
        h = config.horizon
        self.discount = config.gamma ** torch.arange(
            1, h + 1, dtype=torch.float32, device=self.device
        )

    def initial_nominal(self, action: np.ndarray) -> np.ndarray:
        """A nominal plan ``(H, A)`` holding ``action (A,)`` over the horizon."""
        return np.repeat(np.asarray(action, dtype=np.float32)[None], self.config.horizon, 0)

    def _sample(
        self, mu: torch.Tensor, generator: torch.Generator
    ) -> tuple[torch.Tensor, torch.Tensor]:
        c = self.config
        noise = (
            torch.randn(
                (c.samples, c.horizon, mu.shape[1]), generator=generator, device=self.device
            )
            * c.noise_std
        )
        actions = self._feasible(mu + noise)
        return actions, actions - mu

    def _feasible(self, actions: torch.Tensor) -> torch.Tensor:
        """Sequences ``(..., A)`` clipped to the bounds, conflicts resolved by the midpoint."""
        actions = torch.minimum(torch.maximum(actions, self.low), self.high)
        if self.pairs is not None:
            h, k = self.pairs[:, 0], self.pairs[:, 1]
            actions[..., h], actions[..., k] = resolve_setpoint_conflicts(
                actions[..., h], actions[..., k], where=torch.where
            )
        return actions

    def band_sample(
        self, nominal: np.ndarray, occupied: np.ndarray, low: float, high: float
    ) -> np.ndarray:
        """The nominal plan held inside a band on occupied steps (the module docstring).

        Args:
            nominal: ``(H, A)`` the plan.
            occupied: ``(H,)`` bool, the steps to hold.
            low, high: the band (°C): each (heating, cooling) pair of the conflict pairs gets
                heating ≥ ``low`` and cooling ≤ ``high`` on occupied steps.

        Returns:
            ``(H, A)``; the nominal itself where the planner has no heating/cooling pairs.
        """
        out = np.array(nominal, dtype=np.float32, copy=True)
        if self.pairs is None:
            return out
        pairs = self.pairs.cpu().numpy()
        rows = np.asarray(occupied, bool)
        heat, cool = out[:, pairs[:, 0]], out[:, pairs[:, 1]]
        out[:, pairs[:, 0]] = np.where(rows[:, None], np.maximum(heat, low), heat)
        out[:, pairs[:, 1]] = np.where(rows[:, None], np.minimum(cool, high), cool)
        return out

    def _grouped(self, values: torch.Tensor) -> torch.Tensor:
        """Largest value per group, ``(K, S)`` → ``(K, G)``."""
        if self.state_groups is None:
            return values.amax(dim=-1, keepdim=True)
        out = torch.zeros(values.shape[0], self.n_groups, device=self.device, dtype=values.dtype)
        return out.scatter_reduce(
            1, self.state_groups.expand_as(values), values, "amax", include_self=False
        )

    @torch.no_grad()
    def plan(
        self,
        model: DynamicsModel,
        state: np.ndarray,
        disturbances: np.ndarray,
        reward: RewardFn,
        epsilon: float | np.ndarray | None,
        nominal: np.ndarray,
        generator: torch.Generator,
        candidate: np.ndarray | None = None,
    ) -> Plan:
        """One MPPI decision.

        Args:
            model: the dynamics model.
            state: ``(S,)`` current state.
            disturbances: ``(H, D)`` disturbances of steps t..t+H-1.
            reward: the planning reward.
            epsilon: the first-step σ threshold, one for all state elements or ``(S,)`` one
                each; a sequence is dropped from a group when any of the group's state
                elements exceeds its threshold. None disables the filter (no confidence).
            nominal: ``(H, A)`` the plan to perturb (previous ``next_nominal``, or
                :meth:`initial_nominal`).
            generator: the random stream of this decision.
            candidate: ``(H, A)`` a sequence that replaces the first random sample (clipped to
                the bounds and conflict-resolved like the others), e.g. :meth:`band_sample`;
                None keeps all K random.

        Returns:
            The :class:`Plan`.
        """
        c = self.config
        mu = torch.as_tensor(nominal, dtype=torch.float32, device=self.device)
        if mu.shape != (c.horizon, self.low.shape[0]):
            raise ValueError(
                f"nominal must be (H, A) = ({c.horizon}, {self.low.shape[0]}), "
                f"got {tuple(mu.shape)}"
            )
        actions, delta = self._sample(mu, generator)
        if candidate is not None:
            first = self._feasible(
                torch.as_tensor(candidate, dtype=torch.float32, device=self.device)
            )
            if first.shape != mu.shape:
                raise ValueError(f"candidate must be {tuple(mu.shape)}, got {tuple(first.shape)}")
            actions[0], delta[0] = first, first - mu
        x = torch.as_tensor(state, dtype=torch.float32, device=self.device).expand(c.samples, -1)
        dist = torch.as_tensor(disturbances, dtype=torch.float32, device=self.device)
        score = torch.zeros(c.samples, self.n_groups, device=self.device)
        first_sigma = exceed = None
        eps = (
            None
            if epsilon is None
            else torch.as_tensor(epsilon, dtype=torch.float32, device=self.device)
        )
        for t in range(c.horizon):
            x_next, var = model.predict(x, actions[:, t], dist[t], t)
            raw = var.clamp_min(0.0).sqrt()
            sigma = self._grouped(raw)
            if t == 0:
                first_sigma = sigma
                if eps is not None:
                    exceed = self._grouped((raw > eps).to(torch.float32)) > 0
            r = reward(t, x, x_next, actions[:, t], raw)
            score += self.discount[t] * (r - c.uncertainty_weight * sigma)
            x = x_next
        keep = torch.ones_like(score, dtype=torch.bool) if exceed is None else ~exceed
        keep &= torch.isfinite(score)
        masked = torch.where(keep, score, torch.full_like(score, -torch.inf))
        best = masked.amax(dim=0)
        kept = keep.sum(dim=0)
        ok = kept > 0
        weights = torch.where(
            keep, torch.exp((masked - torch.where(ok, best, 0.0)) / c.temperature), 0.0
        )
        weights = weights / weights.sum(dim=0).clamp_min(1e-30)
        w_elem = weights[:, self.groups]  # (K, A)
        update = torch.einsum("ka,kha->ha", w_elem, delta)
        ok_elem = ok[self.groups]
        mu = mu + torch.where(ok_elem, update, 0.0)
        assert first_sigma is not None  # set at t = 0; MPPIConfig checks horizon >= 1
        return Plan(
            action=mu[0].cpu().numpy(),
            kept=kept.cpu().numpy(),
            fallback=(~ok).cpu().numpy(),
            first_sigma=first_sigma.cpu().numpy(),
            best_score=best.cpu().numpy(),
            next_nominal=torch.cat([mu[1:], mu[-1:]], dim=0).cpu().numpy(),
        )
