"""The world fingerprint: which world (building, sizing, weather, dynamics) a result came from.

A result is only comparable with results of the same world. :func:`world_fingerprint` names one
by a sha256 over what defines the dynamics an env simulates:

* the building data file's bytes (``envs/buildings/five_zone.toml``, or the file given with
  ``building=``), which include its ``[calibration]``;
* the site sizing table (``envs/buildings/site_sizing.toml``);
* the weather the env reads: the shipped ``envs/data/weather/<City>.npz``, or the EPW file
  given with ``weather=``;
* :data:`WORLD_VERSION` and :data:`KERNEL_VERSION`.

Files enter by their bytes, never their path: a copy of the shipped building elsewhere is the
same world, one changed number is another. The code of the kernel and the simulator enters by
:data:`KERNEL_VERSION`, bumped by hand whenever their dynamics change; the golden-trajectory test
(``tests/envs/test_golden.py``) fails on any such change and so tells when to bump it.

The ids stay ``CLUE-5Zone-<City>-v0`` until the first release; until then the fingerprint is
what tells worlds apart. After it, a change of dynamics also bumps the id.

::

    import envs

    world = envs.world_fingerprint("Tucson")
    print(world)            # world v1 · 3f2a9c1b
    world.digest            # the full sha256 (64 hex digits)
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

from envs.building import DEFAULT_BUILDING
from envs.registration import ENERGYPLUS_ENTRY_POINT
from envs.sizing import SITE_SIZING, sizing_file
from envs.weather import CITIES, DATA_DIR

__all__ = [
    "KERNEL_VERSION",
    "WORLD_VERSION",
    "WorldFingerprint",
    "WorldMismatchWarning",
    "warn_if_other_world",
    "world_of",
    "city_weather_file",
    "world_fingerprint",
    "world_from_hashes",
]

WORLD_VERSION = 1
"""The world's schema version ("World v1": issue 14)."""
KERNEL_VERSION = 1
"""The dynamics of ``envs.kernel`` and ``envs.simulator``; bump it by hand whenever they change
(``tests/envs/test_golden.py`` fails when they do)."""
SHORT_DIGITS = 8
"""Hex digits of the digest in the short printable form."""


@dataclass(frozen=True)
class WorldFingerprint:
    """One world: the versions and the sha256 of each world-defining file, and their digest.

    Attributes:
        world_version: :data:`WORLD_VERSION` when it was computed.
        kernel_version: :data:`KERNEL_VERSION` when it was computed.
        building_sha256: sha256 of the building data file's bytes.
        sizing_sha256: sha256 of the sizing's bytes: the shipped site sizing table, or the
            EnergyPlus autosizing of an unshipped EPW's site (:func:`envs.sizing.sizing_file`).
        weather_sha256: sha256 of the weather file's bytes (shipped ``.npz`` or an EPW).
        digest: sha256 over all of the above (64 hex digits): the world's identity.
        engine: what simulates the world: ``"rc"`` (this package's RC network, whose code
            enters by ``kernel_version``) or ``"energyplus <major.minor>"`` (EnergyPlus itself,
            :func:`envs.energyplus.env.energyplus_world`: ``building_sha256`` is then the
            epJSON's, ``sizing_sha256`` empty as EnergyPlus sizes the building itself, and
            ``kernel_version`` the co-simulation's).
    """

    world_version: int
    kernel_version: int
    building_sha256: str
    sizing_sha256: str
    weather_sha256: str
    digest: str
    engine: str = "rc"

    @property
    def short(self) -> str:
        """The first :data:`SHORT_DIGITS` hex digits of :attr:`digest`."""
        return self.digest[:SHORT_DIGITS]

    @property
    def label(self) -> str:
        """The printable form, ``world v1 · 3f2a9c1b`` (``EnergyPlus 25.2 world v1 · ...``)."""
        engine = (
            "" if self.engine == "rc" else self.engine.replace("energyplus", "EnergyPlus") + " "
        )
        return f"{engine}world v{self.world_version} · {self.short}"

    def __str__(self) -> str:
        return self.label

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the fields, plus ``label`` for people reading the file."""
        return {
            "label": self.label,
            "digest": self.digest,
            "world_version": self.world_version,
            "kernel_version": self.kernel_version,
            "building_sha256": self.building_sha256,
            "sizing_sha256": self.sizing_sha256,
            "weather_sha256": self.weather_sha256,
            # the RC world's records never carried it: only another engine says so
            **({} if self.engine == "rc" else {"engine": self.engine}),
        }


class WorldMismatchWarning(UserWarning):
    """A file made in another world (or recording none) is loaded into this one.

    Make it an error with ``warnings.simplefilter("error", WorldMismatchWarning)``.
    """


def warn_if_other_world(
    recorded: Mapping[str, Any] | None,
    current: WorldFingerprint,
    what: str,
    fix: str,
    *,
    missing_ok: bool = False,
) -> bool:
    """Warn (:class:`WorldMismatchWarning`) unless ``recorded`` is ``current``'s record.

    Args:
        recorded: a file's ``world`` record (:meth:`WorldFingerprint.to_dict`), or None.
        current: the world it is used in.
        what: the file, for the message (``"dataset x.npz"``).
        fix: what to do about it (``"collect it again with ..."``).
        missing_ok: no warning when ``recorded`` is None (files made before World v1 that are
            known to be of this world, such as the shipped policies and prior).

    Returns:
        True when ``recorded`` is ``current``'s world.
    """
    digest = recorded.get("digest") if isinstance(recorded, Mapping) else None
    if digest == current.digest:
        return True
    if recorded is None and missing_ok:
        return False
    found = (
        f"was made in {recorded.get('label', str(digest)[:SHORT_DIGITS])}"
        if isinstance(recorded, Mapping) and digest
        else "records no world fingerprint (made before World v1)"
    )
    warnings.warn(
        f"{what} {found}, this is {current.label}: its numbers come from other dynamics; {fix}",
        WorldMismatchWarning,
        stacklevel=3,
    )
    return False


def world_from_hashes(
    building_sha256: str,
    sizing_sha256: str,
    weather_sha256: str,
    *,
    world_version: int | None = None,
    kernel_version: int | None = None,
) -> WorldFingerprint:
    """The fingerprint of a world given the sha256 of each of its files.

    :func:`world_fingerprint` hashes files on disk; this takes hashes from anywhere (e.g. the
    files at an old git revision, ``leaderboard.stamp_world``). The versions default to
    today's :data:`WORLD_VERSION` and :data:`KERNEL_VERSION`.
    """
    world_version = WORLD_VERSION if world_version is None else world_version
    kernel_version = KERNEL_VERSION if kernel_version is None else kernel_version
    parts = {
        "world_version": int(world_version),
        "kernel_version": int(kernel_version),
        "building": building_sha256,
        "sizing": sizing_sha256,
        "weather": weather_sha256,
    }
    digest = hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest()
    return WorldFingerprint(
        int(world_version),
        int(kernel_version),
        building_sha256,
        sizing_sha256,
        weather_sha256,
        digest,
    )


def city_weather_file(city: str) -> Path:
    """The shipped weather file of a city key (case, spaces, dots, dashes ignored).

    Raises:
        ValueError: not a shipped city (the message lists them).
    """
    if not isinstance(city, str):
        raise TypeError(f"city must be a city key string, got {type(city).__name__}")
    norm = _normalise(city)
    for key in CITIES:
        if _normalise(key) == norm:
            return DATA_DIR / f"{key}.npz"
    raise ValueError(f"unknown city {city!r}; valid keys: {', '.join(CITIES)}")


def world_fingerprint(
    city: str = "Pittsburgh",
    *,
    weather: str | os.PathLike[str] | None = None,
    building: str | os.PathLike[str] | None = None,
) -> WorldFingerprint:
    """The fingerprint of the world a ``FiveZoneEnv(city, weather=, building=)`` simulates.

    Each file is hashed once per process while its size and modification time stay the same.

    Args:
        city: a shipped weather city (ignored when ``weather`` is given).
        weather: an EPW file the env reads instead of the city's shipped weather.
        building: a building data file instead of the shipped ``five_zone.toml``.

    Raises:
        ValueError: an unknown city.
        FileNotFoundError: a weather or building file that does not exist.
    """
    weather_file = city_weather_file(city) if weather is None else Path(weather)
    building_file = DEFAULT_BUILDING if building is None else Path(building)
    weather_sha = file_sha256(weather_file, "weather")  # first: a missing file is named
    sizing = SITE_SIZING
    if weather is not None:  # an EPW of a site outside the table: EnergyPlus's own sizing
        from envs.weather import epw_site_key

        site = epw_site_key(weather_file)
        sizing = SITE_SIZING if site is None else sizing_file(site, weather_file)
    return world_from_hashes(
        file_sha256(building_file, "building"),
        file_sha256(sizing, "sizing table"),
        weather_sha,
    )


def world_of(env_id: str, env_kwargs: Mapping[str, Any] | None = None) -> WorldFingerprint:
    """The world of a registered env id made with ``env_kwargs`` (``gymnasium.make`` keywords).

    Raises:
        ValueError: ``env_id`` is not registered (``import envs`` registers the ids).
    """
    import gymnasium as gym

    try:
        spec = gym.spec(env_id)
    except gym.error.Error as error:
        raise ValueError(f"{env_id!r} is not a registered env id ({error})") from None
    kwargs = {**spec.kwargs, **(env_kwargs or {})}
    if spec.entry_point == ENERGYPLUS_ENTRY_POINT:
        from envs.energyplus.env import energyplus_world

        return energyplus_world(
            str(kwargs.get("city", "Pittsburgh")), weather=kwargs.get("weather")
        )
    return world_fingerprint(
        str(kwargs.get("city", "Pittsburgh")),
        weather=kwargs.get("weather"),
        building=kwargs.get("building"),
    )


def file_sha256(path: str | os.PathLike[str], what: str = "file") -> str:
    """sha256 of a file's bytes (cached while its size and modification time stay the same)."""
    p = Path(path).resolve()
    try:
        stat = p.stat()
    except FileNotFoundError:
        raise FileNotFoundError(f"{what} file {path} not found") from None
    return _hash_file(str(p), stat.st_size, stat.st_mtime_ns)


@lru_cache(maxsize=256)
def _hash_file(path: str, size: int, mtime_ns: int) -> str:
    del size, mtime_ns  # the cache key: a rewritten file is hashed again
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _normalise(key: str) -> str:
    return re.sub(r"[\s_.\-]", "", key).lower()  # as envs.weather.load_city
