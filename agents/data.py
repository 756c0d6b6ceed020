"""Training data for model-based agents: 15-minute transitions recorded in the five-zone env.

::

    from agents.data import Dataset, collect  # imports envs, which registers the env ids

    data = collect("CLUE-5Zone-Pittsburgh-v0", days=7, before="jan", seed=0)  # Dec 25–31
    data.save("pittsburgh_dec.npz")
    data = Dataset.load("pittsburgh_dec.npz")

**Where the data come from.** :func:`training_period` picks the ``days`` days just before the
evaluated period, wrapping around the TMY year (7 days before January are Dec 25–31): the
history a building would have when the controller is switched on. :func:`collect` runs a
controller over those days and records one row per step (:class:`Dataset`).

**Why perturb.** The building's own schedule (:class:`agents.DefaultSchedule`) only ever applies
two setpoint pairs after clipping to the action range (21.1 / 23.9 °C occupied, 15 / 30 °C
setback), so a model fitted to it cannot learn what other setpoints do. :class:`PerturbedSchedule`
adds occupant/operator overrides on top of any base controller, per zone and independently:

* while a zone has no override, one starts at each step with probability ``probability``
  (default 0.05, i.e. about one every 5 hours per zone);
* it lasts a uniformly random whole number of steps in ``[min_steps, max_steps]`` (1–16 steps:
  15 minutes to 4 hours), the step it starts on included;
* it sets a heating setpoint drawn uniformly from ``[heating_low, heating_high]`` (15–24 °C)
  and a cooling setpoint ``heating + U(deadband_low, deadband_high)`` (1–6 K), capped at 30 °C;
* otherwise the base controller's setpoints pass unchanged.

The draws come from the wrapper's own ``numpy.random.Generator`` (``seed``), so the same seed
gives the same overrides. With a shared-setpoint base (2 values) the building is one "zone".

**What is recorded** are the setpoints the env *applied* (``info["heating_setpoint"]`` and
``info["cooling_setpoint"]``: the action clipped to [15, 30] °C, and a heating setpoint above
the cooling one replaced, with it, by their midpoint; see :func:`applied_action`), always per
zone, so a 2-value shared action becomes 10 values.
"""

from __future__ import annotations

import dataclasses
import datetime
import hashlib
import inspect
import json
import zipfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import TYPE_CHECKING, Any, Self

import gymnasium as gym
import numpy as np

from agents.provenance import git_revision, jsonable
from agents.rule_based import DefaultSchedule
from envs import (
    CITIES,
    DEFAULT_BUILDING,
    DEFAULT_FORECAST_STEPS,
    N_ZONES,
    RC_ENV_IDS,
    SETPOINT_HIGH,
    SETPOINT_LOW,
    FiveZoneEnv,
    observation_layout,
    parse_period,
    split_action,
    unwrap_five_zone,
)
from envs.rules import DAYS_PER_YEAR, STEPS_PER_DAY, resolve_setpoint_conflicts

if TYPE_CHECKING:
    from agents.protocol import Agent

__all__ = [
    "DEFAULT_PERTURBATION",
    "HISTORY_WORLDS",
    "Dataset",
    "HistoryFields",
    "PerturbationConfig",
    "PerturbedSchedule",
    "applied_action",
    "collect",
    "env_period",
    "history_env",
    "training_period",
]

FORMAT = "clue-gym/dataset/1"
"""The ``format`` entry of a saved dataset; a different value is refused on load."""
_STEPS_PER_DAY = STEPS_PER_DAY
_YEAR_DAYS = DAYS_PER_YEAR
_ARRAYS = {  # name -> (dtype, trailing shape or None for (obs_dim,))
    "observations": (np.float32, None),
    "actions": (np.float32, (2 * N_ZONES,)),
    "next_zone_temperature": (np.float32, (N_ZONES,)),
    "power_w": (np.float64, ()),
    "reward": (np.float64, ()),
}


# -- where a model agent's history comes from ------------------------------------------------
#: Where a model agent's history is collected (:class:`HistoryFields`).
HISTORY_WORLDS = ("env", "rc")


@dataclass(frozen=True)
class HistoryFields:
    """The history's source, a field of every agent config that collects one (inherit it)."""

    history_world: str = "env"
    """Where the days before the period are collected: ``"env"``, in the evaluated env itself
    (on ``CLUE-5Zone-<City>-EnergyPlus-v0``, EnergyPlus); ``"rc"``, in its RC world twin
    (``CLUE-5Zone-<City>-v0`` with the same arguments): a model fitted on the fast world and
    deployed on the slow one (:func:`history_env`)."""

    def __post_init__(self) -> None:
        if self.history_world not in HISTORY_WORLDS:
            raise ValueError(
                f"history_world must be one of {', '.join(HISTORY_WORLDS)}, got "
                f"{self.history_world!r}"
            )
        parent = getattr(super(), "__post_init__", None)
        if parent is not None:  # the next config base (PlannerFields) checks its own
            parent()


def history_env(env: gym.Env, world: str) -> gym.Env:
    """The env whose days before ``env``'s period a model agent's history comes from.

    Args:
        env: the evaluated env (made by ``gymnasium.make``).
        world: ``"env"`` (``env`` itself) or ``"rc"`` (the RC world's env of the same city and
            arguments; ``env`` itself when it is one).

    Raises:
        ValueError: an unknown ``world``, or ``"rc"`` for an env not made from a registered id.
    """
    if world not in HISTORY_WORLDS:
        raise ValueError(f"history_world must be one of {', '.join(HISTORY_WORLDS)}, got {world!r}")
    spec = env.unwrapped.spec
    if world == "env" or (spec is not None and spec.id in RC_ENV_IDS):
        return env
    twin = None if spec is None else spec.id.replace("-EnergyPlus-v0", "-v0")
    if twin not in RC_ENV_IDS:
        raise ValueError(
            f"history_world='rc' needs an env made with gymnasium.make from a clue-gym id, got "
            f"{getattr(spec, 'id', type(env.unwrapped).__name__)!r}"
        )
    assert spec is not None and twin is not None
    return gym.make(twin, **spec.kwargs)


# -- the dataset ------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Dataset:
    """Transitions of the five-zone env, one row per 15-minute step.

    Attributes:
        observations: ``(n, obs_dim)`` float32, the observation at the step's start (forecast
            included; read fields with ``envs.observation_layout(forecast_steps)``).
        actions: ``(n, 10)`` float32, the heating then cooling setpoints (°C) of zones 1–5
            that the env applied during the step.
        next_zone_temperature: ``(n, 5)`` float32, the zone air temperatures (°C) at the step's
            end (the next observation's ``zone_temperature``).
        power_w: ``(n,)`` float64, HVAC electric power over the step, W.
        reward: ``(n,)`` float64, the env's reward for the step.
        forecast_steps: F of the observations.
        provenance: JSON-compatible record of how the data were made (env, building file and
            its sha256, the ``world`` fingerprint, period, agent, perturbation, seed, versions,
            creation time).

    **Worlds.** :func:`collect` records the world the data came from
    (``provenance["world"]``, :func:`envs.world_fingerprint`). :meth:`load` recomputes that
    world (the recorded city, weather and building under today's world files and versions) and
    warns with :class:`envs.fingerprint.WorldMismatchWarning` when it differs, or when the file
    records no world: a model fitted to such data learns dynamics the env no longer has. A
    warning, not an error, so that old data stay readable for comparison; make it an error with
    ``warnings.simplefilter("error", WorldMismatchWarning)``.
    """

    observations: np.ndarray
    actions: np.ndarray
    next_zone_temperature: np.ndarray
    power_w: np.ndarray
    reward: np.ndarray
    forecast_steps: int
    provenance: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.forecast_steps, int | np.integer) or self.forecast_steps < 0:
            raise ValueError(f"forecast_steps must be an integer >= 0, got {self.forecast_steps!r}")
        object.__setattr__(self, "forecast_steps", int(self.forecast_steps))
        obs_dim = observation_layout(self.forecast_steps).dim
        n = None
        for name, (dtype, tail) in _ARRAYS.items():
            value = np.asarray(getattr(self, name), dtype=dtype)
            want = (obs_dim,) if tail is None else tail
            if value.ndim != 1 + len(want) or value.shape[1:] != want:
                shape = "(" + ", ".join(["n", *map(str, want)]) + (",)" if not want else ")")
                note = f" for forecast_steps={self.forecast_steps}" if tail is None else ""
                raise ValueError(f"Dataset.{name} must have shape {shape}{note}, got {value.shape}")
            if n is not None and value.shape[0] != n:
                raise ValueError(f"Dataset.{name} has {value.shape[0]} rows, observations have {n}")
            n = value.shape[0]
            object.__setattr__(self, name, value)
        if not isinstance(self.provenance, Mapping):
            raise TypeError(f"provenance must be a dict, got {type(self.provenance).__name__}")
        object.__setattr__(self, "provenance", dict(self.provenance))

    def __len__(self) -> int:
        return int(self.observations.shape[0])

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Dataset):
            return NotImplemented
        return (
            self.forecast_steps == other.forecast_steps
            and self.provenance == other.provenance
            and all(
                np.array_equal(getattr(self, k), getattr(other, k), equal_nan=True) for k in _ARRAYS
            )
        )

    __hash__ = None  # type: ignore[assignment]  # mutable arrays inside

    @property
    def zone_temperature(self) -> np.ndarray:
        """``(n, 5)`` zone air temperatures (°C) at each step's start, from the observations."""
        return observation_layout(self.forecast_steps).get(self.observations, "zone_temperature")

    def save(self, path: str | PathLike[str]) -> None:
        """Write the dataset to ``path`` exactly (a compressed ``.npz``; no pickles).

        Raises:
            TypeError: ``provenance`` holds something JSON cannot write.
        """
        try:
            provenance = json.dumps(self.provenance, sort_keys=True)
        except TypeError as err:
            raise TypeError(f"Dataset.provenance must be JSON-serialisable: {err}") from None
        with open(path, "wb") as f:
            np.savez_compressed(
                f,
                format=np.array(FORMAT),
                forecast_steps=np.array(self.forecast_steps),
                provenance=np.array(provenance),
                **{k: getattr(self, k) for k in _ARRAYS},
            )

    @classmethod
    def load(cls, path: str | PathLike[str]) -> Self:
        """Read a dataset written by :meth:`save`; warns when it is of another world (see the
        class docstring).

        Raises:
            FileNotFoundError: no file at ``path``.
            ValueError: the file is not a dataset written by :meth:`save`.
        """
        p = Path(path)
        fix = "write one with agents.data.collect(...).save(path)"
        if not p.is_file():
            raise FileNotFoundError(f"no dataset file {p}; {fix}")
        try:
            archive = np.load(p, allow_pickle=False)
            if not isinstance(archive, np.lib.npyio.NpzFile):
                raise ValueError("it holds a single array, not an .npz archive")
            with archive as f:
                missing = sorted({"format", "forecast_steps", "provenance", *_ARRAYS} - set(f))
                if missing:
                    raise ValueError(f"it lacks {', '.join(missing)}")
                if str(f["format"]) != FORMAT:
                    raise ValueError(f"its format is {str(f['format'])!r}, expected {FORMAT!r}")
                arrays = {k: f[k] for k in _ARRAYS}
                forecast_steps = int(f["forecast_steps"])
                provenance = json.loads(str(f["provenance"]))
        except (ValueError, OSError, zipfile.BadZipFile, json.JSONDecodeError) as err:
            raise ValueError(
                f"{p} is not a Dataset file written by Dataset.save ({err}); {fix}"
            ) from None
        for part in provenance.get("parts", [provenance]):
            _warn_if_other_world(part, p)
        return cls(**arrays, forecast_steps=forecast_steps, provenance=provenance)

    @classmethod
    def concat(cls, datasets: Sequence[Dataset]) -> Self:
        """The rows of several datasets in order; provenance lists theirs under ``parts``.

        Raises:
            ValueError: no datasets, or their ``forecast_steps`` differ.
        """
        datasets = list(datasets)
        if not datasets:
            raise ValueError("Dataset.concat needs at least one dataset")
        steps = {d.forecast_steps for d in datasets}
        if len(steps) > 1:
            raise ValueError(
                f"cannot concatenate datasets with different forecast_steps {sorted(steps)}; "
                f"collect them with the same env forecast_steps"
            )
        arrays = {k: np.concatenate([getattr(d, k) for d in datasets]) for k in _ARRAYS}
        provenance = {"parts": [d.provenance for d in datasets], "rows": [len(d) for d in datasets]}
        return cls(**arrays, forecast_steps=steps.pop(), provenance=provenance)

    def __repr__(self) -> str:
        return f"Dataset(n={len(self)}, forecast_steps={self.forecast_steps})"


# -- periods ----------------------------------------------------------------------------------
def history_limit(period: str | tuple) -> int:
    """The most days of history :func:`training_period` gives before ``period``: the year's
    365 less the period's own days. The TMY year is the only year there is, so a longer
    history would wrap around into the evaluated days, whose weather the episode then replays
    (0 for ``"year"``: no day is left that the episode does not run)."""
    _, steps, _ = parse_period(period)
    return _YEAR_DAYS - -(-steps // _STEPS_PER_DAY)


def training_period(period: str | tuple, days: int) -> tuple[int, int]:
    """The ``days`` days just before ``period``, wrapping around the TMY year.

    Args:
        period: as the env takes it: ``"year"``, ``"jan"`` … ``"dec"`` or ``(start, days)``
            with start ``"MM-DD"`` or a 1-based day of the year.
        days: how many days of history, 1..:func:`history_limit` (the history never contains
            an evaluated day; :func:`agents.de_mbrl.data.collect_history` gives longer ones).

    Returns:
        ``(start day of the year (1-based), days)``, a period the env accepts.
    """
    if isinstance(days, bool) or not isinstance(days, int | np.integer) or not 1 <= days <= 365:
        raise ValueError(f"days must be an integer in 1..365, got {days!r}")
    limit = history_limit(period)
    if days > limit:
        raise ValueError(
            f"days={days} of history before {period!r} would wrap around the TMY year into the "
            f"evaluated days (the weather repeats every year): at most {limit}; longer "
            f"histories come from agents.de_mbrl.data.collect_history, which leaves the "
            f"evaluated days out of every repeated year"
        )
    start_step, _, _ = parse_period(period)
    start_day = (start_step // _STEPS_PER_DAY - int(days)) % _YEAR_DAYS + 1
    return int(start_day), int(days)


def env_period(env: gym.Env) -> tuple[int, int]:
    """``(start day of the year, days)`` of a five-zone env's episode (for ``collect(before=)``).

    Args:
        env: a :class:`envs.FiveZoneEnv`, possibly wrapped.
    """
    base = env.unwrapped
    if not isinstance(base, FiveZoneEnv):
        raise TypeError(f"env_period needs a clue-gym FiveZoneEnv, got {type(base).__name__}")
    return base.start // _STEPS_PER_DAY + 1, base.n_steps // _STEPS_PER_DAY


# -- the perturbed controller ---------------------------------------------------------------
@dataclass(frozen=True)
class PerturbationConfig:
    """Occupant/operator overrides of :class:`PerturbedSchedule` (see the module docstring)."""

    probability: float = 0.05
    """Chance per step that an override starts in a zone that has none."""
    min_steps: int = 1
    """Shortest override, steps (the start step included)."""
    max_steps: int = 16
    """Longest override, steps."""
    heating_low: float = 15.0
    """Lowest override heating setpoint, °C."""
    heating_high: float = 24.0
    """Highest override heating setpoint, °C."""
    deadband_low: float = 1.0
    """Smallest cooling-minus-heating gap of an override, K."""
    deadband_high: float = 6.0
    """Largest gap, K (the cooling setpoint is then capped at 30 °C)."""

    def __post_init__(self) -> None:
        if not 0.0 <= self.probability <= 1.0:
            raise ValueError(f"probability must be in [0, 1], got {self.probability!r}")
        if not 1 <= self.min_steps <= self.max_steps:
            raise ValueError(
                f"need 1 <= min_steps <= max_steps, got {self.min_steps}, {self.max_steps}"
            )
        if not SETPOINT_LOW <= self.heating_low <= self.heating_high <= SETPOINT_HIGH:
            raise ValueError(
                f"need {SETPOINT_LOW} <= heating_low <= heating_high <= "
                f"{SETPOINT_HIGH} °C, got {self.heating_low}, {self.heating_high}"
            )
        if not 0.0 <= self.deadband_low <= self.deadband_high:
            raise ValueError(
                f"need 0 <= deadband_low <= deadband_high, got "
                f"{self.deadband_low}, {self.deadband_high}"
            )


DEFAULT_PERTURBATION = PerturbationConfig()
"""The default overrides: p = 0.05, 1–16 steps, heating 15–24 °C, deadband 1–6 K."""


class PerturbedSchedule:
    """A base controller with random occupant/operator setpoint overrides (module docstring).

    Args:
        base: the controller whose setpoints pass when no override runs; default the
            building's :class:`agents.DefaultSchedule` for ``forecast_steps`` and
            ``shared_setpoints``.
        config: the overrides.
        seed: seeds the wrapper's own generator (the base is called unchanged).
        forecast_steps: F of the observations, for the default base only.
        shared_setpoints: 2-value actions, for the default base only.
    """

    def __init__(
        self,
        base: Agent | None = None,
        *,
        config: PerturbationConfig = DEFAULT_PERTURBATION,
        seed: int = 0,
        forecast_steps: int = DEFAULT_FORECAST_STEPS,
        shared_setpoints: bool = False,
    ) -> None:
        self.base = (
            base
            if base is not None
            else DefaultSchedule(forecast_steps=forecast_steps, shared_setpoints=shared_setpoints)
        )
        self.config = config
        self.seed = int(seed)
        self._rng = np.random.default_rng(self.seed)
        self._remaining = np.zeros((0, 0), dtype=np.int64)  # (n_envs, zones) steps left
        self._heating = np.zeros((0, 0))
        self._cooling = np.zeros((0, 0))
        self._last: dict[str, int] | None = None

    @classmethod
    def for_env(
        cls, env: gym.Env, *, config: PerturbationConfig = DEFAULT_PERTURBATION, seed: int = 0
    ) -> Self:
        """The building's schedule, shaped for ``env``, with overrides."""
        return cls(DefaultSchedule.for_env(env), config=config, seed=seed)

    @property
    def last_decision(self) -> dict[str, int] | None:
        """``{"overridden_zones": k}``: zones (over the batch) overridden at the latest call."""
        return self._last

    def reset(self) -> None:
        """End all running overrides (the generator continues)."""
        self._remaining[:] = 0

    def predict(
        self,
        observation: np.ndarray,
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """The base's action with the running overrides applied (SB3 ``PolicyPredictor`` call).

        Args:
            observation: ``(obs_dim,)`` or ``(n_envs, obs_dim)``.
            state: the base's recurrent state, passed through.
            episode_start: ``(n_envs,)`` bool; overrides end where True.
            deterministic: passed to the base; the overrides are random by design.

        Returns:
            ``(action, state)``: ``(action_dim,)`` or ``(n_envs, action_dim)`` float32 in
            [15, 30] °C, and the base's state.
        """
        action, state = self.base.predict(
            observation, state=state, episode_start=episode_start, deterministic=deterministic
        )
        action = np.array(action, dtype=np.float32)  # a copy: the base's array stays as it was
        batch = np.atleast_2d(action)
        if batch.ndim != 2 or batch.shape[1] not in (2, 2 * N_ZONES):
            raise ValueError(
                f"the base controller returned an action of shape {action.shape}; "
                f"expected 10 (per-zone) or 2 (shared) setpoints per row"
            )
        n, zones = batch.shape[0], batch.shape[1] // 2
        if self._remaining.shape != (n, zones):
            self._remaining = np.zeros((n, zones), dtype=np.int64)
            self._heating, self._cooling = np.zeros((n, zones)), np.zeros((n, zones))
        if episode_start is not None:
            starts = np.asarray(episode_start, dtype=bool).reshape(-1)
            if starts.shape == (n,):
                self._remaining[starts] = 0
        self._draw(n, zones)
        active = self._remaining > 0
        batch[:, :zones][active] = self._heating[active]
        batch[:, zones:][active] = self._cooling[active]
        self._remaining[active] -= 1
        self._last = {"overridden_zones": int(active.sum())}
        return (batch[0] if action.ndim == 1 else batch), state

    def _draw(self, n: int, zones: int) -> None:
        """Start new overrides; every call draws the same amount, whatever starts."""
        c, rng = self.config, self._rng
        start = (rng.random((n, zones)) < c.probability) & (self._remaining == 0)
        steps = rng.integers(c.min_steps, c.max_steps + 1, (n, zones))
        heating = rng.uniform(c.heating_low, c.heating_high, (n, zones))
        cooling = np.minimum(
            heating + rng.uniform(c.deadband_low, c.deadband_high, (n, zones)), SETPOINT_HIGH
        )
        self._remaining[start] = steps[start]
        self._heating[start] = heating[start]
        self._cooling[start] = cooling[start]

    def __repr__(self) -> str:
        return f"PerturbedSchedule({self.base!r}, config={self.config}, seed={self.seed})"


# -- collection -------------------------------------------------------------------------------
def applied_action(action: np.ndarray) -> np.ndarray:
    """The per-zone setpoints the env applies for ``action`` (its documented rules).

    Clipped to [15, 30] °C; where heating > cooling both become their midpoint
    (:func:`envs.rules.resolve_setpoint_conflicts`).

    Args:
        action: ``(..., 10)`` per-zone or ``(..., 2)`` shared setpoints, °C.

    Returns:
        ``(..., 10)`` float32: heating of zones 1–5, then cooling.
    """
    heating, cooling = split_action(np.asarray(action, dtype=np.float64))
    heating = np.clip(heating, SETPOINT_LOW, SETPOINT_HIGH)
    cooling = np.clip(cooling, SETPOINT_LOW, SETPOINT_HIGH)
    heating, cooling = resolve_setpoint_conflicts(heating, cooling)
    return np.concatenate([heating, cooling], axis=-1).astype(np.float32)


def collect(
    env_id: str | gym.Env,
    agent: Agent | None = None,
    days: int = 7,
    seed: int = 0,
    *,
    before: str | tuple = "jan",
    perturb: bool = True,
    perturb_probability: float = 0.05,
    env_kwargs: Mapping[str, Any] | None = None,
    progress: bool = False,
) -> Dataset:
    """Record ``days`` days of transitions just before the period ``before``.

    Args:
        env_id: a registered id (``"CLUE-5Zone-Pittsburgh-v0"``; ``import envs`` registers
            them), a weather city key of ``envs.CITIES`` (``"Chicago"``: a ``FiveZoneEnv`` of
            that city), or an env made by ``gymnasium.make`` (its construction arguments are
            reused with the training period; the instance itself is not stepped).
        agent: the controller; default the building's :class:`agents.DefaultSchedule`.
        days: days of data, 1..365 (96 rows each).
        seed: seeds the env's reset and the overrides; the same seed gives the same data.
        before: the evaluated period (``"jan"``, ``(start, days)``, ...; see
            :func:`training_period`, and :func:`env_period` for an env's own).
        perturb: wrap ``agent`` in :class:`PerturbedSchedule` (seeded with ``seed``).
        perturb_probability: the overrides' start probability per step and zone.
        env_kwargs: further ``FiveZoneEnv`` arguments for an id or a city (``building``,
            ``forecast_steps``, ``shared_setpoints``, ...); not ``period``.
        progress: show a tqdm bar.

    Raises:
        ValueError: bad ``days``/``seed``, an unknown id or city, ``period`` in ``env_kwargs``,
            or a ``PerturbedSchedule`` agent with ``perturb=True``.
        TypeError: an env that ``gymnasium.make`` did not make, or not a five-zone env.
    """
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    period = training_period(before, days)
    env, source = _make_env(env_id, period, env_kwargs)
    try:
        controller = agent if agent is not None else DefaultSchedule.for_env(env)
        config = None
        if perturb:
            if isinstance(controller, PerturbedSchedule):
                raise ValueError(
                    "agent is already a PerturbedSchedule; pass perturb=False to use it as it is"
                )
            config = PerturbationConfig(probability=perturb_probability)
            controller = PerturbedSchedule(controller, config=config, seed=int(seed))
        arrays = _roll_out(env, controller, int(seed), progress)
        base = unwrap_five_zone(env)
        forecast_steps, city, world = base.forecast_steps, base.city, base.world.to_dict()
    finally:
        env.close()
    provenance = {
        **source,
        "city": city,
        "world": world,
        "period": {"start_day_of_year": period[0], "days": period[1], "before": jsonable(before)},
        "agent": _agent_name(controller),
        "perturbation": None if config is None else dataclasses.asdict(config),
        "seed": int(seed),
        "clue_gym_version": _package_version(),
        "git_revision": git_revision(),
        "created": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
    }
    return Dataset(**arrays, forecast_steps=forecast_steps, provenance=provenance)


def _warn_if_other_world(provenance: Mapping[str, Any], path: Path) -> None:
    """Warn if a dataset part's recorded world is not what its env gives today."""
    import warnings  # here, not at the top: only loading needs it

    from envs.fingerprint import WorldMismatchWarning, warn_if_other_world, world_fingerprint

    fix = "collect it again with agents.data.collect(...) and save it"
    kwargs = provenance.get("env_kwargs") or {}
    try:
        current = world_fingerprint(
            str(provenance.get("city", "")),
            weather=kwargs.get("weather"),
            building=kwargs.get("building"),
        )
    except (ValueError, TypeError, FileNotFoundError) as error:
        warnings.warn(
            f"dataset {path}: cannot tell which world it is of ({error}); {fix}",
            WorldMismatchWarning,
            stacklevel=3,
        )
        return
    warn_if_other_world(provenance.get("world"), current, f"dataset {path}", fix)


def _make_env(
    env_id: str | gym.Env, period: tuple[int, int], env_kwargs: Mapping[str, Any] | None
) -> tuple[gym.Env, dict[str, Any]]:
    """The env over ``period`` and the provenance of how it was made."""
    kwargs = dict(env_kwargs or {})
    if isinstance(env_id, gym.Env):
        if kwargs:
            raise ValueError(
                "env_kwargs apply only to an env id or a city; an env instance already has "
                "its arguments"
            )
        env, name, kwargs = _remake(env_id, period)
    elif isinstance(env_id, str):
        env, name = _make_named(env_id, period, kwargs), env_id
    else:
        raise TypeError(
            f"env_id must be an env id, a city key or a gymnasium env, got {type(env_id).__name__}"
        )
    if not isinstance(env.unwrapped, FiveZoneEnv):
        env.close()
        raise TypeError(
            f"collect needs a clue-gym five-zone env, {name!r} is {type(env.unwrapped).__name__}"
        )
    building = Path(kwargs.get("building") or DEFAULT_BUILDING)
    return env, {
        "env": name,
        "env_kwargs": jsonable(kwargs),
        "building": str(building),
        "building_sha256": hashlib.sha256(building.read_bytes()).hexdigest(),
    }


def _remake(env: gym.Env, period: tuple[int, int]) -> tuple[gym.Env, str, dict[str, Any]]:
    """A new env from ``env``'s spec over ``period``: (env, id, its other arguments)."""
    spec = env.unwrapped.spec
    if spec is None:
        raise TypeError(
            "collect needs an env made by gymnasium.make (to remake it over the training "
            "period); pass the env id or city key with env_kwargs instead"
        )
    kwargs = {k: v for k, v in spec.kwargs.items() if k != "period"}
    return gym.make(dataclasses.replace(spec, kwargs={**kwargs, "period": period})), spec.id, kwargs


def _make_named(name: str, period: tuple[int, int], kwargs: dict[str, Any]) -> gym.Env:
    """The env of a registered id or a city key over ``period``."""
    allowed = set(inspect.signature(FiveZoneEnv.__init__).parameters) - {"self", "period", "city"}
    bad = sorted(set(kwargs) - allowed)
    if bad:
        raise ValueError(
            f"env_kwargs {bad} are not FiveZoneEnv arguments other than city and period (the "
            f"city comes with env_id, the period from before and days); allowed: "
            f"{sorted(allowed)}"
        )
    if name in gym.registry:
        try:
            return gym.make(name, period=period, **kwargs)
        except TypeError as err:
            raise TypeError(
                f"could not make {name!r} over a period: {err}; collect needs a clue-gym "
                f"five-zone env id"
            ) from None
    if name in CITIES:
        return FiveZoneEnv(city=name, period=period, **kwargs)
    ids = [i for i in gym.registry if i.startswith("CLUE-")]
    raise ValueError(
        f"unknown env id or city {name!r}; registered clue-gym ids: "
        f"{ids or 'none (import envs to register them)'}; cities: {', '.join(CITIES)}"
    )


def _roll_out(env: gym.Env, agent: Agent, seed: int, progress: bool) -> dict[str, np.ndarray]:
    """One episode from ``env.reset(seed=seed)``: the Dataset arrays."""
    from tqdm.auto import tqdm

    base = unwrap_five_zone(env)
    layout, n = base.layout, base.n_steps
    out = {
        k: np.empty((n, *((layout.dim,) if tail is None else tail)), dtype=dtype)
        for k, (dtype, tail) in _ARRAYS.items()
    }
    obs, _ = env.reset(seed=seed)
    state, start = None, np.ones((1,), dtype=bool)
    rows = 0
    for t in tqdm(range(n), desc="collect", unit="step", disable=not progress, leave=False):
        action, state = agent.predict(obs, state=state, episode_start=start, deterministic=True)
        start = np.zeros((1,), dtype=bool)
        next_obs, reward, terminated, truncated, info = env.step(action)
        out["observations"][t] = obs
        if "heating_setpoint" in info and "cooling_setpoint" in info:
            out["actions"][t, :N_ZONES] = info["heating_setpoint"]
            out["actions"][t, N_ZONES:] = info["cooling_setpoint"]
        else:
            out["actions"][t] = applied_action(action)
        out["next_zone_temperature"][t] = layout.get(next_obs, "zone_temperature")
        out["power_w"][t] = info["power_w"]
        out["reward"][t] = reward
        obs, rows = next_obs, t + 1
        if terminated or truncated:
            break
    return {k: v[:rows] for k, v in out.items()}


def _agent_name(agent: Any) -> str:
    if isinstance(agent, PerturbedSchedule):
        return f"PerturbedSchedule({_agent_name(agent.base)})"
    return type(agent).__name__


def _package_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("clue-gym")
    except PackageNotFoundError:
        return "unknown"
