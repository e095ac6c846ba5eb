"""The built-in simulator: ray-cast RGB-D, a D435i depth model, a SLAM model, a human, and simple physics.

The main entry point is `Simulator` (see `drivers.sim.simulator`); scenes are YAML files (`drivers.sim.scene`,
format in docs/simulator.md). Import is light: Open3D and the robot model load when a `Simulator` is built.
"""

from typing import TYPE_CHECKING

from drivers.sim.scene import Scene, SceneError, list_scenes, load_scene

if TYPE_CHECKING:  # the real import is lazy (Open3D and Pinocchio load only when a simulator is built)
    from drivers.sim.simulator import GroundTruth, SimConfig, Simulator, make_sim

__all__ = ["GroundTruth", "Scene", "SceneError", "SimConfig", "Simulator", "list_scenes", "load_scene", "make_sim"]


def __getattr__(name: str) -> object:
    if name in ("Simulator", "SimConfig", "GroundTruth", "make_sim"):
        from drivers.sim import simulator

        return getattr(simulator, name)
    raise AttributeError(name)
