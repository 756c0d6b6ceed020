"""Bounded YAML: aliases, size and encoding are refused with one line naming the fix."""

from __future__ import annotations

import pytest

from agents.yaml_data import MAX_YAML_BYTES, YAMLDataError, load_yaml_data, load_yaml_file


def test_plain_data_loads_and_no_object_is_built() -> None:
    assert load_yaml_data("a: [1, 2.5, x]\nb: {c: .nan}\n", "f")["a"] == [1, 2.5, "x"]
    with pytest.raises(YAMLDataError, match="f: not valid YAML"):
        load_yaml_data("!!python/object/apply:os.system ['true']", "f")


BOMB = "a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
    f"{b}: &{b} [*{a}, *{a}, *{a}, *{a}, *{a}, *{a}, *{a}, *{a}, *{a}]\n"
    for a, b in zip("abcdefgh", "bcdefghi", strict=True)
)


@pytest.mark.parametrize(
    "text", [BOMB, "base: &b {x: 1}\nother:\n  <<: *b\n  y: 2\n", "a: &a 1\nb: *a\n"]
)
def test_aliases_are_refused_before_they_expand(text: str) -> None:
    with pytest.raises(YAMLDataError, match=r"alias \*\w: aliases .* write the value out") as e:
        load_yaml_data(text, "suite.yaml")
    assert "\n" not in str(e.value)


def test_size_and_encoding(tmp_path) -> None:
    big = tmp_path / "big.yaml"
    big.write_text("# " + "x" * MAX_YAML_BYTES + "\n")
    with pytest.raises(YAMLDataError, match="big.yaml: larger than 1,000,000 bytes"):
        load_yaml_file(big)
    with pytest.raises(YAMLDataError, match="larger than"):
        load_yaml_data(big.read_text(), "big")
    binary = tmp_path / "bin.yaml"
    binary.write_bytes(b"name: x\n\xff\xfe\x00\x01")
    with pytest.raises(YAMLDataError, match="bin.yaml: not UTF-8 text .*give a YAML text file"):
        load_yaml_file(binary)
