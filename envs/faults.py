"""Sensor faults: what a controller sees when a zone's thermostat sensor misbehaves.

A :class:`SensorFault` describes one fault of one zone's temperature sensor over a window of
an episode; :class:`SensorFaults` is a Gymnasium wrapper that applies a list of them to the
observation. Only the observation changes: the simulated building, the reward, the termination
and every physical term in ``info`` are those of the wrapped env, step for step (with the same
seed and the same actions, the true trajectory is the one without faults). The clean
observation is kept in ``info["true_observation"]`` so that tests and analyses can compare
what was read with what was there.

Fault kinds (``magnitude`` in the unit given; ``k`` counts the steps since the fault's start):

=========  ===========================================================  ===================
kind       reading while active                                         magnitude
=========  ===========================================================  ===================
stuck      the reading at the fault's start, held                       none (0)
drift      reading + magnitude · k · STEP_HOURS (0 at the start)        °C per hour
bias       reading + magnitude                                          °C
noise      reading + N(0, magnitude²), seeded by ``reset(seed=...)``    std, °C (> 0)
dropout    NaN                                                          none (0)
=========  ===========================================================  ===================

Windows count steps of the episode: the observation ``reset`` returns is step 0 and the one
the n-th ``step`` returns is step n; a fault is active from ``start`` for ``duration`` steps
(None: to the end of the episode). Faults apply in list order, each to the reading the
previous ones left (a stuck fault holds what it was given at its start), and the readings are
then clipped to the observation space, so drift, bias and noise never leave it. A dropout's
NaN is the exception: it is outside every box, and it is what a dropped sensor gives.

The description is per observation element on purpose: the faults issue (occupancy, forecast,
actuator and weather-station faults) extends :data:`FAULT_KINDS` and the element a fault
reads from the observation layout (:func:`envs.observation_layout`) without a new wrapper.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np

from envs.layout import N_ZONES
from envs.rules import STEP_HOURS
from envs.unwrap import unwrap_five_zone

__all__ = ["FAULT_KINDS", "SensorFault", "SensorFaults"]

#: The sensor fault kinds, and whether each takes a magnitude.
FAULT_KINDS: dict[str, bool] = {
    "stuck": False,
    "drift": True,
    "bias": True,
    "noise": True,
    "dropout": False,
}


def _is_int(value: Any) -> bool:
    return isinstance(value, int | np.integer) and not isinstance(value, bool)


@dataclass(frozen=True)
class SensorFault:
    """One fault of one zone's temperature sensor.

    Attributes:
        kind: one of :data:`FAULT_KINDS`.
        zone: the zone, 1..5 (``zone_temperature_<zone>`` of the observation).
        start: the first faulty step of the episode (0: the observation ``reset`` returns).
        duration: how many steps it lasts; None: to the end of the episode.
        magnitude: drift °C per hour, bias °C, noise std °C; 0 for stuck and dropout.
    """

    kind: str
    zone: int
    start: int = 0
    duration: int | None = None
    magnitude: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in FAULT_KINDS:
            raise ValueError(
                f"SensorFault kind must be one of {tuple(FAULT_KINDS)}, got {self.kind!r}"
            )
        if not _is_int(self.zone) or not 1 <= self.zone <= N_ZONES:
            raise ValueError(f"SensorFault zone must be an integer 1..{N_ZONES}, got {self.zone!r}")
        if not _is_int(self.start) or self.start < 0:
            raise ValueError(
                f"SensorFault start must be an integer step >= 0 (0: reset's observation), "
                f"got {self.start!r}"
            )
        if self.duration is not None and (not _is_int(self.duration) or self.duration < 1):
            raise ValueError(
                f"SensorFault duration must be an integer >= 1 step or None (to the end), "
                f"got {self.duration!r}"
            )
        m = self.magnitude
        if (
            isinstance(m, bool)
            or not isinstance(m, int | float | np.number)
            or not math.isfinite(m)
        ):
            raise ValueError(f"SensorFault magnitude must be a finite number, got {m!r}")
        if not FAULT_KINDS[self.kind] and m != 0:
            raise ValueError(f"a {self.kind} fault takes no magnitude (leave it 0), got {m!r}")
        if self.kind == "noise" and m <= 0:
            raise ValueError(
                f"a noise fault's magnitude is its std in °C and must be > 0, got {m!r}"
            )

    @property
    def element(self) -> str:
        """The observation element it corrupts."""
        return f"zone_temperature_{self.zone}"

    def active(self, step: int) -> bool:
        """Whether the fault corrupts the observation of ``step``."""
        return step >= self.start and (self.duration is None or step < self.start + self.duration)

    def corrupt(self, reading: float, step: int, held: float, rng: np.random.Generator) -> float:
        """The faulty reading of an active step.

        Args:
            reading: the value the fault is applied to.
            step: the episode step (``active(step)`` is True).
            held: the value it had at ``start`` (what a stuck sensor shows).
            rng: the wrapper's noise generator.
        """
        if self.kind == "stuck":
            return held
        if self.kind == "drift":
            return reading + self.magnitude * (step - self.start) * STEP_HOURS
        if self.kind == "bias":
            return reading + self.magnitude
        if self.kind == "noise":
            return reading + self.magnitude * float(rng.standard_normal())
        return math.nan  # dropout


class SensorFaults(gym.Wrapper):
    """A five-zone env whose zone temperature sensors fail as ``faults`` describe.

    See the module docstring. ``info["true_observation"]`` holds the clean observation (from
    the innermost :class:`SensorFaults` when they are stacked) and ``info["active_faults"]``
    the indices into ``faults`` active at that observation.

    Args:
        env: a :class:`envs.FiveZoneEnv`, possibly wrapped.
        faults: the faults, applied in order.

    Raises:
        TypeError: ``faults`` holds something other than :class:`SensorFault`.
    """

    def __init__(self, env: gym.Env, faults: Sequence[SensorFault]) -> None:
        super().__init__(env)
        if isinstance(faults, SensorFault):
            faults = [faults]
        faults = tuple(faults)
        for f in faults:
            if not isinstance(f, SensorFault):
                raise TypeError(
                    f"faults must be SensorFault descriptions, got {type(f).__name__}; "
                    f"write SensorFault('stuck', zone=2, start=40)"
                )
        self.faults = faults
        layout = unwrap_five_zone(env).layout
        self._index = np.array([layout.index(f.element) for f in faults], dtype=int)
        zones = layout.groups["zone_temperature"]
        self._zones = zones
        self._low, self._high = layout.low[zones], layout.high[zones]
        self._salt = zlib.crc32(repr(faults).encode())
        self._rng: np.random.Generator | None = None
        self._held = np.full(len(faults), np.nan)
        self._step = 0

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = self.env.reset(seed=seed, options=options)
        if seed is not None:  # the noise stream: the seed and the fault list, not the env's
            self._rng = np.random.default_rng(np.random.SeedSequence([int(seed), self._salt]))
        elif self._rng is None:  # never seeded: fresh entropy, as Gymnasium's np_random
            self._rng = np.random.default_rng()
        self._held[:] = np.nan
        self._step = 0
        return self._observe(obs, info)

    def step(self, action: Any) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._step += 1
        obs, info = self._observe(obs, info)
        return obs, reward, terminated, truncated, info

    def _observe(self, obs: np.ndarray, info: dict[str, Any]) -> tuple[np.ndarray, dict[str, Any]]:
        assert self._rng is not None  # reset() makes it
        info = dict(info)
        info.setdefault("true_observation", np.array(obs, copy=True))
        out = np.array(obs, copy=True)
        active = []
        for i, (fault, j) in enumerate(zip(self.faults, self._index, strict=True)):
            if not fault.active(self._step):
                continue
            if self._step == fault.start:
                self._held[i] = out[j]
            out[j] = fault.corrupt(float(out[j]), self._step, float(self._held[i]), self._rng)
            active.append(i)
        out[self._zones] = np.clip(out[self._zones], self._low, self._high)
        info["active_faults"] = tuple(active)
        return out, info
