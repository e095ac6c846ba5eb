"""`dream-bt bench localizer`: the hybrid localizer's ablation (DREAM Table III) on the simulator's scenes.

Protocol (after the paper's Sec. IV): for each scene S1..S4, a scripted tour (`skills.bench.tour`) builds a memory
from the wrist camera's frames with SLAM's poses, with the scenes' look-alike distractors beside their targets.
Query episodes (300 by default, 75 per scene) then name objects that exist in the scene and that the tour showed
(the paper queries only categories present in the reconstructed scene), sampled with a seeded generator, the same
number per scene. One localizer run per episode gives all three variants from its trace:

- retrieval: the best voxel's position;
- retrieval + detector: the first back-projected detection on the retrieved images (no verifier);
- full: the verified target (retrieval + detector + verifier).

Success: the returned point lies on the queried object: inside its true oriented box grown by `tolerance_m` on
every side. Points are compared in the camera frame of the image they come from (the map point is taken back
through that image's estimated pose and out through its true pose), so that SLAM drift, which the robot never
sees, is not scored as a localization error.

Every rate is reported as raw counts with its Wilson 95 % interval (`skills.bench.stats`); the table starts with
the command and seed that reproduce it.

Also run as `python -m skills.bench.localizer`.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from memory.localizer.config import LocalizerConfig
from memory.localizer.interfaces import Detector, ImageEncoder, TextEncoder, Verifier
from memory.localizer.pipeline import HybridLocalizer, LocalizationResult, LocalizationTrace, NotFound
from memory.localizer.sim_models import RenderedFrames, SimDetector, SimImageEncoder, SimVerifier, SimVerifierConfig
from skills.bench.stats import Rate
from skills.bench.tour import TourConfig, TourRecord, record_tour

SCENES = ("S1", "S2", "S3", "S4")
VARIANTS = ("retrieval", "detector", "full")
STAGES = ("retrieved", "detected", "verified")
"""What each stage let through: the best voxel reached the threshold; a detection was back-projected; the verifier
accepted one. Each implies the one before, whatever the models do."""
VERDICTS = ("accepted_on", "accepted_off", "rejected_on", "rejected_off")
"""The verifier's verdicts on candidates, by whether the candidate lay on the queried object (scored on truth)."""
ABSENT_QUERIES = ("pineapple", "scissors", "teddy bear", "laptop", "watermelon", "toothbrush")
"""Objects that no built-in scene holds, asked to check that the localizer answers "not found"."""


@dataclass(frozen=True)
class BenchConfig:
    """The ablation's parameters.

    Attributes:
        episodes: query episodes in all, split evenly over the scenes.
        seed: seed of the simulator runs, the simulated models and the query sampling.
        scenes: the scenes.
        tolerance_m: a point within this distance of the object's true box counts as on it.
        min_seen_pixels: an object is queryable when the tour showed at least this many of its pixels in all.
        absent_per_scene: "not found" checks per scene with objects that are not there.
        verifier: the simulated verifier's error model (false accepts grow with the label likeness).
        tour: the tour's parameters.
        localizer: the localizer's parameters.
    """

    episodes: int = 300
    seed: int = 0
    scenes: tuple[str, ...] = SCENES
    tolerance_m: float = 0.05
    min_seen_pixels: int = 150
    absent_per_scene: int = 3
    verifier: SimVerifierConfig = field(default_factory=SimVerifierConfig)
    tour: TourConfig = field(default_factory=TourConfig)
    localizer: LocalizerConfig = field(default_factory=LocalizerConfig)


@dataclass
class Episode:
    """One query: how each variant did, which stages let it through, and the verifier's verdicts.

    Attributes:
        scene, query: where and what was asked.
        ok: variant → the variant's point lay on the queried object.
        stages: stage → the stage let the query through (see `STAGES`).
        verdicts: verdict kind → how many candidates got it (see `VERDICTS`).
        images_tried: the images the localizer tried.
        caption: the verifier's caption of the result ("" if none).
    """

    scene: str
    query: str
    ok: dict[str, bool]
    stages: dict[str, bool]
    verdicts: dict[str, int]
    images_tried: list[int]
    caption: str


@dataclass
class BenchResult:
    """What the ablation measured."""

    episodes: list[Episode]
    absent: list[tuple[str, str, bool]]  # (scene, query, answered "not found")
    tours: dict[str, dict[str, Any]]
    seconds: float
    encoder: str

    def _of(self, scene: str | None) -> list[Episode]:
        return [e for e in self.episodes if scene is None or e.scene == scene]

    def success(self, variant: str, scene: str | None = None) -> Rate:
        """How many episodes (of a scene, or all) the variant got right."""
        eps = self._of(scene)
        return Rate(sum(e.ok[variant] for e in eps), len(eps))

    def passed(self, stage: str, scene: str | None = None) -> Rate:
        """How many episodes passed a stage of the pipeline."""
        eps = self._of(scene)
        return Rate(sum(e.stages[stage] for e in eps), len(eps))

    def verdicts(self) -> dict[str, int]:
        """The verifier's verdicts over every episode, by kind."""
        return {k: sum(e.verdicts[k] for e in self.episodes) for k in VERDICTS}

    def absent_rate(self) -> Rate:
        """How many absent-object queries were answered "not found"."""
        return Rate(sum(a[2] for a in self.absent), len(self.absent))

    def to_json(self) -> dict[str, Any]:
        """Counts, rates and Wilson 95 % intervals per variant (all and per scene), stages, verdicts, tours."""
        scenes = sorted({e.scene for e in self.episodes})
        return {
            "episodes": len(self.episodes),
            "success": {v: self.success(v).to_json() for v in VARIANTS},
            "per_scene": {s: {v: self.success(v, s).to_json() for v in VARIANTS} for s in scenes},
            "stages": {st: self.passed(st).to_json() for st in STAGES},
            "verdicts": self.verdicts(),
            "absent_not_found": self.absent_rate().to_json() if self.absent else None,
            "encoder": self.encoder,
            "tours": self.tours,
            "seconds": round(self.seconds, 1),
        }


@dataclass
class Models:
    """The models of one bench run (built per scene where they read the scene's rendered frames)."""

    name: str
    text: TextEncoder
    image: Callable[[RenderedFrames], ImageEncoder]
    detector: Callable[[RenderedFrames], Detector]
    verifier: Callable[[RenderedFrames], Verifier]


def simulated_models(seed: int, verifier: SimVerifierConfig | None = None) -> Models:
    """MiniLM text (real) + the simulated image encoder, detector and verifier (likeness from MiniLM)."""
    from memory.localizer.minilm import MiniLMTextEncoder

    text = MiniLMTextEncoder()
    return Models(
        "MiniLM text + simulated patches/detector/verifier",
        text,
        lambda fr: SimImageEncoder(text, fr, seed=seed),
        lambda fr: SimDetector(text, fr, seed=seed),
        lambda fr: SimVerifier(fr, verifier, text, seed=seed),
    )


def on_object(record: TourRecord, name: str, point: np.ndarray, image_id: int, tolerance: float) -> tuple[bool, float]:
    """Whether a map point from an image lies on the object (and its distance to the object's box)."""
    p = np.asarray(point, dtype=np.float64)
    if image_id >= 0 and image_id in record.true_poses:
        est = record.memory.get_image(image_id).pose
        p = (record.true_poses[image_id] @ np.linalg.inv(est) @ np.append(p, 1.0))[:3]
    pose = record.sim.ground_truth.object_pose(name)
    half = np.asarray(record.sim.scene.object(name).extents) / 2.0
    local = pose[:3, :3].T @ (p - pose[:3, 3])
    excess = np.maximum(np.abs(local) - half, 0.0)
    d = float(np.linalg.norm(excess))
    return d <= tolerance, d


def queryable(record: TourRecord, min_pixels: int) -> list[str]:
    """Objects of the scene that the tour showed enough of, in scene order."""
    from memory.localizer.sim_models import normalise_label

    names = [o.name for o in record.sim.scene.objects]
    return [n for n in names if record.seen_pixels.get(normalise_label(n), 0) >= min_pixels]


def score_episode(record: TourRecord, name: str, res: LocalizationResult | NotFound, cfg: BenchConfig) -> Episode:
    """Score one localizer run: each variant's point, the stages passed, and every verdict against the truth."""
    tr: LocalizationTrace = res.trace
    tol = cfg.tolerance_m
    ok = {v: False for v in VARIANTS}
    retrieved = tr.best_score is not None and tr.best_score >= cfg.localizer.retrieval_threshold
    if tr.best_position is not None and retrieved:
        ok["retrieval"] = on_object(record, name, tr.best_position, tr.best_image_id, tol)[0]
    first = tr.first_candidate
    if first is not None and first.position is not None:
        ok["detector"] = on_object(record, name, first.position, first.image_id, tol)[0]
    caption = ""
    if isinstance(res, LocalizationResult):
        ok["full"] = on_object(record, name, res.position, res.image_id, tol)[0]
        caption = res.caption
    verdicts = dict.fromkeys(VERDICTS, 0)
    for trial in tr.trials:
        for cand in trial.candidates:
            if cand.verdict is None or cand.position is None:
                continue
            on = on_object(record, name, cand.position, cand.image_id, tol)[0]
            verdicts[f"{'accepted' if cand.verdict.accepted else 'rejected'}_{'on' if on else 'off'}"] += 1
    stages = {"retrieved": retrieved, "detected": first is not None, "verified": isinstance(res, LocalizationResult)}
    return Episode(record.scene, name, ok, stages, verdicts, list(res.images_tried), caption)


def run_bench(cfg: BenchConfig, models: Models, log: Callable[[str], None] = print) -> BenchResult:
    """Run the ablation."""
    start = time.perf_counter()
    n_scenes = len(cfg.scenes)
    counts = [cfg.episodes // n_scenes + (1 if i < cfg.episodes % n_scenes else 0) for i in range(n_scenes)]
    episodes: list[Episode] = []
    absent: list[tuple[str, str, bool]] = []
    tours: dict[str, dict[str, Any]] = {}
    for si, (scene, n_eps) in enumerate(zip(cfg.scenes, counts, strict=True)):
        t0 = time.perf_counter()
        record = record_tour(scene, models.image, seed=cfg.seed, cfg=cfg.tour)
        frames = record.frames
        localizer = HybridLocalizer(
            record.memory, models.text, models.detector(frames), models.verifier(frames), cfg.localizer
        )
        names = queryable(record, cfg.min_seen_pixels)
        tours[record.scene] = {
            "frames": record.n_frames,
            "viewpoints": len(record.viewpoints),
            "voxels": len(record.memory),
            "queryable": len(names),
            "objects": len(record.sim.scene.objects),
            "collisions": record.collisions,
            "seconds": round(time.perf_counter() - t0, 1),
        }
        rng = np.random.default_rng([cfg.seed, si])
        picks: list[int] = rng.choice(len(names), size=n_eps, replace=True).tolist() if names and n_eps else []
        for k in picks:
            name = names[int(k)]
            episodes.append(score_episode(record, name, localizer.localize(name), cfg))
        present = {o.name for o in record.sim.scene.objects}
        for q in [a for a in ABSENT_QUERIES if a not in present][: cfg.absent_per_scene]:
            absent.append((record.scene, q, not localizer.localize(q).found))
        eps = [e for e in episodes if e.scene == record.scene]
        rates = "  ".join(f"{v} {sum(e.ok[v] for e in eps)}/{len(eps)}" for v in VARIANTS)
        t = tours[record.scene]
        log(
            f"{record.scene}: {t['frames']} frames, {t['viewpoints']} viewpoints, {t['voxels']} voxels, "
            f"{t['queryable']}/{t['objects']} objects queryable; {rates}  ({time.perf_counter() - t0:.1f} s)"
        )
    return BenchResult(episodes, absent, tours, time.perf_counter() - start, models.name)


def command_line(cfg: BenchConfig, models_name: str = "") -> str:
    """The `dream-bt bench localizer` command that reruns this configuration (simulated models)."""
    parts = ["dream-bt bench localizer", f"--episodes {cfg.episodes}", f"--seed {cfg.seed}"]
    if cfg.scenes != SCENES:
        parts.append(f"--scenes {','.join(cfg.scenes)}")
    if cfg.verifier.false_accept_peak != SimVerifierConfig.false_accept_peak:
        parts.append(f"--verifier-false-accept-peak {cfg.verifier.false_accept_peak}")
    if cfg.localizer.max_images != LocalizerConfig.max_images:
        parts.append(f"--images {cfg.localizer.max_images}")
    if (cfg.tour.width, cfg.tour.height) != (TourConfig.width, TourConfig.height):
        parts.append(f"--width {cfg.tour.width} --height {cfg.tour.height}")
    if cfg.tour.max_viewpoints is not None:
        parts.append(f"(tours limited to {cfg.tour.max_viewpoints} viewpoints)")
    return " ".join(parts)


def _row(label: str, rate: Rate, width: int = 40) -> str:
    lo, hi = rate.interval
    return f"{label:<{width}} {f'{rate.successes}/{rate.trials}':>9} {rate.value:>6.2f}   [{lo:.2f}, {hi:.2f}]"


def format_table(result: BenchResult, cfg: BenchConfig) -> str:
    """The ablation table, as text: the command and seed, then counts, rates and Wilson 95 % intervals."""
    n = len(result.episodes)
    rows = [
        ("VLM retrieval only (best voxel)", "retrieval"),
        ("VLM retrieval + detector", "detector"),
        ("Full hybrid localization (+ verifier)", "full"),
    ]
    head = f"{'':<40} {'count':>9} {'rate':>6}   Wilson 95 %"
    lines = [
        f"Hybrid localization ablation (DREAM Table III): {n} query episodes over {', '.join(cfg.scenes)}, "
        f"seed {cfg.seed}",
        f"command: {command_line(cfg)}",
        f"models: {result.encoder}",
        "",
        head,
        "-" * len(head),
    ]
    lines += [_row(label, result.success(v)) for label, v in rows]
    if result.absent:
        lines.append(_row("absent objects answered not found", result.absent_rate()))
    scenes = sorted({e.scene for e in result.episodes})
    if len(scenes) > 1:
        lines += ["", "per scene (retrieval / retrieval + detector / full):"]
        for sc in scenes:
            cells = "   ".join(str(result.success(v, sc)) for v in VARIANTS)
            lines.append(f"  {sc}: {cells}")
    stages = "  ".join(f"{st} {result.passed(st).successes}" for st in STAGES)
    vd = result.verdicts()
    lines += [
        "",
        f"stages passed (of {n}): {stages}",
        f"verifier verdicts: accepted {vd['accepted_on']} on the object and {vd['accepted_off']} off it; "
        f"rejected {vd['rejected_off']} off it and {vd['rejected_on']} on it",
        f"success: the point lies within {cfg.tolerance_m:.2f} m of the queried object's true box; "
        f"{result.seconds:.0f} s",
    ]
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------------- CLI
def add_bench_localizer_arguments(parser: argparse.ArgumentParser) -> None:
    """The arguments of `dream-bt bench localizer`."""
    parser.add_argument(
        "--episodes", type=int, default=BenchConfig.episodes, help="query episodes in all (default 300)"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the runs, models and queries (default 0)")
    parser.add_argument("--json", type=Path, default=None, metavar="OUT", help="write the results as JSON")
    parser.add_argument("--scenes", default=",".join(SCENES), help="comma-separated scenes (default S1,S2,S3,S4)")
    parser.add_argument(
        "--encoder",
        choices=("sim", "siglip", "clip"),
        default="sim",
        help="sim: MiniLM text + simulated image features (default); siglip/clip: the real encoder from "
        "--siglip-path/--clip-path",
    )
    parser.add_argument("--siglip-path", type=Path, default=None, help="local SigLIP model folder")
    parser.add_argument("--clip-path", type=Path, default=None, help="local CLIP model folder")
    parser.add_argument("--owlv2-path", type=Path, default=None, help="local OWLv2 folder (default: simulated)")
    parser.add_argument(
        "--verifier-endpoint", default=None, help="OpenAI-compatible endpoint (default: simulated verifier)"
    )
    parser.add_argument("--verifier-model", default=LocalizerConfig.verifier_model)
    parser.add_argument("--verifier-api-key-env", default=LocalizerConfig.verifier_api_key_env)
    parser.add_argument(
        "--verifier-false-accept-peak",
        type=float,
        default=SimVerifierConfig.false_accept_peak,
        help="simulated verifier's false-accept probability for a look-alike whose label embeds like the query's; "
        "it falls with the labels' cosine to 0.01 for unrelated objects (default 0.3)",
    )
    parser.add_argument("--images", type=int, default=LocalizerConfig.max_images, help="retrieved images to try")
    parser.add_argument("--width", type=int, default=TourConfig.width, help="camera width of the tours")
    parser.add_argument("--height", type=int, default=TourConfig.height, help="camera height of the tours")
    parser.add_argument("--device", default="cpu", help="torch device of real models")


def _models_from_args(args: argparse.Namespace, cfg: BenchConfig) -> Models:
    sim = simulated_models(cfg.seed, cfg.verifier) if args.encoder == "sim" else None
    loc = cfg.localizer
    if sim is not None and args.owlv2_path is None and args.verifier_endpoint is None:
        return sim
    from memory.localizer.real_models import Owlv2Detector, VisionLanguageEncoder
    from memory.localizer.verifier_client import ChatCompletionsVerifier

    if sim is None:
        vle = VisionLanguageEncoder(loc)
        text: TextEncoder = vle
        image: Callable[[RenderedFrames], ImageEncoder] = lambda fr: vle  # noqa: E731
        name = f"{args.encoder} (real)"
    else:
        text, image, name = sim.text, sim.image, "MiniLM + simulated patches"
    if args.owlv2_path is not None:
        owl = Owlv2Detector(loc)
        detector: Callable[[RenderedFrames], Detector] = lambda fr: owl  # noqa: E731
        name += " + OWLv2"
    else:
        from memory.localizer.sim_models import SimDetector

        detector = lambda fr: SimDetector(text, fr, seed=cfg.seed)  # noqa: E731
        name += " + simulated detector"
    if args.verifier_endpoint is not None:
        client = ChatCompletionsVerifier(loc)
        verifier: Callable[[RenderedFrames], Verifier] = lambda fr: client  # noqa: E731
        name += f" + {loc.verifier_model} verifier"
    else:
        verifier = lambda fr: SimVerifier(fr, cfg.verifier, text, seed=cfg.seed)  # noqa: E731
        name += " + simulated verifier"
    return Models(name, text, image, detector, verifier)


def config_from_args(args: argparse.Namespace) -> BenchConfig:
    """The bench configuration the arguments describe.

    Raises:
        ValueError: for an unknown scene or an out-of-range number.
    """
    scenes = tuple(s.strip() for s in str(args.scenes).split(",") if s.strip())
    from drivers.sim.scene import list_scenes

    known = set(list_scenes())
    for s in scenes:
        if s not in known and not Path(s).is_file():
            raise ValueError(f"--scenes: unknown scene {s!r}; expected built-in scenes {', '.join(sorted(known))}")
    if args.episodes < 1:
        raise ValueError(f"--episodes is {args.episodes}; expected at least 1")
    encoder = "siglip" if args.encoder == "sim" else args.encoder
    changes: dict[str, Any] = {"max_images": args.images, "encoder": encoder}
    for key in ("siglip_path", "clip_path", "owlv2_path"):
        changes[key] = getattr(args, key)
    changes["device"] = args.device
    if args.verifier_endpoint is not None:
        changes.update(
            verifier_endpoint=args.verifier_endpoint,
            verifier_model=args.verifier_model,
            verifier_api_key_env=args.verifier_api_key_env,
        )
    loc = LocalizerConfig().replace(**changes)
    tour = TourConfig(width=args.width, height=args.height)
    try:
        verifier = SimVerifierConfig(false_accept_peak=args.verifier_false_accept_peak)
    except ValueError as exc:
        raise ValueError(f"--verifier-false-accept-peak {args.verifier_false_accept_peak}: {exc}") from exc
    return BenchConfig(
        episodes=args.episodes,
        seed=args.seed,
        scenes=scenes,
        verifier=verifier,
        tour=tour,
        localizer=loc,
    )


def run_bench_localizer(args: argparse.Namespace) -> int:
    """Run `dream-bt bench localizer`; print the table (and write JSON). Exit 2 on bad input, 1 on a model failure."""
    from memory.localizer.verifier_client import VerifierError

    try:
        cfg = config_from_args(args)
        models = _models_from_args(args, cfg)
        print(f"{command_line(cfg)}  (seed {cfg.seed})", file=sys.stderr, flush=True)
        result = run_bench(cfg, models, log=lambda s: print(s, file=sys.stderr, flush=True))
    except VerifierError as exc:
        print(f"dream-bt bench localizer: {exc}", file=sys.stderr)
        return 1
    except ValueError as exc:
        print(f"dream-bt bench localizer: {exc}", file=sys.stderr)
        return 2
    print(format_table(result, cfg))
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        data = {"command": command_line(cfg), "seed": cfg.seed, **result.to_json()}
        args.json.write_text(json.dumps(data, indent=2) + "\n")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """`python -m skills.bench.localizer`."""
    parser = argparse.ArgumentParser(prog="dream-bt bench localizer", description=__doc__.split("\n\n")[0])
    add_bench_localizer_arguments(parser)
    return run_bench_localizer(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
