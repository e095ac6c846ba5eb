"""One reader for every YAML file a user writes: line numbers, and hostile input refused before composing."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
import yaml

from dream_bt.app.config import ConfigError, load_config
from dream_bt.errors import TreeFileError
from dream_bt.mocking import load_mock_rules
from dream_bt.userfile import UserFileError, compose_yaml, load_yaml_file, node_line, node_value

BOMB = "a: &a [x, x]\nb: &b [*a, *a]\nc: [*b, *b]\n"


def test_errors_are_value_errors_of_one_paragraph_with_path_and_line() -> None:
    error = UserFileError("expected a number", Path("scene.yaml"), 7)
    assert isinstance(error, ValueError)
    assert str(error) == "scene.yaml:7: expected a number"
    assert str(UserFileError("no such file", Path("x.yaml"))) == "x.yaml: no such file"
    assert issubclass(TreeFileError, UserFileError) and issubclass(ConfigError, UserFileError)


def test_nodes_keep_their_lines_and_values() -> None:
    root = compose_yaml("a: 1\nb:\n  - x\n  - {c: true}\n", "f.yaml")
    assert isinstance(root, yaml.MappingNode)
    (_, a), (_, b) = root.value
    assert node_line(a) == 1 and node_line(b.value[1]) == 4
    assert node_value(root) == {"a": 1, "b": ["x", {"c": True}]}
    assert compose_yaml("", "f.yaml") is None


@pytest.mark.parametrize(
    ("text", "line", "words"),
    [
        (BOMB, 1, "anchors and aliases are not allowed"),
        ("a:\n  b: " + "[" * 300 + "]" * 300 + "\n", 2, "nested more than 256 levels"),
        ("a:\n" + "".join("  " * i + "- \n" for i in range(1, 400)), 257, "nested more than 256 levels"),
        ("a: " + "x" * 70000 + "\n", 1, "a value of 70000 characters"),
        ("a: [1\nb: 2\n", 2, "malformed YAML"),
    ],
)
def test_hostile_and_malformed_text_is_refused_at_its_line(text: str, line: int, words: str) -> None:
    with pytest.raises(UserFileError) as info:
        compose_yaml(text, "evil.yaml")
    assert (info.value.line, words in info.value.message) == (line, True), str(info.value)
    assert str(info.value).startswith(f"evil.yaml:{line}: ")


def test_deep_flow_nesting_is_refused_in_milliseconds() -> None:
    # PyYAML's pure-Python scanner takes seconds here (it looks ahead over every open bracket); the reader
    # scans with libyaml, whose own depth limit it reports in the same words.
    deep = "trees:\n  T: " + "[" * 3000 + "]" * 3000 + "\n"
    start = time.monotonic()
    with pytest.raises(UserFileError, match="nested more than 256 levels"):
        compose_yaml(deep, "evil.yaml")
    assert time.monotonic() - start < 0.5


def test_files_that_cannot_be_read_are_named(tmp_path: Path) -> None:
    with pytest.raises(UserFileError, match="no such rule file"):
        load_yaml_file(tmp_path / "none.yaml", "rule file")
    latin = tmp_path / "latin.yaml"
    latin.write_bytes(b"a: 1\nb: caf\xe9\n")
    with pytest.raises(UserFileError) as info:
        load_yaml_file(latin, "rule file")
    assert str(info.value) == f"{latin}:2: the rule file is not UTF-8 text"


def test_mock_rules_name_the_line_of_the_rule_at_fault(tmp_path: Path) -> None:
    rules = tmp_path / "rules.yaml"
    rules.write_text("rules:\n  - {type: Navigate, with: AlwaysSuccess}\n\n  - {name: x, with: Sleep}\n")
    with pytest.raises(TreeFileError) as info:
        load_mock_rules(rules)
    assert str(info.value) == f"{rules}:4: rule 2: 'with' must be one of ScriptedStatus, AlwaysSuccess, AlwaysFailure"
    rules.write_text("- {type: Navigate, with: AlwaysSuccess}\n- &p {name: x, with: ScriptedStatus, pattern: S}\n")
    with pytest.raises(TreeFileError, match=r"rules.yaml:2: YAML anchors and aliases are not allowed"):
        load_mock_rules(rules)


def test_the_configuration_is_read_by_the_same_reader(tmp_path: Path) -> None:
    config = tmp_path / "c.yaml"
    config.write_text("runner:\n  rate_hz: " + "[" * 300 + "]" * 300 + "\n")
    with pytest.raises(ConfigError, match=r"c.yaml:2: nested more than 256 levels"):
        load_config(config)
