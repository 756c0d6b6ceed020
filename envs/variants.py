"""Variants of the five-zone building: "similar buildings elsewhere" for meta kernel learning.

CLUE learns its GP kernel on reference buildings before it sees the target building (paper,
Algorithm 1). Here a reference building is the shipped five-zone building with its thermal
parameters scattered: :func:`building_variant` writes a building data file whose
``[calibration]`` table (see :mod:`envs.calibrate` and ``envs.building``) holds, for each name
in :data:`VARIED_PARAMETERS` that :data:`envs.calibrate.PARAMETERS` knows,

* a multiplicative scale: the base building's value (1 where it has none) times a log-uniform
  factor in ``[1 / (1 + spread), 1 + spread]``;
* an additive ``*_offset``: the base value (0 where none) plus a uniform ``±spread ×``
  :data:`OFFSET_SPREAD_K` K;

each clipped to the bounds in ``PARAMETERS``. The varied parameters are the envelope (walls,
roof, ceiling, ground), the thermal mass (zone air and slab capacities, their coupling, the
radiant share reaching the slab, the interior walls), the windows, infiltration, solar gains
and the supply-air temperature offset (where the calibration still has one). The DX coil's
``dx_high_speed_eir_scale`` and any other calibration value keep the base building's value: the
variants share one HVAC plant.

Variants are deterministic per ``(seed, spread, base file)`` and cached: the file name carries
a hash of its content, so asking twice returns the same path without rewriting it::

    from envs import FiveZoneEnv
    from envs.variants import building_variant

    env = FiveZoneEnv(city="Chicago", building=building_variant(seed=3), period="jan")
"""

from __future__ import annotations

import dataclasses
import getpass
import hashlib
import os
import re
import tempfile
from pathlib import Path

import numpy as np

from envs.building import DEFAULT_BUILDING, Building, load_building, replace_params

__all__ = [
    "OFFSET_SPREAD_K",
    "VARIED_PARAMETERS",
    "building_variant",
    "default_variant_directory",
    "variant_building",
    "variant_calibration",
]

VARIED_PARAMETERS: tuple[str, ...] = (
    # envelope
    "wall_ua_scale",
    "roof_scale",
    "ceiling_scale",
    "ground_scale",
    # thermal mass
    "air_capacity_scale",
    "mass_capacity_scale",
    "mass_coupling_scale",
    "radiant_mass_scale",
    # windows, infiltration, solar, supply air
    "window_ua_scale",
    "infiltration_scale",
    "solar_scale",
    "supply_air_offset",
    "interior_scale",  # last, so adding it left the earlier draws of each seed unchanged
)
"""Calibration names a variant scatters, in draw order (one draw each, known or not)."""
OFFSET_SPREAD_K = 1.0
"""An ``*_offset`` moves by ``U(-1, 1) × spread × OFFSET_SPREAD_K`` K (±0.25 K by default)."""
_CALIBRATION_TABLE = re.compile(r"^\[calibration\][^\n]*\n(?:(?!\[)[^\n]*\n?)*", re.M)


def _check(seed: int, spread: float) -> None:
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    if not np.isfinite(spread) or spread < 0:
        raise ValueError(f"spread must be a finite number >= 0, got {spread!r}")


def variant_calibration(
    seed: int, spread: float = 0.25, base: str | Path = DEFAULT_BUILDING
) -> dict[str, float]:
    """The ``[calibration]`` table of variant ``seed`` (what :func:`building_variant` writes).

    Args:
        seed: the variant, an integer ≥ 0.
        spread: scales vary by factors in ``[1 / (1 + spread), 1 + spread]``; 0 gives the base.
        base: the building data file to vary.

    Returns:
        name → value, every name of :class:`envs.building.Calibration`: the base calibration
        with :data:`VARIED_PARAMETERS` replaced.
    """
    from envs.calibrate import PARAMETERS  # cheap, but keeps `import envs` free of it

    _check(seed, spread)
    base_calibration = load_building(Path(base)).calibration
    draws = np.random.default_rng(int(seed)).uniform(-1.0, 1.0, len(VARIED_PARAMETERS))
    varied: dict[str, float] = {}
    for name, u in zip(VARIED_PARAMETERS, draws, strict=True):
        if name not in PARAMETERS:
            continue
        low, high = PARAMETERS[name]
        if name.endswith("_offset"):
            value = base_calibration[name] + u * spread * OFFSET_SPREAD_K
        else:
            value = base_calibration[name] * (1.0 + spread) ** u
        varied[name] = float(np.clip(value, low, high))
    return dict(replace_params(base_calibration, varied, source=f"variant {seed} of {base}"))


def variant_building(
    seed: int, spread: float = 0.25, base: str | Path = DEFAULT_BUILDING
) -> Building:
    """Variant ``seed`` as a :class:`~envs.building.Building` (a new one; the cached base
    building is unchanged), without writing a file.

    Args:
        seed, spread, base: as for :func:`building_variant`.
    """
    building = load_building(Path(base))
    calibration = replace_params(
        building.calibration, variant_calibration(seed, spread, base), source=f"variant {seed}"
    )
    return dataclasses.replace(building, calibration=calibration)


def default_variant_directory() -> Path:
    """``<system temp>/clue-gym-<user>/building-variants``, where variants are cached."""
    try:
        user = getpass.getuser()
    except (KeyError, OSError):
        user = str(os.getuid()) if hasattr(os, "getuid") else "user"
    return Path(tempfile.gettempdir()) / f"clue-gym-{user}" / "building-variants"


def building_variant(
    seed: int,
    spread: float = 0.25,
    directory: str | Path | None = None,
    *,
    base: str | Path = DEFAULT_BUILDING,
) -> Path:
    """Write (or find) the building data file of variant ``seed`` and return its path.

    Args:
        seed: the variant, an integer ≥ 0; the same seed gives the same file.
        spread: scales vary by factors in ``[1 / (1 + spread), 1 + spread]``.
        directory: where to cache the file; default :func:`default_variant_directory`.
        base: the building data file to vary (default the shipped five-zone building).

    Returns:
        The path of a TOML building file, for ``FiveZoneEnv(building=...)``.

    Raises:
        ValueError: a negative or non-integer seed, or a negative spread.
        FileNotFoundError: ``base`` does not exist.
    """
    base = Path(base)
    calibration = variant_calibration(seed, spread, base)
    text = base.read_text()
    body = _CALIBRATION_TABLE.sub("", text).rstrip("\n") + "\n"
    digest = hashlib.sha256(text.encode()).hexdigest()
    lines = [
        "",
        f"[calibration]  # envs.variants.building_variant(seed={int(seed)}, spread={spread!r}) "
        f"of {base.name} (sha256 {digest})",
        *(f"{name} = {value!r}" for name, value in calibration.items()),
    ]
    content = body + "\n".join(lines) + "\n"
    folder = Path(directory) if directory is not None else default_variant_directory()
    name = f"{base.stem}_variant_{hashlib.sha256(content.encode()).hexdigest()[:16]}.toml"
    path = folder / name
    if not path.is_file() or path.read_text() != content:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{name}.", suffix=".tmp")
        with os.fdopen(fd, "w") as f:
            f.write(content)
        os.replace(tmp, path)  # atomic: parallel workers never see a half-written file
    return path
