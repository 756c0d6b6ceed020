"""The deep ensemble dynamics model of DE-MBRL (MB²C, Ding et al. 2020; paper baselines).

M = 5 multilayer perceptrons with CLUE's GP inputs and target (:mod:`agents.features`:
the eight per-zone variables of Table 1 → the zone's temperature change over the step),
standardised per zone by the same :class:`~agents.features.Standardizer`. Two layouts:

* **joint** (default): one network per member over all zones, the zone as a one-hot input
  (8 + 5 inputs), trained on the five zones' rows together;
* **per zone**: each (member, zone) pair its own network, exactly what each zone's GP sees.

Measured (one-step MAE over Jan 1–7 after 21 days of history, 64×64, 150 epochs, seed 0):
Pittsburgh 0.166 °C joint vs 0.257 °C per zone, Tucson 0.159 vs 0.255: sharing what the zones
have in common (weather, setpoint response) is worth more than the per-zone freedom at this
data size. Both are evaluated as one batched matrix product (weights ``(M, G, in, out)``).

Members differ by random initialisation and by their bootstrap resample of the transitions
(Lakshminarayanan et al. 2017). Each is trained on the mean squared error with Adam (lr 1e-3,
weight decay 1e-5, 150 epochs: the paper's settings). The predictive mean is the ensemble mean
and the uncertainty the ensemble variance (paper, baselines section)::

    σ*²(x) = (1/M) Σ_m μ_m(x)² − μ*(x)²,   μ*(x) = (1/M) Σ_m μ_m(x).

:class:`EnsembleDynamics` is the planner's view (the ``DynamicsModel`` protocol).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch
from torch import nn

from agents.features import N_FEATURES, Standardizer, zone_inputs
from envs import N_ZONES

__all__ = ["DeepEnsemble", "EnsembleDynamics", "TrainingConfig", "network_inputs"]


@dataclass(frozen=True)
class TrainingConfig:
    """How the ensemble is trained (the paper's settings by default)."""

    epochs: int = 150
    """Passes over each member's bootstrap sample."""
    learning_rate: float = 1e-3
    """Adam learning rate."""
    weight_decay: float = 1e-5
    """Adam (L2) weight decay."""
    batch_size: int = 256
    """Transitions per Adam step (each member draws its own batch)."""
    bootstrap: bool = True
    """Resample the transitions with replacement per member (False: every member sees all)."""

    def __post_init__(self) -> None:
        if self.epochs < 1 or self.batch_size < 1:
            raise ValueError(
                f"epochs and batch_size must be >= 1, got {self.epochs}, {self.batch_size}"
            )
        if self.learning_rate <= 0 or self.weight_decay < 0:
            raise ValueError("learning_rate must be > 0 and weight_decay >= 0")


def network_inputs(x: torch.Tensor, joint: bool) -> torch.Tensor:
    """Standardised per-zone inputs ``(5, n, 8)`` in the ensemble's layout: unchanged per zone,
    ``(1, 5n, 13)`` (zone-major rows, one-hot zone appended) joint."""
    if not joint:
        return x
    zones, n, _ = x.shape
    onehot = torch.eye(zones, dtype=x.dtype, device=x.device).repeat_interleave(n, 0)
    return torch.cat([x.reshape(zones * n, -1), onehot], 1).unsqueeze(0)


class DeepEnsemble(nn.Module):
    """M independent MLPs per zone on standardised inputs ``(5, n, d)`` → targets ``(5, n)``.

    Args:
        members: M.
        hidden: widths of the hidden layers (ReLU between them).
        zones: networks per member (one per zone).
        inputs: input dimension d.
        seed: seeds the initialisation (PyTorch's ``nn.Linear`` uniform rule).
    """

    def __init__(
        self,
        members: int = 5,
        hidden: tuple[int, ...] = (64, 64),
        zones: int = N_ZONES,
        inputs: int = N_FEATURES,
        seed: int = 0,
    ) -> None:
        super().__init__()
        if members < 1 or not hidden or min(hidden) < 1:
            raise ValueError(f"need members >= 1 and hidden widths >= 1, got {members}, {hidden}")
        self.members, self.zones, self.hidden = int(members), int(zones), tuple(hidden)
        gen = torch.Generator().manual_seed(int(seed))
        widths = (inputs, *hidden, 1)
        self.weights, self.biases = nn.ParameterList(), nn.ParameterList()
        for fan_in, fan_out in zip(widths[:-1], widths[1:], strict=True):
            bound = 1.0 / math.sqrt(fan_in)
            w = (torch.rand(members, zones, fan_in, fan_out, generator=gen) * 2 - 1) * bound
            b = (torch.rand(members, zones, 1, fan_out, generator=gen) * 2 - 1) * bound
            self.weights.append(nn.Parameter(w))
            self.biases.append(nn.Parameter(b))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Member predictions.

        Args:
            x: ``(5, n, d)`` (every member sees the same inputs) or ``(M, 5, n, d)``.

        Returns:
            ``(M, 5, n)`` standardised targets.
        """
        h = x.expand(self.members, *x.shape) if x.dim() == 3 else x
        batch = self.members * self.zones
        h = h.reshape(batch, *h.shape[-2:])
        weights = [w.reshape(batch, *w.shape[-2:]) for w in self.weights]
        biases = [b.reshape(batch, 1, -1) for b in self.biases]
        # The planner calls this 20 times per decision on 5,000 rows. Measured here: baddbmm's
        # broadcast copy of the bias into its output cost as much as the product; fresh
        # multi-MB outputs each step cost page faults as large again (so the hidden layers
        # reuse buffers when no gradient is needed); a one-column bmm runs 4x slower than wᵀhᵀ.
        for i, (w, b) in enumerate(zip(weights[:-1], biases[:-1], strict=True)):
            if torch.is_grad_enabled():
                h = torch.bmm(h, w).add(b).relu()
            else:
                out = self._buffer(i, (batch, h.shape[1], w.shape[-1]), h)
                h = torch.bmm(h, w, out=out).add_(b).relu_()
        out = torch.bmm(weights[-1].transpose(1, 2), h.transpose(1, 2)) + biases[-1]
        return out.reshape(self.members, self.zones, -1)

    def _buffer(self, layer: int, shape: tuple[int, ...], like: torch.Tensor) -> torch.Tensor:
        """The reusable planning output of ``layer`` (made anew when the shape changes)."""
        buffers = self.__dict__.setdefault("_buffers_out", {})
        buf = buffers.get(layer)
        if (
            buf is None
            or buf.shape != shape
            or buf.dtype != like.dtype
            or buf.device != like.device
        ):
            buf = buffers[layer] = torch.empty(shape, dtype=like.dtype, device=like.device)
        return buf

    def fit(
        self,
        x: torch.Tensor,
        y: torch.Tensor,
        config: TrainingConfig = TrainingConfig(),
        seed: int = 0,
        progress: bool = False,
    ) -> list[float]:
        """Train every member on its bootstrap sample (standardised data).

        Args:
            x: ``(5, n, d)`` standardised inputs.
            y: ``(5, n)`` standardised targets.
            config: the training settings.
            seed: seeds the bootstraps and the batches.
            progress: show a tqdm bar over epochs.

        Returns:
            The mean training loss of every epoch.
        """
        from tqdm.auto import tqdm

        n = x.shape[1]
        gen = torch.Generator().manual_seed(int(seed))
        m = self.members
        rows = (
            torch.randint(n, (m, n), generator=gen)
            if config.bootstrap
            else torch.arange(n).expand(m, n)
        )
        opt = torch.optim.Adam(
            self.parameters(), lr=config.learning_rate, weight_decay=config.weight_decay
        )
        x, y = x.to(self.weights[0]), y.to(self.weights[0])
        history = []
        bar = tqdm(
            range(config.epochs), desc="ensemble training", unit="epoch", disable=not progress
        )
        for _ in bar:
            order = torch.argsort(torch.rand(m, n, generator=gen), dim=1)
            epoch = rows.gather(1, order)  # (M, n) each member's shuffled bootstrap
            total = 0.0
            for start in range(0, n, config.batch_size):
                idx = epoch[:, start : start + config.batch_size]  # (M, B)
                xb = x[:, idx].movedim(1, 0)  # (M, 5, B, d)
                yb = y[:, idx].movedim(1, 0)  # (M, 5, B)
                loss = (self(xb) - yb).square().mean()
                opt.zero_grad()
                loss.backward()
                opt.step()
                total += float(loss.detach()) * idx.shape[1]
            history.append(total / n)
            bar.set_postfix(loss=f"{history[-1]:.4f}")
        return history


class EnsembleDynamics:
    """The ensemble as a planning model: next zone temperatures and the ensemble variance.

    Args:
        ensemble: the trained networks (1 group if ``joint``, else one per zone).
        standardizer: the statistics the ensemble was trained in.
        device: where planning runs.
    """

    def __init__(
        self, ensemble: DeepEnsemble, standardizer: Standardizer, device: torch.device | str = "cpu"
    ) -> None:
        self.joint = ensemble.zones == 1
        self.device = torch.device(device)
        self.ensemble = ensemble.to(self.device).eval()
        self.standardizer = standardizer.to(self.device, torch.float32)

    @torch.no_grad()
    def predict_change(self, x_raw: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Mean and ensemble variance of the temperature change, °C and °C².

        Args:
            x_raw: ``(5, n, 8)`` raw inputs (:func:`agents.features.transitions`).

        Returns:
            ``mean (5, n)`` and ``variance (5, n)``.
        """
        s = self.standardizer
        x = network_inputs(s.inputs(x_raw.to(self.device, torch.float32)), self.joint)
        members = self.ensemble(x).reshape(self.ensemble.members, N_ZONES, -1)  # (M, 5, n)
        members = members * s.y_std[:, None] + s.y_mean[:, None]
        mean = members.mean(0)
        # (1/M) Σ μ_m² − μ*², computed on deviations from the first member (the shifted
        # formula: stable, and exactly 0 when the members agree); Tensor.var over the member
        # dimension runs 25x slower on these shapes.
        d = members - members[:1]
        return mean, (d.square().mean(0) - d.mean(0).square()).clamp_min(0.0)

    def predict(
        self, state: torch.Tensor, action: torch.Tensor, disturbance: torch.Tensor, step: int
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """``state (K, 5)`` °C, ``action (K, 10)`` °C, ``disturbance (9,)`` → next zone
        temperatures ``(K, 5)`` and their ensemble variance ``(K, 5)``."""
        x = zone_inputs(disturbance.to(state), state, action)  # (5, K, 8)
        mean, var = self.predict_change(x)
        return state + mean.T, var.T
