"""Read-only containers for the world's shared, cached data (buildings, schedules).

:class:`FrozenMap` is a read-only dict; :class:`Params` a frozen dataclass of typed parameters
that also reads as a read-only mapping of its fields. :func:`params_from` validates a TOML table
into one (unknown keys, missing keys and wrong types refused, in one line naming the key, the
table and the file) and :func:`replace_params` makes a validated, changed copy.
"""

from __future__ import annotations

import dataclasses
import typing
from collections.abc import Iterator, Mapping
from functools import cache
from pathlib import Path
from typing import Any, TypeVar, cast

__all__ = ["FrozenMap", "Params", "coerce_value", "field_types", "params_from", "replace_params"]

K = TypeVar("K")
V = TypeVar("V")


class FrozenMap(Mapping[K, V]):
    """A read-only, hashable, picklable dict (``types.MappingProxyType`` cannot be pickled)."""

    __slots__ = ("_data",)

    def __init__(self, data: Mapping[K, V] | None = None) -> None:
        self._data: dict[K, V] = dict(data or {})

    def __getitem__(self, key: K) -> V:
        return self._data[key]

    def __iter__(self) -> Iterator[K]:
        return iter(self._data)

    def __len__(self) -> int:
        return len(self._data)

    def __hash__(self) -> int:
        return hash(tuple(self._data.items()))

    def __repr__(self) -> str:
        return f"FrozenMap({self._data!r})"

    def __getstate__(self) -> dict[K, V]:
        return self._data

    def __setstate__(self, state: dict[K, V]) -> None:
        self._data = state


P = TypeVar("P", bound="Params")


class Params(Mapping[str, Any]):
    """A frozen dataclass of parameters that also reads as a read-only mapping of its fields.

    ``p["name"]`` is ``p.name``; ``p["name"] = x`` raises TypeError and ``p.name = x``
    ``dataclasses.FrozenInstanceError``. Build a changed copy with :func:`replace_params`.
    """

    def __getitem__(self, key: str) -> Any:
        if key not in field_types(type(self)):
            raise KeyError(key)
        return getattr(self, key)

    def __iter__(self) -> Iterator[str]:
        return iter(field_types(type(self)))

    def __len__(self) -> int:
        return len(field_types(type(self)))


@cache
def field_types(cls: type) -> dict[str, Any]:
    hints = typing.get_type_hints(cls)
    return {f.name: hints[f.name] for f in dataclasses.fields(cls)}


def coerce_value(value: Any, kind: Any, where: str) -> Any:
    """``value`` as the field type ``kind`` (float, int, bool, str or a tuple of one of them)."""
    if typing.get_origin(kind) is tuple:
        if not isinstance(value, list | tuple):
            raise TypeError(f"{where} must be a list, got {value!r}")
        item = typing.get_args(kind)[0]
        return tuple(coerce_value(v, item, where) for v in value)
    ok = {
        float: isinstance(value, int | float) and not isinstance(value, bool),
        int: isinstance(value, int) and not isinstance(value, bool),
        bool: isinstance(value, bool),
        str: isinstance(value, str),
    }[kind]
    if not ok:
        raise TypeError(f"{where} must be a {kind.__name__}, got {value!r}")
    return kind(value)


def params_from(cls: type[P], raw: Mapping[str, Any], section: str, source: str | Path) -> P:
    """Validate a table of a building file into the dataclass ``cls``.

    Args:
        cls: a :class:`Params` dataclass.
        raw: the table, name → value (TOML types: numbers, strings, booleans, lists).
        section: the table's name, for the messages (``"hvac"``, ``"zones[2]"``).
        source: the file (or function) the table came from, for the messages.

    Raises:
        ValueError: a key ``cls`` does not know, or a required key missing.
        TypeError: a value of the wrong type.
    """
    types_ = field_types(cls)
    for key in raw:
        if key not in types_:
            raise ValueError(
                f"unknown key {key!r} in [{section}] of {source}; known keys: {', '.join(types_)}"
            )
    required = [f.name for f in dataclasses.fields(cast(Any, cls)) if _is_required(f)]
    missing = [k for k in required if k not in raw]
    if missing:
        raise ValueError(
            f"[{section}] of {source} lacks {', '.join(missing)}; regenerate the file "
            "with `python -m envs.derive.derive_building`"
        )
    values = {
        k: coerce_value(v, types_[k], f"{k} in [{section}] of {source}") for k, v in raw.items()
    }
    return cls(**values)


def _is_required(f: dataclasses.Field[Any]) -> bool:
    return f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING


def replace_params(
    params: P, values: Mapping[str, Any], source: str | Path = "replace_params"
) -> P:
    """A copy of ``params`` with ``values`` replaced, validated as at load (the original is kept).

    Raises:
        ValueError: a key the dataclass does not know.
        TypeError: a value of the wrong type.
    """
    section = type(params).__name__.lower()
    return params_from(type(params), {**params, **values}, section, source)
