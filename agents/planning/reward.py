"""The planning reward: the env's reward (paper Eq. 2) on predicted temperatures, per zone.

``r_z = −w·λ_E·P_z − (1 − w)·λ_T·violation_z / 5`` with the constants the env publishes
(:mod:`envs.reward`), the comfort band of the decision's month and ``w`` from the forecast
occupancy of each step. Summed over zones this is the env's reward with its power replaced by
the model's; kept per zone, it lets the planner optimise the five zones as separate groups.

The power ``P_z`` comes from :class:`EffortPowerModel`: the paper's energy proxy (the L1
distance between the setpoint and the zone temperature, after Gnu-RL), taken one-sided —
heating effort ``(T_heat − T)⁺`` and cooling effort ``(T − T_cool)⁺``, because a zone inside its
deadband draws no zone-level heating or cooling however far the other setpoint is — and turned
into watts by non-negative least squares of the recorded HVAC power on those efforts (one
heating and one cooling coefficient per zone, plus outdoor-temperature and constant terms that
do not depend on the action). This is the paper's proxy in the env's units, so the planning
reward weighs energy against comfort as the env's reward does. It sees no steady holding power
(a zone held at its heating setpoint shows no effort), so it under-rewards lower occupied
setpoints; the issue's alternative, a power model learned from the same data with the
predicted temperatures as inputs, is not built yet and would be measured against this one in
the env's true reward.

The comfort band can be narrowed by a margin on each side (:attr:`PlanningReward.margin`,
the agents' ``comfort_margin``): constraint tightening, the usual robust-MPC answer to model
error. A planner that trusts its model puts the temperature on the band's edge whenever energy
is cheaper there, and a prediction error of a few tenths of a degree then becomes a
violation; the margin trades a little energy for those violations. The env's reward is
unchanged: the margin is the planner's, and each agent's config states its value.

The margin can also grow with the model's uncertainty (:attr:`PlanningReward.margin_sigmas`,
κ, the agents' ``margin_sigmas``): the band is narrowed by ``margin + κ·σ`` where σ is the
predicted standard deviation of the step's zone temperature, i.e. the planner asks that the
temperature lie in the band with a probability set by κ (under a Gaussian prediction, κ = 1
is about 84 % per side). A departure from the paper, whose objective penalises σ only
linearly (λσ of Eq. 12, λ = 0.01 per °C, small beside the comfort term): the fixed margin
spends energy at every step to cover errors that occur at a few (the hour occupancy starts,
when the zones warm by 1-2 °C in a step without heating and the model's error is largest).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, overload

import numpy as np
import torch

from envs import N_ZONES
from envs.reward import LAMBDA_E, LAMBDA_T, REWARD_WEIGHTS
from envs.rules import comfort_band


@overload
def _efforts(
    temperature: torch.Tensor, action: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor]: ...
@overload
def _efforts(temperature: np.ndarray, action: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...
def _efforts(
    temperature: np.ndarray | torch.Tensor, action: np.ndarray | torch.Tensor
) -> tuple[np.ndarray, np.ndarray] | tuple[torch.Tensor, torch.Tensor]:
    """Heating ``(T_heat − T)⁺`` and cooling ``(T − T_cool)⁺`` efforts, ``(..., 5)`` each, for
    temperatures ``(..., 5)`` and actions ``(..., 10)``; tensors in, tensors out."""
    heat = action[..., :N_ZONES] - temperature
    cool = temperature - action[..., N_ZONES:]
    if isinstance(heat, torch.Tensor) and isinstance(cool, torch.Tensor):
        return heat.clamp_min(0.0), cool.clamp_min(0.0)
    return np.maximum(heat, 0.0), np.maximum(cool, 0.0)


def _base_terms(outdoor: np.ndarray) -> np.ndarray:
    """``(n, 3)``: 1 and the outdoor temperature below and above 18 °C, the action-free terms
    of both power models (two one-sided terms, so both coefficients stay non-negative)."""
    t_out = np.asarray(outdoor, float)
    return np.column_stack(
        [np.ones_like(t_out), np.maximum(18.0 - t_out, 0.0), np.maximum(t_out - 18.0, 0.0)]
    )


@dataclass(frozen=True)
class EffortPowerModel:
    """HVAC power from setpoint effort: ``P = c + c_T·T_out + Σ_z h_z (T_heat,z − T_z)⁺ +
    k_z (T_z − T_cool,z)⁺`` (W), with ``h, k ≥ 0``.

    Attributes:
        heating: ``(5,)`` W per K of heating effort.
        cooling: ``(5,)`` W per K of cooling effort.
        base: ``(3,)`` the constant and the two one-sided outdoor-temperature terms (they do
            not affect planning).
    """

    heating: np.ndarray
    cooling: np.ndarray
    base: np.ndarray

    @classmethod
    def fit(
        cls, temperature: np.ndarray, action: np.ndarray, outdoor: np.ndarray, power_w: np.ndarray
    ) -> EffortPowerModel:
        """Non-negative least squares on transitions.

        Args:
            temperature: ``(n, 5)`` zone temperatures at the step's start.
            action: ``(n, 10)`` applied setpoints.
            outdoor: ``(n,)`` outdoor dry bulb.
            power_w: ``(n,)`` HVAC electric power over the step.
        """
        from scipy.optimize import nnls

        coef, _ = nnls(cls.design(temperature, action, outdoor), np.asarray(power_w, float))
        return cls(
            heating=coef[:N_ZONES], cooling=coef[N_ZONES : 2 * N_ZONES], base=coef[2 * N_ZONES :]
        )

    @staticmethod
    def design(temperature: np.ndarray, action: np.ndarray, outdoor: np.ndarray) -> np.ndarray:
        """The model's regressors ``(n, 13)``: heating efforts ``(5)``, cooling efforts ``(5)``,
        1 and the outdoor temperature's two one-sided terms, for the arrays of :meth:`fit`."""
        heat, cool = _efforts(np.asarray(temperature, float), np.asarray(action, float))
        return np.column_stack([heat, cool, _base_terms(outdoor)])

    def power(self, temperature: np.ndarray, action: np.ndarray, outdoor: np.ndarray) -> np.ndarray:
        """Predicted HVAC power ``(n,)`` W, base terms included, for the arrays of :meth:`fit`."""
        coef = np.concatenate([self.heating, self.cooling, self.base])
        regressors = self.design(temperature, action, outdoor)
        if coef.shape[0] != regressors.shape[1]:
            raise ValueError(
                f"this model has {self.base.shape[0]} base terms; power() needs the 3 of a "
                "fitted model (constant, below and above 18 °C outdoors)"
            )
        return regressors @ coef

    def zone_power(
        self,
        temperature: torch.Tensor,
        next_temperature: torch.Tensor,
        action: torch.Tensor,
        outdoor: float,
        occupied: torch.Tensor,
    ) -> torch.Tensor:
        """The action-dependent power per zone, ``(K, 5)`` W, for the step's start temperature
        ``(K, 5)`` and action ``(K, 10)`` (the step's end temperature, outdoor temperature and
        occupied zones ``(5,)``, which :class:`DeadbandPowerModel` reads, are not used)."""
        heat, cool = _efforts(temperature, action)
        h = torch.as_tensor(self.heating, dtype=heat.dtype, device=heat.device)
        c = torch.as_tensor(self.cooling, dtype=heat.dtype, device=heat.device)
        return heat * h + cool * c

    def state_dict(self) -> dict[str, torch.Tensor]:
        return {
            "heating": torch.as_tensor(self.heating),
            "cooling": torch.as_tensor(self.cooling),
            "base": torch.as_tensor(self.base),
        }

    @classmethod
    def from_state_dict(cls, state: dict[str, torch.Tensor]) -> EffortPowerModel:
        return cls(*(state[k].numpy() for k in ("heating", "cooling", "base")))


AT_SETPOINT = 0.15
"""K: a zone whose step ends within this of its cooling setpoint or above it had its cooling on
(and within it of its heating setpoint or below it, its heating): the deadband controller
holds a zone there."""
DEADBAND_TERMS = (
    "heating_effort",
    "cooling_effort",
    "cooling_on_x_outdoor_above_setpoint",
    "cooling_on",
    "cooling_on_x_occupied",
    "heating_on_x_setpoint_above_outdoor",
    "heating_on",
)
"""The per-zone regressors of :class:`DeadbandPowerModel`, in the order of its ``zone`` rows."""


def _deadband_terms(temperature, next_temperature, action, outdoor, occupied):
    """The ``(..., 7, 5)`` regressors of :data:`DEADBAND_TERMS` (numpy or torch alike) for
    start and end temperatures ``(..., 5)``, actions ``(..., 10)``, the outdoor temperature
    (``(...)`` or a scalar) and occupied zones (``(..., 5)`` or ``(5,)``, 0/1)."""
    torch_in = isinstance(temperature, torch.Tensor)
    stack = torch.stack if torch_in else np.stack
    relu = (lambda v: v.clamp_min(0.0)) if torch_in else (lambda v: np.maximum(v, 0.0))
    heating, cooling = action[..., :N_ZONES], action[..., N_ZONES:]
    heat, cool = _efforts(temperature, action)
    out = outdoor[..., None] if not np.isscalar(outdoor) and np.ndim(outdoor) else outdoor
    cooling_on = next_temperature >= cooling - AT_SETPOINT
    heating_on = next_temperature <= heating + AT_SETPOINT
    cooling_on = cooling_on.to(heat.dtype) if torch_in else cooling_on.astype(float)
    heating_on = heating_on.to(heat.dtype) if torch_in else heating_on.astype(float)
    return stack(
        [
            heat,
            cool,
            cooling_on * relu(out - cooling),
            cooling_on,
            cooling_on * occupied,
            heating_on * relu(heating - out),
            heating_on,
        ],
        -2,
    )


@dataclass(frozen=True)
class DeadbandPowerModel:
    """HVAC power from what each zone's deadband controller does over the step:
    ``P = c + c_T·T_out + Σ_z Σ_j θ_jz φ_jz`` (W, ``θ ≥ 0``), φ the terms of
    :data:`DEADBAND_TERMS`: the heating and cooling efforts of :class:`EffortPowerModel`, and
    where the zone ends the step at its cooling setpoint (:data:`AT_SETPOINT`) the load of holding
    it there — the outdoor temperature above the setpoint, a constant and the zone's occupancy —
    and likewise at its heating setpoint (the setpoint above the outdoor temperature, a
    constant).

    Why: the effort model sees no holding power. A zone held at its cooling setpoint through a
    summer afternoon draws cooling power at no effort, so on a schedule's history (which holds
    zones at their setpoints) cooling effort is rare and the fit prices it far too low, and
    heating too high; July plans then cool cheaply and heat dearly. Here holding costs the load
    it meets, which grows as the setpoint is pulled away from the outdoor temperature, and
    letting a zone float inside its deadband costs nothing. The step's end temperature is the
    model's prediction in planning, so the price follows the plan. Fitted, like the effort
    model, by non-negative least squares on the history's metered power; measured by ``python -m
    leaderboard.power_fit``. On the tuning weeks it explains the episodes' power far better
    than the effort model (R² 0.58-0.88 against -0.32-0.62) and plans worse (tuning round 9,
    ``leaderboard/suites/power_model.yaml``: 2.1 against 1.8 % occupied violations), so it is
    not the default.

    Attributes:
        zone: ``(7, 5)`` W per unit of each term and zone.
        base: ``(3,)`` the constant and the two one-sided outdoor-temperature terms.
    """

    zone: np.ndarray
    base: np.ndarray

    @classmethod
    def fit(
        cls,
        temperature: np.ndarray,
        next_temperature: np.ndarray,
        action: np.ndarray,
        outdoor: np.ndarray,
        occupied: np.ndarray,
        power_w: np.ndarray,
    ) -> DeadbandPowerModel:
        """Non-negative least squares on transitions: start and end temperatures ``(n, 5)``,
        applied setpoints ``(n, 10)``, outdoor dry bulb ``(n,)``, occupied zones ``(n, 5)``
        (0/1) and HVAC electric power ``(n,)`` W."""
        from scipy.optimize import nnls

        design = cls.design(temperature, next_temperature, action, outdoor, occupied)
        coef, _ = nnls(design, np.asarray(power_w, float))
        terms = len(DEADBAND_TERMS) * N_ZONES
        return cls(zone=coef[:terms].reshape(len(DEADBAND_TERMS), N_ZONES), base=coef[terms:])

    @staticmethod
    def design(
        temperature: np.ndarray,
        next_temperature: np.ndarray,
        action: np.ndarray,
        outdoor: np.ndarray,
        occupied: np.ndarray,
    ) -> np.ndarray:
        """The regressors ``(n, 7·5 + 3)``: the terms term-major, then 1 and the outdoor
        temperature's two one-sided terms."""
        t_out = np.asarray(outdoor, float)
        terms = _deadband_terms(
            np.asarray(temperature, float),
            np.asarray(next_temperature, float),
            np.asarray(action, float),
            t_out,
            np.asarray(occupied, float),
        )
        return np.column_stack([terms.reshape(len(t_out), -1), _base_terms(t_out)])

    def power(
        self,
        temperature: np.ndarray,
        next_temperature: np.ndarray,
        action: np.ndarray,
        outdoor: np.ndarray,
        occupied: np.ndarray,
    ) -> np.ndarray:
        """Predicted HVAC power ``(n,)`` W, base terms included."""
        coef = np.concatenate([self.zone.ravel(), self.base])
        return self.design(temperature, next_temperature, action, outdoor, occupied) @ coef

    def zone_power(
        self,
        temperature: torch.Tensor,
        next_temperature: torch.Tensor,
        action: torch.Tensor,
        outdoor: float,
        occupied: torch.Tensor,
    ) -> torch.Tensor:
        """The action-dependent power per zone, ``(K, 5)`` W, for start and end temperatures
        ``(K, 5)``, actions ``(K, 10)``, the step's outdoor temperature and occupied zones
        ``(5,)``."""
        terms = _deadband_terms(temperature, next_temperature, action, float(outdoor), occupied)
        theta = torch.as_tensor(self.zone, dtype=terms.dtype, device=terms.device)
        return (terms * theta).sum(-2)

    def state_dict(self) -> dict[str, torch.Tensor]:
        return {"zone": torch.as_tensor(self.zone), "base": torch.as_tensor(self.base)}

    @classmethod
    def from_state_dict(cls, state: dict[str, torch.Tensor]) -> DeadbandPowerModel:
        return cls(state["zone"].numpy(), state["base"].numpy())


PowerModel = EffortPowerModel | DeadbandPowerModel
POWER_MODELS = ("effort", "deadband")
"""The planning reward's power models (the planning agents' ``power_model``)."""


def dataset_transitions(data: Any) -> tuple[np.ndarray, ...]:
    """A :class:`agents.data.Dataset`'s ``(temperature (n, 5), next_temperature (n, 5),
    action (n, 10), outdoor (n,), occupied (n, 5), power_w (n,))``, what the power models fit
    on (:func:`fit_transitions`)."""
    from envs import observation_layout

    layout = observation_layout(data.forecast_steps)
    return (
        layout.get(data.observations, "zone_temperature"),
        data.next_zone_temperature,
        data.actions,
        layout.get(data.observations, "outdoor_temperature"),
        layout.get(data.observations, "occupancy") > 0,
        data.power_w,
    )


def fit_transitions(kind: str, *transitions: np.ndarray) -> PowerModel:
    """The ``kind`` power model (:data:`POWER_MODELS`) fitted on the six arrays of
    :func:`dataset_transitions` (the effort model reads four of them)."""
    if kind not in POWER_MODELS:
        raise ValueError(f"power_model must be one of {POWER_MODELS}, got {kind!r}")
    temperature, following, action, outdoor, occupied, power_w = transitions
    if kind == "effort":
        return EffortPowerModel.fit(temperature, action, outdoor, power_w)
    return DeadbandPowerModel.fit(temperature, following, action, outdoor, occupied, power_w)


def predict_power(model: PowerModel, *transitions: np.ndarray) -> np.ndarray:
    """``model``'s HVAC power ``(n,)`` W, base terms included, on the first five arrays of
    :func:`dataset_transitions` (a sixth, the metered power, is ignored)."""
    temperature, following, action, outdoor, occupied = transitions[:5]
    if isinstance(model, EffortPowerModel):
        return model.power(temperature, action, outdoor)
    return model.power(temperature, following, action, outdoor, occupied)


def fit_power_model(kind: str, data: Any) -> PowerModel:
    """The ``kind`` power model (:data:`POWER_MODELS`) fitted on a :class:`agents.data.Dataset`'s
    transitions and metered power."""
    if kind not in POWER_MODELS:  # before reading the data
        raise ValueError(f"power_model must be one of {POWER_MODELS}, got {kind!r}")
    return fit_transitions(kind, *dataset_transitions(data))


def power_model_state(model: PowerModel) -> dict[str, Any]:
    """A saveable state of either power model (:func:`power_model_from_state`)."""
    kind = "deadband" if isinstance(model, DeadbandPowerModel) else "effort"
    return {"kind": kind, **model.state_dict()}


def power_model_from_state(state: dict[str, Any]) -> PowerModel:
    """The power model of :func:`power_model_state` (a state without ``kind``, saved before
    there were two, is an effort model's)."""
    if state.get("kind", "effort") == "deadband":
        return DeadbandPowerModel.from_state_dict(state)
    return EffortPowerModel.from_state_dict(state)


def check_margin_sigmas(kappa: float) -> None:
    """Raise ``ValueError`` unless 0 ≤ ``kappa`` ≤ 5 (σ of the band's tightening)."""
    if not 0.0 <= kappa <= 5.0:
        raise ValueError(f"margin_sigmas must be in [0, 5] (predicted σ), got {kappa}")


def check_comfort_margin(margin: float) -> None:
    """Raise ``ValueError`` unless 0 ≤ ``margin`` < 1 °C (the bands are 3 °C wide)."""
    if not 0.0 <= margin < 1.0:
        raise ValueError(
            f"comfort_margin must be in [0, 1) °C (the bands are 3 °C wide), got {margin}"
        )


@dataclass(frozen=True)
class PlanningReward:
    """Builds the per-decision reward function of the planner.

    Attributes:
        power: the power model.
        mode: the env's reward mode (``"clue"`` or ``"sinergym"``), fixing the weights.
        margin: °C by which the comfort band is narrowed on each side for planning.
        hemisphere: the comfort band's seasons, the env's (:func:`envs.rules.comfort_band`).
        margin_sigmas: κ, the band narrowed further by κ times the predicted σ.
    """

    power: PowerModel
    mode: str = "clue"
    margin: float = 0.0
    hemisphere: str = "north"
    margin_sigmas: float = 0.0

    def __post_init__(self) -> None:
        check_comfort_margin(self.margin)
        check_margin_sigmas(self.margin_sigmas)

    def band(self, month: int) -> tuple[float, float]:
        """The planning band of ``month``: the comfort band narrowed by the margin, °C."""
        low, high = (float(v) for v in comfort_band(month, self.hemisphere))
        return low + self.margin, high - self.margin

    @staticmethod
    def occupied_steps(occupants: np.ndarray) -> np.ndarray:
        """``(H,)`` bool: the steps of an ``(H, 5)`` occupant forecast the reward weighs as
        occupied (any zone has occupants, as the env's reward)."""
        return np.asarray(occupants).sum(axis=-1) > 0

    def for_decision(
        self,
        month: int,
        occupants: np.ndarray,
        device: torch.device,
        outdoor: np.ndarray | None = None,
    ):
        """The reward function over a horizon.

        Args:
            month: the decision's month (fixes the comfort band over the horizon).
            occupants: ``(H, 5)`` forecast occupants of each step.
            device: torch device of the rollout.
            outdoor: ``(H,)`` forecast outdoor temperature of each step (the
                :class:`DeadbandPowerModel` reads it; None: 18 °C, where its terms vanish).

        Returns:
            ``reward(step, state, next_state, action, sigma) -> (K, 5)``.
        """
        low, high = self.band(month)
        kappa = self.margin_sigmas
        w_occ, w_free = REWARD_WEIGHTS[self.mode]
        occupied = self.occupied_steps(occupants)
        w = torch.as_tensor(np.where(occupied, w_occ, w_free), dtype=torch.float32, device=device)
        zones_occupied = torch.as_tensor(
            np.asarray(occupants) > 0, dtype=torch.float32, device=device
        )
        outdoor_steps = np.full(len(occupied), 18.0) if outdoor is None else np.asarray(outdoor)

        def reward(
            step: int,
            state: torch.Tensor,
            next_state: torch.Tensor,
            action: torch.Tensor,
            sigma: torch.Tensor,
        ) -> torch.Tensor:
            if kappa:  # the chance constraint: κσ more on each side
                below = (low + kappa * sigma - next_state).clamp_min(0.0)
                above = (next_state - high + kappa * sigma).clamp_min(0.0)
                violation = below + above
            else:
                violation = (low - next_state).clamp_min(0.0) + (next_state - high).clamp_min(0.0)
            energy = self.power.zone_power(
                state, next_state, action, float(outdoor_steps[step]), zones_occupied[step]
            )
            return -w[step] * LAMBDA_E * energy - (1.0 - w[step]) * LAMBDA_T * violation / N_ZONES

        return reward
