"""Oracle MPC — an UPPER BOUND, not a deployable controller.

The shared MPPI planner (:class:`agents.planning.agent.PlanningAgent`) with the env's own RC
model as the dynamics: exact, with zero variance, and with the true future weather, occupancy
and internal gains (the simulator steps its own episode arrays). It shows what the planner
achieves when the model is perfect, so the gap between it and CLUE / DE-MBRL is the cost of
model error alone.

**It is the only agent that reads the simulator**, and only through
``env.unwrapped.building_model()`` (a copy of :class:`envs.simulator.BuildingSimulator` at the
env's current state; the public "model of this building"). Consequences:

* the agent holds the env it was built for and plans from that env's *current* state: an
  observation is taken to be the env's current one (its calendar, forecast and zone
  temperatures feed the planning reward, the simulator's full 12-node state feeds the
  dynamics); every row of a batch is planned from the same snapshot;
* it cannot be saved (a file cannot hold the env), so it does not declare ``SupportsSave``.

The planning objective is the same as the other agents' (:class:`agents.planning.reward.
PlanningReward`, with a power model fitted on ``config.days`` of history like CLUE's), so the
dynamics model is the only difference from "CLUE w/o CB" and DE-MBRL.

**Cost.** :class:`envs.simulator.BuildingSimulator` steps one building per call, so the adapter
(:class:`SimulatorDynamics`) loops over the K copies: ~4 µs per call, ~85 ms per K = 1000,
H = 20 decision on one CPU thread (measured on a shared 2-core machine), so the oracle keeps
the paper's K = 1000.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Self

import numpy as np
import torch

from agents.planning.agent import PlanningAgent
from agents.planning.mppi import PlannerFields
from agents.planning.reward import PowerModel, fit_power_model
from envs import N_ZONES

__all__ = ["OracleConfig", "OracleMPC", "SimulatorDynamics"]


@dataclass(frozen=True)
class OracleConfig(PlannerFields):
    """The oracle MPC (an upper bound; the planner's settings are the paper's; the simulator
    loop costs ~85 ms per decision at K = 1000, H = 20)."""

    days: int = 7
    """Days of history for the planning reward's power model only (the dynamics are exact)."""
    uncertainty_weight: float = 0.0
    """λ: irrelevant, the exact model's variance is zero."""
    comfort_margin: float = 0.0
    """No margin: the model is exact, so the band's edge is safe to plan on."""
    perturb: bool = True
    """Collect the power model's history with operator overrides."""
    seed: int = 0
    """Seeds data collection and planning."""


class SimulatorDynamics:
    """K copies of the building simulator as a ``DynamicsModel`` (exact, zero variance).

    Each decision gets its own adapter around a snapshot. At ``step == 0`` it makes K copies
    of the snapshot, at every step it advances copy k with ``action[k]`` and returns the zone
    air temperatures at the step's end. The ``state`` argument is not read: the copies carry
    the full 12-node state (air, mass, plenum, roof), and the ``disturbance`` neither: the
    simulator steps its own episode arrays (the true future).

    Args:
        simulator: a :class:`envs.simulator.BuildingSimulator` at the decision's state.
    """

    def __init__(self, simulator: Any) -> None:
        self.simulator = simulator
        self._copies: list[Any] = []
        self._next_step = 0
        self._record = np.zeros(0)

    def predict(
        self, state: torch.Tensor, action: torch.Tensor, disturbance: torch.Tensor, step: int
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """``action (K, 10)`` °C at horizon step ``step`` → zone temperatures ``(K, 5)`` and
        zeros ``(K, 5)``; steps must come in order 0, 1, 2, ..."""
        k = action.shape[0]
        if step == 0:
            self._copies = [self.simulator.copy() for _ in range(k)]
            self._next_step = 0
            self._record = np.zeros_like(self.simulator.record)
        if step != self._next_step or len(self._copies) != k:
            raise RuntimeError(
                f"SimulatorDynamics steps in order from 0 with a fixed K; got "
                f"step {step} (expected {self._next_step}) and K {k}"
            )
        actions = np.ascontiguousarray(action.detach().cpu().numpy(), dtype=np.float32)
        out = np.empty((k, N_ZONES))
        rec = self._record
        for i, sim in enumerate(self._copies):
            sim.step(actions[i], rec)
            out[i] = sim.x[:N_ZONES]  # the documented state: zone air temperatures first
        self._next_step += 1
        mean = torch.as_tensor(out, dtype=state.dtype, device=state.device)
        return mean, torch.zeros_like(mean)


class _NoStandingModel:
    """The oracle's ``model``: it has none. :meth:`OracleMPC.decision_model` gives every
    decision a fresh :class:`SimulatorDynamics`, so planning never calls this one."""

    def predict(
        self, state: torch.Tensor, action: torch.Tensor, disturbance: torch.Tensor, step: int
    ) -> tuple[torch.Tensor, torch.Tensor]:
        raise RuntimeError(
            "OracleMPC has no standing dynamics model: plan with "
            "agent.decision_model(observation), a fresh snapshot of the env's simulator"
        )


class OracleMPC(PlanningAgent):
    """UPPER BOUND: MPPI with the env's exact simulator as the model; see the module docstring.

    Args:
        env: the env it acts in (read only through ``env.unwrapped.building_model()``).
        power: the planning reward's power model.
        config: the oracle's config.
    """

    def __init__(self, env: Any, power: PowerModel, config: OracleConfig = OracleConfig()) -> None:
        base = env.unwrapped
        if not callable(getattr(base, "building_model", None)):
            raise TypeError(
                f"the oracle needs a clue-gym FiveZoneEnv (building_model()), got "
                f"{type(base).__name__}"
            )
        self.env, self.config = env, config
        # The zero-variance model is never filtered; the planner's state stays on the CPU,
        # where the simulator runs.
        super().__init__(
            _NoStandingModel(),
            power,
            None,
            config.mppi,
            base.forecast_steps,
            getattr(base, "reward_mode", "clue"),
            bool(getattr(base, "shared_setpoints", False)),
            config.seed,
            "cpu",
            config.comfort_margin,
            config.fallback,
            config.band_sample,
            hemisphere=getattr(base, "hemisphere", "north"),
            margin_sigmas=config.margin_sigmas,
        )

    def decision_model(self, observation: np.ndarray) -> SimulatorDynamics:
        """A fresh snapshot of the env's simulator (the only place any agent reads it)."""
        return SimulatorDynamics(self.env.unwrapped.building_model())

    @classmethod
    def for_env(
        cls, env: Any, config: OracleConfig = OracleConfig(), progress: bool = False
    ) -> Self:
        """Fit the power model on ``config.days`` of history before ``env``'s period."""
        from agents.data import collect, env_period

        data = collect(
            env,
            days=config.days,
            before=env_period(env),
            seed=config.seed,
            perturb=config.perturb,
            progress=progress,
        )
        power = fit_power_model(config.power_model, data)
        return cls(env, power, config)

    def __repr__(self) -> str:
        return f"OracleMPC(upper bound, samples={self.config.samples})"
