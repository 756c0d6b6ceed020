"""YAML a user hands us (suite files, hyperparameter files), read as bounded plain data.

``yaml.safe_load`` builds no Python objects, but it still expands aliases: a few hundred bytes
of nested ``&a [*a, *a, ...]`` become gigabytes (the "billion laughs"), and one alias reused
across a file makes every later edit of the original silently change the copies. These files
are short, hand-written lists of options, so :func:`load_yaml_data` refuses aliases (and the
``<<:`` merge keys built on them) and any file larger than :data:`MAX_YAML_BYTES`, and reads
only UTF-8 text. Every refusal is a :class:`YAMLDataError` (a ``ValueError``) of one line that
names the file and the fix.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

__all__ = ["MAX_YAML_BYTES", "YAMLDataError", "load_yaml_data", "load_yaml_file"]

MAX_YAML_BYTES = 1_000_000
"""The largest YAML file read (the shipped suites are under 10 kB)."""


class YAMLDataError(ValueError):
    """A YAML file refused: too large, not UTF-8, not YAML, or with an alias."""


class _NoAliasLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that stops at the first alias instead of expanding it."""

    def compose_node(self, parent: Any, index: Any) -> Any:
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise yaml.composer.ComposerError(
                None,
                None,
                f"found the alias *{event.anchor}: aliases (and '<<:' merges) are not "
                "read here; write the value out where it is used",
                event.start_mark,
            )
        return super().compose_node(parent, index)


def load_yaml_data(text: str, where: str) -> Any:
    """The plain data of the YAML ``text`` (``where`` names it in errors).

    Raises:
        YAMLDataError: too large, not YAML, or an alias.
    """
    if len(text.encode("utf-8", "surrogatepass")) > MAX_YAML_BYTES:
        raise YAMLDataError(
            f"{where}: larger than {MAX_YAML_BYTES:,} bytes; a suite or options file is a short "
            "list (split it into several files)"
        )
    try:
        return yaml.load(text, Loader=_NoAliasLoader)  # a SafeLoader: plain data only
    except yaml.YAMLError as error:
        one_line = " ".join(str(error).split())
        raise YAMLDataError(f"{where}: not valid YAML here: {one_line}") from None


def load_yaml_file(path: str | Path) -> Any:
    """:func:`load_yaml_data` of the file at ``path``, checked to be UTF-8 text first.

    Raises:
        OSError: the file cannot be read.
        YAMLDataError: too large, not UTF-8 text, not YAML, or an alias.
    """
    file = Path(path)
    if file.stat().st_size > MAX_YAML_BYTES:
        raise YAMLDataError(
            f"{file.name}: larger than {MAX_YAML_BYTES:,} bytes; a suite or options file is a "
            "short list (split it into several files)"
        )
    try:
        text = file.read_bytes().decode("utf-8")
    except UnicodeDecodeError as error:
        raise YAMLDataError(
            f"{file.name}: not UTF-8 text (byte {error.start}); give a YAML text file"
        ) from None
    return load_yaml_data(text, file.name)
