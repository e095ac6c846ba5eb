"""The rules of the world for skills: a skill sees only what a real robot gives it.

The skill modules (the leaves, their base, base motion, the planners, observation) may use the
`drivers.interfaces` devices, SLAM's estimates, the camera frames, the memory, the localizer and the configuration;
never the simulator or its ground truth, which belong to the simulated perception models and to scoring. This is
checked on the source: no import of the simulator or the simulated models, and no attribute that reaches into the
simulator (``ground_truth``, ``true_*``, the devices' private ``_sim``). The simulator session, its perception, the
ROS 2 session (which builds the simulated models from the sim node's perception sidecar for ``--models sim``, and
never touches a simulator) and the benchmarks (which score with the ground truth) are not skills.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
NOT_SKILLS = {"skills/session.py", "skills/perception.py", "skills/ros2_session.py"}
FORBIDDEN_MODULES = ("drivers.sim", "memory.localizer.sim_models", "memory.synthetic", "dream_bt.testing")


def skill_modules() -> list[Path]:
    paths = sorted((ROOT / "skills").rglob("*.py"))
    return [
        p
        for p in paths
        if str(p.relative_to(ROOT)) not in NOT_SKILLS and "bench" not in p.relative_to(ROOT / "skills").parts
    ]


def violations(path: Path) -> list[str]:
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module:
            names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        line = getattr(node, "lineno", 0)
        for name in names:
            if name.startswith(FORBIDDEN_MODULES):
                found.append(f"{path.relative_to(ROOT)}:{line}: imports {name}")
        if isinstance(node, ast.Attribute) and (
            node.attr == "ground_truth" or node.attr.startswith("true_") or node.attr == "_sim"
        ):
            found.append(f"{path.relative_to(ROOT)}:{node.lineno}: reads .{node.attr}")
    return found


def test_the_checker_sees_what_it_forbids(tmp_path: Path) -> None:
    bad = tmp_path / "bad.py"
    bad.write_text("from drivers.sim.simulator import Simulator\nx = robot.base._sim.ground_truth.base_pose()\n")
    bad_relative = ROOT / "skills" / "_rules_probe.py"
    try:
        bad_relative.write_text(bad.read_text())
        assert len(violations(bad_relative)) == 4  # the module, the name in it, _sim, ground_truth
    finally:
        bad_relative.unlink()


def test_no_skill_module_reaches_into_the_simulator() -> None:
    modules = skill_modules()
    assert any(p.name == "localize.py" for p in modules) and any(p.name == "base_motion.py" for p in modules)
    found = [v for p in modules for v in violations(p)]
    assert found == [], "\n".join(found)


def test_leaves_receive_only_what_a_robot_backend_gives() -> None:
    from skills.leaf import SkillLeaf
    from skills.nodes import LEAF_CLASSES

    allowed = {"robot", "memory", "localizer", "config"}
    for cls in LEAF_CLASSES:
        assert issubclass(cls, SkillLeaf), cls
        assert set(cls.RESOURCES) <= allowed, cls
