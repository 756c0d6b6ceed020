"""Command-line options generated from frozen config dataclasses (the CleanRL habit).

One ``--flag`` per field; the type, default and choices come from the annotation, and the help
text from the docstring written under the field (``field(metadata={"help": ...})`` overrides
it). Supported field types: ``bool`` (``--x/--no-x``), ``int``, ``float``, ``str``,
``Literal[...]`` (choices), ``X | None`` and ``tuple[X, ...]`` (several values).
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import functools
import inspect
import textwrap
import types
import typing
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any, Literal, TypeVar

if TYPE_CHECKING:
    from _typeshed import DataclassInstance

__all__ = ["add_dataclass_arguments", "dataclass_from_args", "field_docs", "parse_options"]

T = TypeVar("T", bound="DataclassInstance")
_TRUE = {"1", "true", "yes", "on"}
_FALSE = {"0", "false", "no", "off"}


@functools.cache
def field_docs(cls: type) -> dict[str, str]:
    """The docstring under each field of dataclass ``cls`` and of the dataclasses it inherits
    from (a subclass's own wins; metadata ``help`` wins over both)."""
    docs: dict[str, str] = {}
    for klass in reversed(cls.__mro__):
        if dataclasses.is_dataclass(klass):
            docs.update(_own_field_docs(klass))
    for f in dataclasses.fields(cls):
        if "help" in f.metadata:
            docs[f.name] = str(f.metadata["help"])
    return docs


def _own_field_docs(cls: type) -> dict[str, str]:
    """The docstrings under the fields a class body itself declares."""
    docs: dict[str, str] = {}
    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
    except (OSError, TypeError, SyntaxError):
        tree = None
    body = tree.body[0].body if tree and isinstance(tree.body[0], ast.ClassDef) else []
    for node, following in zip(body, body[1:], strict=False):
        if (
            isinstance(node, ast.AnnAssign)
            and isinstance(node.target, ast.Name)
            and isinstance(following, ast.Expr)
            and isinstance(following.value, ast.Constant)
            and isinstance(following.value.value, str)
        ):
            docs[node.target.id] = " ".join(following.value.value.split())
    return docs


def _base_type(annotation: Any) -> tuple[Any, bool, bool]:
    """``(inner type, optional, repeated)`` of a field annotation."""
    optional = False
    origin = typing.get_origin(annotation)
    if origin in (types.UnionType, typing.Union):
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        optional = len(args) < len(typing.get_args(annotation))
        annotation = args[0]
        origin = typing.get_origin(annotation)
    if origin is tuple:
        return typing.get_args(annotation)[0], optional, True
    return annotation, optional, False


def _converter(kind: Any) -> tuple[Any, list[Any] | None]:
    """``(argparse type, choices)`` for an inner type."""
    if typing.get_origin(kind) is Literal:
        choices = list(typing.get_args(kind))
        return type(choices[0]), choices
    if kind in (int, float, str):
        return kind, None
    raise TypeError(
        f"config fields of type {kind!r} are not supported on the command line; "
        f"use bool, int, float, str, Literal, X | None or tuple[X, ...]"
    )


def add_dataclass_arguments(
    parser: argparse.ArgumentParser | argparse._ArgumentGroup, cls: type
) -> None:
    """Add one ``--field-name`` option per field of dataclass ``cls``."""
    hints = typing.get_type_hints(cls)
    docs = field_docs(cls)
    for f in dataclasses.fields(cls):
        flag = "--" + f.name.replace("_", "-")
        kind, optional, repeated = _base_type(hints[f.name])
        if f.default is not dataclasses.MISSING:
            default = f.default
        elif f.default_factory is not dataclasses.MISSING:
            default = f.default_factory()
        else:
            raise TypeError(
                f"{cls.__name__}.{f.name} has no default; give every field of a config "
                f"dataclass a default (its command-line option is optional)"
            )
        doc = docs.get(f.name, "")
        if default not in (None, (), "") and "(default" not in doc:
            doc = f"{doc} (default: {_show(default)})".strip()
        if kind is bool:
            parser.add_argument(
                flag, dest=f.name, action=argparse.BooleanOptionalAction, default=default, help=doc
            )
            continue
        convert, choices = _converter(kind)
        parser.add_argument(
            flag,
            dest=f.name,
            type=convert,
            choices=choices,
            default=default,
            nargs="*" if repeated else None,
            metavar=None if choices else f.name.upper(),
            help=doc,
        )


def _show(value: Any) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, tuple):
        return " ".join(str(v) for v in value)
    return str(value)


def dataclass_from_args(cls: type[T], namespace: argparse.Namespace) -> T:
    """Build ``cls`` from the namespace filled by :func:`add_dataclass_arguments`."""
    hints = typing.get_type_hints(cls)
    values = {}
    for f in dataclasses.fields(cls):
        value = getattr(namespace, f.name)
        if _base_type(hints[f.name])[2] and value is not None:
            value = tuple(value)
        values[f.name] = value
    return cls(**values)


def parse_options(cls: type[T], options: Iterable[str]) -> T:
    """Build ``cls`` from ``KEY=VALUE`` strings (the ``-O`` option); unset fields keep defaults.

    Raises:
        ValueError: a malformed item, an unknown key (the message lists the valid ones) or a
            value of the wrong type.
    """
    hints = typing.get_type_hints(cls)
    names = [f.name for f in dataclasses.fields(cls)]
    values: dict[str, Any] = {}
    for item in options:
        key, sep, text = item.partition("=")
        key = key.strip().replace("-", "_")
        if not sep:
            raise ValueError(f"agent option {item!r} is not KEY=VALUE")
        if key not in names:
            valid = ", ".join(names) or "none (this agent has no options)"
            raise ValueError(f"unknown agent option {key!r} for {cls.__name__}; valid: {valid}")
        values[key] = _parse_value(hints[key], text.strip(), key)
    return cls(**values)


def _parse_value(annotation: Any, text: str, key: str) -> Any:
    kind, optional, repeated = _base_type(annotation)
    if optional and text.lower() in ("", "none"):
        return None
    if repeated:
        return tuple(_parse_value(kind, t.strip(), key) for t in text.split(",") if t.strip())
    if kind is bool:
        if text.lower() in _TRUE | _FALSE:
            return text.lower() in _TRUE
        raise ValueError(f"option {key} takes true or false, got {text!r}")
    convert, choices = _converter(kind)
    try:
        value = convert(text)
    except ValueError:
        raise ValueError(f"option {key} takes a {convert.__name__}, got {text!r}") from None
    if choices and value not in choices:
        raise ValueError(f"option {key} takes one of {choices}, got {text!r}")
    return value
