"""Faults: what a controller sees and does when the building's sensors or actuators fail.

A :class:`SensorFault` describes one fault of one sensor over a window of an episode (a zone's
temperature or occupancy sensor, the weather station, the outdoor-temperature forecast);
:class:`SensorFaults` is a Gymnasium wrapper that applies a list of them to the observation.
An :class:`ActuatorFault` (a zone's thermostat that ignores new setpoints or clamps them) is
applied to the action by :class:`ActuatorFaults`; the building then runs with the action the
faulty actuator passed on. Both wrappers are seeded (``reset(seed=...)``) and compose.

Sensor faults Only the observation changes: the simulated building, the reward, the termination
and every physical term in ``info`` are those of the wrapped env, step for step (with the same
seed and the same actions, the true trajectory is the one without faults). The clean
observation is kept in ``info["true_observation"]`` so that tests and analyses can compare
what was read with what was there.

Sensors (:data:`FAULT_SENSORS`; ``zone`` only for the per-zone ones) and the elements they read:

==============================  ===========================================  =================
sensor                          observation elements                         unit
==============================  ===========================================  =================
zone_temperature (per zone)     ``zone_temperature_<zone>``                  °C
occupancy (per zone)            ``occupancy_<zone>``                         people
outdoor_temperature             ``outdoor_temperature``                      °C
weather (the station)           the four weather readings                    stuck/dropout only
forecast_outdoor_temperature    every ``forecast_outdoor_temperature_<k>``   °C
==============================  ===========================================  =================

Fault kinds (``magnitude`` in the sensor's unit; ``k`` counts the steps since the start):

=========  ===========================================================  ===================
kind       reading while active                                         magnitude
=========  ===========================================================  ===================
stuck      the reading at the fault's start, held                       none (0)
drift      reading + magnitude · k · STEP_HOURS (0 at the start)        unit per hour
bias       reading + magnitude                                          unit
noise      reading + N(0, magnitude²), seeded by ``reset(seed=...)``    std (> 0)
constant   magnitude (an occupancy sensor that reads 0 all day)         the value read
dropout    NaN                                                          none (0)
=========  ===========================================================  ===================

Windows count steps of the episode: the observation ``reset`` returns is step 0 and the one
the n-th ``step`` returns is step n; a fault is active from ``start`` for ``duration`` steps
(None: to the end of the episode). Faults apply in list order, each to the reading the
previous ones left (a stuck fault holds what it was given at its start), and the readings are
then clipped to the observation space, so drift, bias and noise never leave it. A dropout's
NaN is the exception: it is outside every box, and it is what a dropped sensor gives.

Actuator faults act on the action of the ``step`` calls ``start`` .. ``start + duration − 1``
(the first ``step`` after ``reset`` is 0), per zone, on per-zone actions only:

======  ==================================================================  ==============
kind    setpoints the zone's thermostat passes on                            parameters
======  ==================================================================  ==============
ignore  the ones applied at the fault's start, held (new commands ignored)   none
clamp   the commanded ones clipped into [low, high] °C                       low, high
======  ==================================================================  ==============

``info["commanded_action"]`` holds what the agent asked for; the env's own ``info`` (its
applied setpoints, energy, comfort) is the truth of the building that ran the faulty action.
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
from envs.rules import STEP_HOURS, STEPS_PER_DAY, STEPS_PER_HOUR
from envs.unwrap import unwrap_five_zone

__all__ = [
    "ACTUATOR_FAULT_KINDS",
    "FAULT_KINDS",
    "FAULT_SCENARIOS",
    "FAULT_SENSORS",
    "ActuatorFault",
    "ActuatorFaults",
    "SensorFault",
    "SensorFaults",
    "scenario_onset",
    "with_faults",
]

#: The sensor fault kinds, and whether each takes a magnitude.
FAULT_KINDS: dict[str, bool] = {
    "stuck": False,
    "drift": True,
    "bias": True,
    "noise": True,
    "constant": True,
    "dropout": False,
}

#: The sensors a :class:`SensorFault` can hit: whether each is per zone, its element names (a
#: zone's ``{zone}`` filled in; a forecast's prefix matches every lead), and the kinds it takes.
FAULT_SENSORS: dict[str, tuple[bool, tuple[str, ...], tuple[str, ...]]] = {
    "zone_temperature": (True, ("zone_temperature_{zone}",), tuple(FAULT_KINDS)),
    "occupancy": (True, ("occupancy_{zone}",), tuple(FAULT_KINDS)),
    "outdoor_temperature": (False, ("outdoor_temperature",), tuple(FAULT_KINDS)),
    "weather": (
        False,
        ("outdoor_temperature", "outdoor_humidity", "wind_speed", "solar_radiation"),
        ("stuck", "dropout"),
    ),
    "forecast_outdoor_temperature": (False, ("forecast_outdoor_temperature_",), tuple(FAULT_KINDS)),
}

#: The actuator fault kinds.
ACTUATOR_FAULT_KINDS = ("ignore", "clamp")


def _is_int(value: Any) -> bool:
    return isinstance(value, int | np.integer) and not isinstance(value, bool)


def _descriptions(faults: Any, kind: type, example: str) -> tuple[Any, ...]:
    """``faults`` (one description or a sequence) as a tuple of ``kind``, checked."""
    found = (faults,) if isinstance(faults, kind) else tuple(faults)
    for f in found:
        if not isinstance(f, kind):
            raise TypeError(
                f"faults must be {kind.__name__} descriptions, got {type(f).__name__}; "
                f"write {example}"
            )
    return found


def _check_window(what: str, start: Any, duration: Any) -> None:
    if not _is_int(start) or start < 0:
        raise ValueError(f"{what} start must be an integer step >= 0 (0: the first), got {start!r}")
    if duration is not None and (not _is_int(duration) or duration < 1):
        raise ValueError(
            f"{what} duration must be an integer >= 1 step or None (to the end), got {duration!r}"
        )


def _check_zone(what: str, zone: Any) -> None:
    if not _is_int(zone) or not 1 <= zone <= N_ZONES:
        raise ValueError(f"{what} zone must be an integer 1..{N_ZONES}, got {zone!r}")


@dataclass(frozen=True)
class SensorFault:
    """One fault of one sensor.

    Attributes:
        kind: one of :data:`FAULT_KINDS`.
        zone: the zone, 1..5, of a per-zone sensor; None for the building's (weather,
            forecast).
        start: the first faulty step of the episode (0: the observation ``reset`` returns).
        duration: how many steps it lasts; None: to the end of the episode.
        magnitude: in the sensor's unit: drift per hour, bias, noise std, the constant read;
            0 for stuck and dropout.
        sensor: one of :data:`FAULT_SENSORS` (default: the zone's temperature sensor).
    """

    kind: str
    zone: int | None = None
    start: int = 0
    duration: int | None = None
    magnitude: float = 0.0
    sensor: str = "zone_temperature"

    def __post_init__(self) -> None:
        if self.kind not in FAULT_KINDS:
            raise ValueError(
                f"SensorFault kind must be one of {tuple(FAULT_KINDS)}, got {self.kind!r}"
            )
        if self.sensor not in FAULT_SENSORS:
            raise ValueError(
                f"SensorFault sensor must be one of {tuple(FAULT_SENSORS)}, got {self.sensor!r}"
            )
        per_zone, _, kinds = FAULT_SENSORS[self.sensor]
        if per_zone:
            _check_zone(f"SensorFault ({self.sensor})", self.zone)
        elif self.zone is not None:
            raise ValueError(
                f"the {self.sensor} sensor is the building's: leave zone None, got {self.zone!r}"
            )
        if self.kind not in kinds:
            raise ValueError(f"a {self.sensor} sensor takes the kinds {kinds}, got {self.kind!r}")
        _check_window("SensorFault", self.start, self.duration)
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

    def elements(self, names: Sequence[str]) -> tuple[str, ...]:
        """The observation elements it corrupts, of the layout's ``names``."""
        patterns = [p.format(zone=self.zone) for p in FAULT_SENSORS[self.sensor][1]]
        if self.sensor.startswith("forecast_"):
            return tuple(n for n in names if n.startswith(patterns[0]))
        return tuple(patterns)

    def active(self, step: int) -> bool:
        """Whether the fault corrupts the observation of ``step``."""
        return step >= self.start and (self.duration is None or step < self.start + self.duration)

    def corrupt(
        self, reading: np.ndarray, step: int, held: np.ndarray, rng: np.random.Generator
    ) -> np.ndarray:
        """The faulty readings of an active step (one per element).

        Args:
            reading: the values the fault is applied to.
            step: the episode step (``active(step)`` is True).
            held: the values at ``start`` (what a stuck sensor shows).
            rng: the wrapper's noise generator.
        """
        if self.kind == "stuck":
            return held.copy()
        if self.kind == "drift":
            return reading + self.magnitude * (step - self.start) * STEP_HOURS
        if self.kind == "bias":
            return reading + self.magnitude
        if self.kind == "noise":
            return reading + self.magnitude * rng.standard_normal(reading.shape)
        if self.kind == "constant":
            return np.full_like(reading, float(self.magnitude))
        return np.full_like(reading, math.nan)  # dropout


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
        self.faults = _descriptions(faults, SensorFault, "SensorFault('stuck', zone=2, start=40)")
        faults = self.faults
        layout = unwrap_five_zone(env).layout
        self._index = [
            np.array([layout.index(name) for name in f.elements(layout.names)], dtype=int)
            for f in faults
        ]
        self._low, self._high = layout.low, layout.high
        self._salt = zlib.crc32(repr(faults).encode())
        self._rng: np.random.Generator | None = None
        self._held = [np.full(len(j), np.nan) for j in self._index]
        self._step = 0

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = self.env.reset(seed=seed, options=options)
        if seed is not None:  # the noise stream: the seed and the fault list, not the env's
            self._rng = np.random.default_rng(np.random.SeedSequence([int(seed), self._salt]))
        elif self._rng is None:  # never seeded: fresh entropy, as Gymnasium's np_random
            self._rng = np.random.default_rng()
        for held in self._held:
            held[:] = np.nan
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
                self._held[i] = out[j].astype(np.float64)
            faulty = fault.corrupt(out[j].astype(np.float64), self._step, self._held[i], self._rng)
            out[j] = np.clip(faulty, self._low[j], self._high[j])  # NaN stays NaN
            active.append(i)
        info["active_faults"] = tuple(active)
        return out, info


@dataclass(frozen=True)
class ActuatorFault:
    """One fault of one zone's thermostat (its heating and cooling setpoints).

    Attributes:
        kind: one of :data:`ACTUATOR_FAULT_KINDS`.
        zone: the zone, 1..5.
        start: the first faulty ``step`` call after ``reset`` (0: the first).
        duration: how many steps it lasts; None: to the end of the episode.
        low, high: the clamp's range, °C (``clamp`` only; low ≤ high).
    """

    kind: str
    zone: int
    start: int = 0
    duration: int | None = None
    low: float | None = None
    high: float | None = None

    def __post_init__(self) -> None:
        if self.kind not in ACTUATOR_FAULT_KINDS:
            raise ValueError(
                f"ActuatorFault kind must be one of {ACTUATOR_FAULT_KINDS}, got {self.kind!r}"
            )
        _check_zone("ActuatorFault", self.zone)
        _check_window("ActuatorFault", self.start, self.duration)
        low, high = self.low, self.high
        if self.kind == "clamp":
            numbers = all(
                isinstance(b, int | float) and not isinstance(b, bool) and math.isfinite(b)
                for b in (low, high)
            )
            if not numbers or low is None or high is None or not low <= high:
                raise ValueError(
                    f"a clamp fault needs finite low <= high in °C, got {low!r}, {high!r}"
                )
        elif (low, high) != (None, None):
            raise ValueError(f"an {self.kind} fault takes no low/high (leave them None)")

    def active(self, step: int) -> bool:
        """Whether the fault acts on the action of ``step``."""
        return step >= self.start and (self.duration is None or step < self.start + self.duration)


class ActuatorFaults(gym.Wrapper):
    """A five-zone env whose zone thermostats fail as ``faults`` describe (see the module
    docstring); ``info["commanded_action"]`` holds the agent's action, ``info
    ["active_actuator_faults"]`` the indices into ``faults`` active at that step.

    Raises:
        TypeError: ``faults`` holds something other than :class:`ActuatorFault`.
        ValueError: the env takes shared setpoints (one action for every zone).
    """

    def __init__(self, env: gym.Env, faults: Sequence[ActuatorFault]) -> None:
        super().__init__(env)
        faults = _descriptions(faults, ActuatorFault, "ActuatorFault('ignore', zone=2, start=40)")
        if getattr(unwrap_five_zone(env), "shared_setpoints", False):
            raise ValueError(
                "actuator faults act on one zone's setpoints: make the env with "
                "shared_setpoints=False"
            )
        self.faults = faults
        self._held: list[np.ndarray | None] = [None] * len(faults)
        self._previous: np.ndarray | None = None  # the action the building ran last step
        self._step = 0

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        self._held = [None] * len(self.faults)
        self._previous = None
        self._step = 0
        return self.env.reset(seed=seed, options=options)

    def step(self, action: Any) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        commanded = np.array(action, dtype=np.float32, copy=True)
        applied, active = commanded.copy(), []
        for i, fault in enumerate(self.faults):
            if not fault.active(self._step):
                continue
            zone = [fault.zone - 1, N_ZONES + fault.zone - 1]  # its heating and cooling
            if fault.kind == "ignore":
                if self._held[i] is None:  # at the start: what the thermostat last ran
                    last = commanded if self._previous is None else self._previous
                    self._held[i] = last[zone].copy()
                applied[zone] = self._held[i]
            else:
                applied[zone] = np.clip(applied[zone], fault.low, fault.high)
            active.append(i)
        obs, reward, terminated, truncated, info = self.env.step(applied)
        self._previous = applied
        self._step += 1
        info = dict(info)
        info["commanded_action"] = commanded
        info["active_actuator_faults"] = tuple(active)
        return obs, reward, terminated, truncated, info


# -- named scenarios -------------------------------------------------------------------------
#: The step a scenario's fault starts: 08:00 of the episode's second day, the morning a
#: controller must warm or cool a zone for its occupants.
SCENARIO_START = STEPS_PER_DAY + 8 * STEPS_PER_HOUR
#: The zone a zone fault hits (the core zone: no exterior wall, so it drifts least by itself).
SCENARIO_ZONE = 5

FAULT_SCENARIOS: dict[str, tuple[SensorFault | ActuatorFault, ...]] = {
    "temperature-stuck": (SensorFault("stuck", SCENARIO_ZONE, SCENARIO_START),),
    "temperature-drift": (SensorFault("drift", SCENARIO_ZONE, SCENARIO_START, None, 1.0),),
    "temperature-bias": (SensorFault("bias", SCENARIO_ZONE, SCENARIO_START, None, 3.0),),
    "temperature-noise": (SensorFault("noise", SCENARIO_ZONE, SCENARIO_START, None, 1.0),),
    "temperature-dropout": (SensorFault("dropout", SCENARIO_ZONE, SCENARIO_START, STEPS_PER_DAY),),
    "occupancy-empty": (
        SensorFault("constant", SCENARIO_ZONE, SCENARIO_START, None, 0.0, "occupancy"),
    ),
    "weather-station-down": (
        SensorFault("dropout", None, SCENARIO_START, STEPS_PER_DAY, 0.0, "weather"),
    ),
    "forecast-bias": (
        SensorFault("bias", None, SCENARIO_START, None, 5.0, "forecast_outdoor_temperature"),
    ),
    "thermostat-ignores": (ActuatorFault("ignore", SCENARIO_ZONE, SCENARIO_START),),
    "thermostat-clamped": (
        ActuatorFault("clamp", SCENARIO_ZONE, SCENARIO_START, None, 18.0, 22.0),
    ),
}
"""The fault scenarios of the ``faults`` suite by name: each starts at :data:`SCENARIO_START`
(the second day's 08:00) and hits zone :data:`SCENARIO_ZONE` where it is a zone's: a stuck,
1 °C/h drifting, +3 °C biased, 1 °C noisy or (for a day) dropped temperature sensor; an
occupancy sensor that reads the zone empty; the weather station down for a day; a forecast
5 °C too warm; a thermostat that ignores new setpoints or clamps them into 18–22 °C."""


def with_faults(env: gym.Env, scenario: str) -> gym.Env:
    """``env`` with the faults of the scenario named ``scenario`` (:data:`FAULT_SCENARIOS`).

    Raises:
        ValueError: an unknown name (the message lists the scenarios).
    """
    if scenario not in FAULT_SCENARIOS:
        raise ValueError(
            f"unknown fault scenario {scenario!r}; known: {', '.join(FAULT_SCENARIOS)}"
        )
    faults = FAULT_SCENARIOS[scenario]
    sensors = [f for f in faults if isinstance(f, SensorFault)]
    actuators = [f for f in faults if isinstance(f, ActuatorFault)]
    if actuators:
        env = ActuatorFaults(env, actuators)
    if sensors:
        env = SensorFaults(env, sensors)
    return env


def scenario_onset(scenario: str) -> tuple[int, int | None]:
    """``(first faulty step, zone or None)`` of the scenario named ``scenario``."""
    fault = FAULT_SCENARIOS[scenario][0]
    return fault.start, fault.zone
