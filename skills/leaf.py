"""The skills' leaf base: `dream_bt.nodes.action_node.ActionNode` with the robot, the memory and the parameters.

Every skill leaf (Localize, LookAround, Explore, Navigate, Reacquire, Pickup, Place) derives from `SkillLeaf`:

* it receives at setup only what a real robot gives: ``robot`` (`drivers.interfaces.Robot`), ``memory``
  (`memory.spatial_memory.SpatialMemory`), ``localizer`` (`memory.localizer.pipeline.HybridLocalizer`) and
  ``config`` (the whole configuration; the leaves read its ``navigation`` and ``manipulation`` sections);
* a parameter port has the name of its configuration key (``docking_distance``, ``horizon_waypoints``...): the
  value written in the tree wins, otherwise the configuration's, whose defaults are the paper's
  (:meth:`SkillLeaf.param`); :func:`config_port` declares such a port with the configuration's default, so the
  default is written once;
* a `DriverError` raised by a device inside a hook fails the leaf with a reason (a `CollisionStop` is
  ``blocked``, any other ``device``), the device having already stopped itself.
"""

from __future__ import annotations

from typing import Any, ClassVar

from py_trees.ports import PortInformation

from dream_bt.errors import TreeRuntimeError
from dream_bt.nodes.action_node import ERROR_CODE_PORT, ActionNode, LeafFailure, error_code_port
from drivers.interfaces import CollisionStop, DriverError, Robot
from skills.config import ManipulationConfig, NavigationConfig
from skills.target import Target

_SECTIONS: dict[str, type] = {"navigation": NavigationConfig, "manipulation": ManipulationConfig}


def config_port(section: str, key: str, description: str) -> PortInformation:
    """An input port named after a configuration key, with the configuration's default.

    Args:
        section: "navigation" or "manipulation".
        key: the key in that section (`skills.config`).
        description: what the port means (units included).
    """
    default = getattr(_SECTIONS[section](), key)
    return PortInformation(data_type=type(default), default_value=default, description=description)


def query_port(description: str = "what to find, as the user said it") -> PortInformation:
    """The ``query`` input port."""
    return PortInformation(data_type=str, description=description, required=True)


def target_port(description: str, required: bool = True) -> PortInformation:
    """A ``target`` port of type `Target`."""
    return PortInformation(data_type=Target, description=description, required=required)


def watched_target_ports(found: str) -> dict[str, PortInformation]:
    """The ports of a search that watches its frames for the query (`skills.observe.FrameWatch`): an optional
    in/out ``target`` (in: a previous target, whose rejected places are passed over; out: what was `found`) and
    the radius of a rejected place. Name ``target`` in the leaf's ``INOUT_PORTS``."""
    return {
        "target": target_port(
            f"in: a previous target of the query, whose rejected places are passed over; out: {found}",
            required=False,
        ),
        "stale_distance": config_port("navigation", "stale_distance", "radius of a rejected place (m)"),
    }


class SkillLeaf(ActionNode):
    """A skill leaf: the robot's devices, the memory, the localizer and the configuration at setup."""

    RESOURCES: ClassVar[tuple[str, ...]] = ("robot", "memory", "localizer")
    OUTPUT_PORTS: dict[str, PortInformation] = {ERROR_CODE_PORT: error_code_port()}
    #: Which configuration section the leaf's parameter ports belong to.
    CONFIG_SECTION: ClassVar[str] = "navigation"

    @property
    def robot(self) -> Robot:
        """The robot's devices."""
        robot: Robot = self.resource("robot")
        return robot

    @property
    def memory(self) -> Any:
        """The spatio-semantic memory."""
        return self.resource("memory")

    @property
    def localizer(self) -> Any:
        """The hybrid localizer."""
        return self.resource("localizer")

    def section(self, name: str | None = None) -> Any:
        """A configuration section (the defaults when the run has no configuration)."""
        name = name or self.CONFIG_SECTION
        config = self.resources.get("config")
        value = getattr(config, name, None) if config is not None else None
        return value if value is not None else _SECTIONS[name]()

    @property
    def navigation(self) -> NavigationConfig:
        """The navigation section of the configuration, with this node's parameter ports applied."""
        return self._with_ports(self.section("navigation"))

    @property
    def manipulation(self) -> ManipulationConfig:
        """The manipulation section of the configuration, with this node's parameter ports applied."""
        return self._with_ports(self.section("manipulation"))

    def param(self, key: str) -> Any:
        """A parameter: the port's value when the tree sets it, else the configuration's."""
        if self.port_given(key):
            return self.read(key)
        return getattr(self.section(), key)

    def now(self) -> float:
        """Robot time (s)."""
        return float(self.robot.clock.now())

    def prior_target(self, query: str) -> Target | None:
        """The target already in the ``target`` port when it is one for `query` (None: the port is not set, holds
        nothing yet, or holds another object's target)."""
        if not self.port_given("target"):
            return None
        try:
            prior = self.read("target")
        except TreeRuntimeError:  # nothing there yet
            return None
        return prior if isinstance(prior, Target) and prior.query in ("", query) else None

    def rejected_places(self, query: str) -> tuple[tuple[float, float], ...]:
        """The rejected places (where it was judged gone) of `prior_target`, if any."""
        prior = self.prior_target(query)
        return prior.rejected if prior is not None else ()

    def _with_ports(self, section: Any) -> Any:
        import dataclasses

        changes = {
            f.name: self.read(f.name)
            for f in dataclasses.fields(section)
            if f.name in self.INPUT_PORTS and self.port_given(f.name)
        }
        return dataclasses.replace(section, **changes) if changes else section

    def failure_from(self, error: Exception) -> LeafFailure | None:
        """A device error is a reasoned failure: a contact is ``blocked``, anything else ``device``."""
        if isinstance(error, DriverError):
            reason = "blocked" if isinstance(error, CollisionStop) else "device"
            return LeafFailure(reason, f"{error.device}: {error.reason}")
        return None


__all__ = ["SkillLeaf", "config_port", "query_port", "target_port"]
