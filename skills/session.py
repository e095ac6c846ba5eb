"""The simulator as the robot of a run: its devices, and the memory and localizer that perception feeds.

``dream-bt run`` builds a session for ``--backend sim`` and hands it to the tree and the runner:

* ``tree.setup(**session.resources())`` gives every leaf the robot (``drivers.interfaces.Robot``), the memory,
  the localizer and the configuration;
* ``Runner(step=session.step, on_stop=session.stop)`` advances the simulator one period before each tick,
  integrates the frames SLAM processed into the memory (perception beside the tree), and stops the base, the
  arm and the gripper when a run ends any other way than success.

The perception models are the simulated ones (docs/localizer.md); the text encoder is the real MiniLM.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import torch

from drivers.interfaces import Robot
from drivers.sim.recording import ReplayWriter
from drivers.sim.scene import HumanSpec, Scene
from drivers.sim.simulator import Simulator, make_sim
from memory.config import MemoryConfig
from memory.localizer.config import LocalizerConfig
from memory.localizer.minilm import MiniLMTextEncoder
from memory.localizer.pipeline import HybridLocalizer
from memory.localizer.sim_models import RenderedFrames, SimDetector, SimImageEncoder, SimSegmenter, SimVerifier
from memory.spatial_memory import SpatialMemory
from skills.backend import draw_session_maps, stop_devices
from skills.bench.tour import instance_labels
from skills.perception import SimPerception


def _stuff_ids(sim: Simulator) -> list[int]:
    """The instance ids of the floor, the walls and the furniture (what a segmenter prompt should not pick)."""
    return [i for i, inst in sim.world.instances.items() if inst.kind in ("floor", "wall", "furniture")]


@dataclass
class SimSession:
    """A running simulator with its perception, memory and localizer (`skills.backend.Session`)."""

    sim: Simulator
    memory: SpatialMemory
    localizer: HybridLocalizer
    perception: SimPerception
    config: Any = None
    path: list[tuple[float, float, float]] = field(default_factory=list)
    """(robot time, x, y) of the base as SLAM estimated it, every step."""

    @classmethod
    def start(
        cls,
        scene: str | Path | Scene = "S1",
        seed: int = 0,
        memory_config: MemoryConfig | None = None,
        localizer_config: LocalizerConfig | None = None,
        config: Any = None,
        width: int = 640,
        height: int = 480,
        human: HumanSpec | None = None,
        record_dir: Path | None = None,
    ) -> SimSession:
        """Load a scene and set up perception.

        Args:
            scene: S1..S4, a scene file, or a loaded `drivers.sim.scene.Scene`.
            seed: the simulator's and the simulated models' seed.
            memory_config: the memory's parameters (its feature dimension becomes the encoder's).
            localizer_config: the localizer's parameters.
            config: the whole configuration, handed to the leaves as ``config``.
            width, height: the wrist camera's resolution.
            human: replaces the scene's human (e.g. ``HumanSpec(mode="never")``).
            record_dir: write the run as an RGB-D log in the replay layout here (``dream-bt replay`` reads it).

        Raises:
            SceneError: a malformed scene file (``path:line: ...``).
            ValueError: a start pose that collides, or other bad settings.
            ModelFolderError: the text encoder's model folder is missing.
        """
        # The memory's feature merge works in small chunks that stay in cache: torch's intra-op threads only add
        # contention there (4x slower on 2 busy cores), and the text encoder runs once per query.
        torch.set_num_threads(1)
        overrides: dict[str, Any] = {"width": width, "height": height}
        if human is not None:
            overrides["human"] = human
        sim = make_sim(scene, seed=seed, **overrides)
        text = MiniLMTextEncoder()
        frames = RenderedFrames(instance_labels(sim))
        encoder = SimImageEncoder(text, frames, seed=seed)
        memory = SpatialMemory(dataclasses.replace(memory_config or MemoryConfig(), feature_dim=encoder.dim))
        localizer = HybridLocalizer(
            memory,
            text,
            SimDetector(text, frames, seed=seed),
            SimVerifier(frames, text_encoder=text, seed=seed),
            localizer_config,
            segmenter=SimSegmenter(frames, stuff_ids=_stuff_ids(sim), seed=seed),
        )
        recorder = ReplayWriter(record_dir) if record_dir is not None else None
        return cls(sim, memory, localizer, SimPerception(sim, memory, encoder, frames, recorder), config)

    @property
    def robot(self) -> Robot:
        """The simulated robot's devices."""
        return self.sim.robot

    def resources(self) -> dict[str, Any]:
        """What the leaves receive in ``setup(**resources)``."""
        return {"robot": self.robot, "memory": self.memory, "localizer": self.localizer, "config": self.config}

    def step(self, dt: float) -> None:
        """Advance the simulator by one tick's period and integrate what SLAM processed."""
        self.sim.step(dt)
        self.perception.update()
        pose = self.robot.slam.base_pose()
        self.path.append((self.sim.time, float(pose.x), float(pose.y)))

    def end_tick(self) -> None:
        """Nothing: perception ran in the tick's thread, in :meth:`step` (`skills.backend.Session`)."""

    def stop(self, reason: str) -> None:
        """Stop every device that can move; one that fails to stop does not keep the others moving.

        Raises:
            RuntimeError: naming each device that failed to stop (after all were told to).
        """
        stop_devices(self.robot)

    def close(self) -> None:
        """Finish the RGB-D log, if one is written (its side files flushed: it replays as far as it got)."""
        if self.perception.recorder is not None:
            self.perception.recorder.close()

    def save_map(
        self,
        path: Path,
        dock_times: Sequence[float] = (),
        targets: Sequence[tuple[str, tuple[float, float]]] = (),
        query: str = "",
    ) -> bool:
        """Draw the memory's final maps with the robot's path (`skills.run_maps`) as a PNG.

        Args:
            path: the PNG to write.
            dock_times: robot times at which a Navigate leaf arrived (the docking points are the path there).
            targets: (label, (x, y)) of the targets to mark.
            query: the words whose semantic map is drawn.

        Returns:
            False when the memory is still empty (nothing is written).
        """
        return draw_session_maps(self.memory, self.path, self.localizer.text_encoder, path, dock_times, targets, query)

    def relocations(self) -> list[dict[str, Any]]:
        """What the simulated human moved, when, from where to where (for the run's summary, never for a skill)."""
        return [
            {
                "time_s": round(r.time, 1),
                "object": r.name,
                "description": f"{r.name} from {r.from_support} to {r.to_support} "
                f"({r.from_xyz[0]:.2f}, {r.from_xyz[1]:.2f}) -> ({r.to_xyz[0]:.2f}, {r.to_xyz[1]:.2f})",
            }
            for r in self.sim.human.relocations
        ]

    def summary(self) -> dict[str, Any]:
        """What the run's result records about the world and the memory."""
        return {
            "scene": self.sim.scene.name,
            "robot_time_s": round(self.sim.time, 3),
            "frames_integrated": self.perception.integrated,
            "voxels": len(self.memory),
            "memory_mb": round(self.memory.footprint_bytes() / 1e6, 1),
            "relocations": self.relocations(),
        }
