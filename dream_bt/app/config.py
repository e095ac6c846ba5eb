"""One configuration file for the whole system, with the DREAM paper's values as defaults.

The file is YAML with one section per part; every key is optional and every unknown key is an error::

    runner:     {rate_hz: 10.0, max_time_s: 900.0}
    memory:     {voxel_size: 0.05, tau_trans: 0.1, l_mc: 500, ...}     # memory.config.MemoryConfig
    localizer:  {retrieval_threshold: 0.05, detector_threshold: 0.15, siglip_path: ..., ...}
                                                                       # memory.localizer.config.LocalizerConfig
    navigation: {docking_distance: 0.85, horizon_waypoints: 16, ...}   # skills.config.NavigationConfig
    manipulation: {pregrasp_offset: 0.25, gripper_step: 0.005, ...}    # skills.config.ManipulationConfig

``dream-bt config`` prints every value with its default; ``dream-bt config --check FILE`` validates a file.
The file is read by :mod:`dream_bt.userfile`, as every file a user writes (line numbers, no anchors).

Gathering every room's section is the composition root's job, so this module lives in ``dream_bt.app``. Its
imports are the rooms' configuration modules only, which import no model library: importing it, or running
``dream-bt config``, does not load torch (tests/core/test_config.py checks it).
"""

from __future__ import annotations

import dataclasses
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from dream_bt.userfile import UserFileError, load_yaml_file, node_line, node_value
from memory.config import MemoryConfig
from memory.localizer.config import LocalizerConfig
from skills.config import ManipulationConfig, NavigationConfig


@dataclass(frozen=True)
class RunnerConfig:
    """How the runner ticks.

    Attributes:
        rate_hz: ticks per second of robot time.
        max_time_s: robot seconds before a run gives up (TIMEOUT).
    """

    rate_hz: float = 10.0
    max_time_s: float = 900.0


@dataclass(frozen=True)
class DreamConfig:
    """Every part's configuration."""

    runner: RunnerConfig = field(default_factory=RunnerConfig)
    memory: MemoryConfig = field(default_factory=MemoryConfig)
    localizer: LocalizerConfig = field(default_factory=LocalizerConfig)
    navigation: NavigationConfig = field(default_factory=NavigationConfig)
    manipulation: ManipulationConfig = field(default_factory=ManipulationConfig)

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """Plain values by section (tuples as lists), as the YAML file holds them."""
        out: dict[str, dict[str, Any]] = {}
        for section in dataclasses.fields(self):
            values = dataclasses.asdict(getattr(self, section.name))
            out[section.name] = {k: _plain(v) for k, v in values.items()}
        return out


def _plain(value: Any) -> Any:
    if isinstance(value, tuple):
        return list(value)
    if isinstance(value, Path):
        return str(value)
    return value


class ConfigError(UserFileError):
    """A configuration file that cannot be used: ``path:line: message``."""


def load_config(path: Path | None) -> DreamConfig:
    """The defaults, overridden by the file's values.

    Raises:
        ConfigError: a missing or malformed file, an unknown section or key, a value of the wrong type.
    """
    if path is None:
        return DreamConfig()
    try:
        root = load_yaml_file(path, "configuration file")
    except UserFileError as exc:
        raise ConfigError(exc.message, path, exc.line) from None
    if root is None:
        return DreamConfig()
    if not isinstance(root, yaml.MappingNode):
        raise ConfigError("a configuration file is a mapping of sections", path, node_line(root))
    sections = {f.name: f for f in dataclasses.fields(DreamConfig)}
    chosen: dict[str, Any] = {}
    for key_node, value_node in root.value:
        name = str(key_node.value)
        if name not in sections:
            expected = ", ".join(sections)
            raise ConfigError(f"unknown section '{name}'; expected one of {expected}", path, node_line(key_node))
        default = getattr(DreamConfig(), name)
        chosen[name] = _section(path, name, default, value_node)
    return DreamConfig(**chosen)


def _section(path: Path, name: str, default: Any, node: yaml.Node) -> Any:
    if not isinstance(node, yaml.MappingNode):
        raise ConfigError(f"section '{name}' must be a mapping of settings", path, node_line(node))
    hints = typing.get_type_hints(type(default))
    fields = {f.name for f in dataclasses.fields(default)}
    changes: dict[str, Any] = {}
    for key_node, value_node in node.value:
        key = str(key_node.value)
        if key not in fields:
            close = ", ".join(sorted(fields))
            raise ConfigError(f"'{key}' is not a setting of {name} (its settings: {close})", path, node_line(key_node))
        try:
            value = node_value(value_node, path)
            changes[key] = _coerce(value, hints[key])
        except (TypeError, ValueError) as exc:
            message = exc.message if isinstance(exc, UserFileError) else str(exc)
            raise ConfigError(f"{name}.{key}: {message}", path, node_line(value_node)) from None
    try:
        return dataclasses.replace(default, **changes)
    except ValueError as exc:
        raise ConfigError(f"section '{name}': {exc}", path, node_line(node)) from None


def _coerce(value: Any, hint: Any) -> Any:
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        options = [a for a in typing.get_args(hint) if a is not type(None)]
        if value is None:
            return None
        return _coerce(value, options[0])
    if origin is tuple:
        if not isinstance(value, list):
            raise TypeError(f"expected a list, not {value!r}")
        return tuple(_coerce(v, a) for v, a in zip(value, typing.get_args(hint), strict=True))
    if hint is bool:
        if not isinstance(value, bool):
            raise TypeError(f"expected true or false, not {value!r}")
        return value
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise TypeError(f"expected an integer, not {value!r}")
        return value
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise TypeError(f"expected a number, not {value!r}")
        return float(value)
    if hint is str:
        if not isinstance(value, str):
            raise TypeError(f"expected text, not {value!r}")
        return value
    if hint is Path:
        if not isinstance(value, str):
            raise TypeError(f"expected a path, not {value!r}")
        return Path(value)
    return value


def dump_config(config: DreamConfig) -> str:
    """The configuration as YAML."""
    return yaml.safe_dump(config.to_dict(), sort_keys=False)
