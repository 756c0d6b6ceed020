"""The observation normalisation of a trained agent, as plain arrays (no pickled VecEnv).

SB3's ``VecNormalize`` keeps running statistics of the observations and scales them as
``clip((obs - mean) / sqrt(var + epsilon), -clip_obs, clip_obs)``. :class:`ObsNormalizer` holds
the same numbers, applies the same formula in the same precision (so actions match the
``VecNormalize`` path bit for bit) and is stored as ``.npz`` arrays beside the model.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from typing import Any, Self

import numpy as np

__all__ = ["ObsNormalizer"]


@dataclass(frozen=True, eq=False)
class ObsNormalizer:
    """Frozen observation statistics.

    Attributes:
        mean: ``(obs_dim,)`` float64 running mean.
        var: ``(obs_dim,)`` float64 running variance.
        count: number of observations the statistics came from.
        clip_obs: normalised values are clipped to ``[-clip_obs, clip_obs]``.
        epsilon: added to ``var`` before the square root.
    """

    mean: np.ndarray
    var: np.ndarray
    count: float
    clip_obs: float = 10.0
    epsilon: float = 1e-8

    def __post_init__(self) -> None:
        if self.mean.ndim != 1 or self.mean.shape != self.var.shape:
            raise ValueError(
                f"mean and var must be (obs_dim,) of one shape, got "
                f"{self.mean.shape} and {self.var.shape}"
            )
        # statistics a training run cannot produce would act wrongly without a word (a NaN
        # mean maps every reading to the running mean; a negative variance to NaN)
        bad = [
            name
            for name, ok in (
                ("mean", np.isfinite(self.mean).all()),
                ("var", np.isfinite(self.var).all() and (self.var >= 0).all()),
                ("count", np.isfinite(self.count) and self.count > 0),
                ("clip_obs", np.isfinite(self.clip_obs) and self.clip_obs > 0),
                ("epsilon", np.isfinite(self.epsilon) and self.epsilon > 0),
            )
            if not ok
        ]
        if bad:
            raise ValueError(
                f"observation statistics {', '.join(bad)} not as a training run writes them "
                "(finite; var >= 0; count, clip_obs, epsilon > 0): the file is damaged or "
                "edited, export it again from its run"
            )

    @property
    def obs_dim(self) -> int:
        """The observation size the statistics describe."""
        return int(self.mean.shape[0])

    @classmethod
    def from_vec_normalize(cls, vec_normalize: Any) -> Self:
        """A frozen copy of a ``VecNormalize``'s observation statistics."""
        rms = vec_normalize.obs_rms
        return cls(
            np.array(rms.mean, dtype=np.float64),
            np.array(rms.var, dtype=np.float64),
            float(rms.count),
            float(vec_normalize.clip_obs),
            float(vec_normalize.epsilon),
        )

    def apply_to(self, vec_normalize: Any) -> None:
        """Copy these statistics into a ``VecNormalize`` (e.g. an evaluation env's)."""
        vec_normalize.obs_rms.mean = self.mean.copy()
        vec_normalize.obs_rms.var = self.var.copy()
        vec_normalize.obs_rms.count = self.count
        vec_normalize.clip_obs, vec_normalize.epsilon = self.clip_obs, self.epsilon

    def normalize(self, observation: np.ndarray) -> np.ndarray:
        """Scaled observations; NaN entries become 0 (the running mean), ±inf ±clip_obs.

        Args:
            observation: ``(obs_dim,)`` or ``(n, obs_dim)``.

        Returns:
            The same shape, float32 in ``[-clip_obs, clip_obs]`` (``VecNormalize.normalize_obs``
            computes in float64 and casts to float32 the same way).
        """
        scaled = np.clip(
            (observation - self.mean) / np.sqrt(self.var + self.epsilon),
            -self.clip_obs,
            self.clip_obs,
        ).astype(np.float32)
        return np.nan_to_num(scaled, nan=0.0)

    def to_bytes(self) -> bytes:
        """The statistics as ``.npz`` bytes (read back by :meth:`from_bytes`)."""
        buffer = io.BytesIO()
        np.savez(
            buffer,
            mean=self.mean,
            var=self.var,
            count=self.count,
            clip_obs=self.clip_obs,
            epsilon=self.epsilon,
        )
        return buffer.getvalue()

    @classmethod
    def from_bytes(cls, data: bytes) -> Self:
        """Statistics written by :meth:`to_bytes` (no pickles are read)."""
        with np.load(io.BytesIO(data), allow_pickle=False) as npz:
            return cls(
                npz["mean"].astype(np.float64),
                npz["var"].astype(np.float64),
                float(npz["count"]),
                float(npz["clip_obs"]),
                float(npz["epsilon"]),
            )
