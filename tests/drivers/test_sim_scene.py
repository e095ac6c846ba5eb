"""Scene files: the four built-in scenes, their contents, the loader's errors, and the ``scene`` command."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from drivers.sim.cli import main as scene_main
from drivers.sim.geometry import Rect, rect_of_box, rects_overlap, wall_boxes
from drivers.sim.scene import SceneError, list_scenes, load_scene, parse_scene

SCENES = ["S1", "S2", "S3", "S4"]
SIZES = {"S1": (8, 8), "S2": (6, 12), "S3": (12, 14), "S4": (12, 14)}
REQUIRED = [
    "orange", "tangerine", "mandarin orange", "red pepper", "green pepper", "yellow pepper", "hot dog", "hamburger",
    "cup", "blue mug", "white mug", "green bowl", "red bowl", "blue bowl", "basket",
]  # fmt: skip


def test_builtin_scenes_are_listed() -> None:
    assert list_scenes() == SCENES


@pytest.mark.parametrize("name", SCENES)
def test_scene_contents(name: str) -> None:
    s = load_scene(name)
    assert s.size == SIZES[name]
    names = {o.name for o in s.objects}
    for n in REQUIRED:
        assert n in names, n
    graspable = [o for o in s.objects if o.container is None and o.graspable]
    assert len(graspable) >= 15
    types = {f.type for f in s.furniture}
    assert types == {"table", "counter", "shelf", "chair"}
    hot, ham = s.object("hot dog"), s.object("hamburger")
    assert math.dist(hot.at, ham.at) < 0.3 and hot.on == ham.on  # next to each other
    assert s.object("green bowl").container == "bowl" and s.object("basket").container == "basket"
    assert s.human.target == "orange" and s.human.mode == "after_seen" and s.human.count == 1
    # every graspable object fits the gripper across some axis
    for o in graspable:
        assert min(o.extents[0], o.extents[1]) <= 0.086, o.name


@pytest.mark.parametrize("name", SCENES)
def test_look_alikes_stand_beside_their_targets(name: str) -> None:
    """The paper's distractors share the target's surface, so the detector and verifier must tell them apart."""
    s = load_scene(name)

    def beside(a: str, b: str, within: float) -> bool:
        oa, ob = s.object(a), s.object(b)
        return oa.on == ob.on and math.dist(oa.at, ob.at) < within

    assert beside("orange", "tangerine", 0.35) and beside("orange", "mandarin orange", 0.35)
    assert beside("green pepper", "green bowl", 0.3)
    assert any(beside("cup", mug, 0.45) for mug in ("blue mug", "white mug"))
    bowls = [o for o in s.objects if o.container == "bowl"]
    assert any(a.on == b.on and a.colour != b.colour for i, a in enumerate(bowls) for b in bowls[i + 1 :])
    peppers = [s.object(f"{c} pepper") for c in ("red", "green", "yellow")]
    assert len({p.on for p in peppers}) == 1


def _density_and_min_gap(name: str) -> tuple[float, float]:
    """Furniture area per floor area, and the narrowest gap between two pieces that are not chairs."""
    s = load_scene(name)
    rects = [Rect(f.pose.x, f.pose.y, f.size[0] / 2, f.size[1] / 2, f.pose.theta) for f in s.furniture]
    area = sum(4 * r.hx * r.hy for r in rects)
    solid = [r for r, f in zip(rects, s.furniture, strict=True) if f.type != "chair"]
    gaps = [_rect_gap(a, b) for i, a in enumerate(solid) for b in solid[i + 1 :] if not rects_overlap(a, b)]
    return area / (s.size[0] * s.size[1]), min(g for g in gaps if g > 0.1)


def _rect_gap(a: Rect, b: Rect) -> float:
    def dist_point_rect(p: np.ndarray, r: Rect) -> float:
        c, s = math.cos(r.yaw), math.sin(r.yaw)
        d = p - np.array([r.cx, r.cy])
        lx, ly = c * d[0] + s * d[1], -s * d[0] + c * d[1]
        return math.hypot(max(abs(lx) - r.hx, 0.0), max(abs(ly) - r.hy, 0.0))

    ca, cb = a.corners(), b.corners()
    pa = [ca[i] + t * (ca[(i + 1) % 4] - ca[i]) for i in range(4) for t in np.linspace(0, 1, 21)]
    pb = [cb[i] + t * (cb[(i + 1) % 4] - cb[i]) for i in range(4) for t in np.linspace(0, 1, 21)]
    return min(min(dist_point_rect(p, b) for p in pa), min(dist_point_rect(p, a) for p in pb))


def test_density_rises_and_s4_has_narrow_passages() -> None:
    stats = {n: _density_and_min_gap(n) for n in SCENES}
    density = [stats[n][0] for n in SCENES]
    assert density[0] < density[1] and density[2] < density[3] and density[0] < density[3]
    assert 0.55 <= stats["S4"][1] <= 0.7  # barely wider than the 0.50 m base
    assert stats["S1"][1] > 1.0


def test_a_doors_width_is_the_gap_the_scene_file_leaves_between_two_walls() -> None:
    # Given S4's wall at y = 9.5 with doors from x = 3.0 to 3.65 and from 8.5 to 9.15 (0.65 m, as the file says)
    scene = load_scene("S4")
    spans = []
    for wall, box in zip(scene.all_walls, wall_boxes(scene.all_walls), strict=True):
        if wall.y1 == wall.y2 == 9.5:
            rect = rect_of_box(box)
            spans.append((round(rect.cx - rect.hx, 6), round(rect.cx + rect.hx, 6)))
    # Then a free end (a jamb) stays where the file puts it, and an end that meets the outer wall grows into it
    # by half the thickness, so that the corner closes
    assert sorted(spans) == [(-0.05, 3.0), (3.65, 8.5), (9.15, 12.05)]
    # And the outer walls' corners close too
    outer = [rect_of_box(b) for b in wall_boxes(scene.all_walls)[:4]]
    assert math.isclose(outer[0].hx, 6.05) and math.isclose(outer[1].hx, 7.05)


def _reachable_cells(name: str, res: float = 0.05) -> tuple[np.ndarray, float]:
    """Cells where the base centre can be, reachable from the start (headings 0 and 90°, turning where free)."""
    from scipy import ndimage

    from drivers.sim.world import World

    s = load_scene(name)
    w = World.from_scene(s)
    nx, ny = int(s.size[0] / res), int(s.size[1] / res)
    xs = (np.arange(nx) + 0.5) * res
    ys = (np.arange(ny) + 0.5) * res
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    occ = np.zeros((nx, ny), dtype=bool)
    for r in w.obstacle_rects:
        c, sn = math.cos(r.yaw), math.sin(r.yaw)
        lx = c * (gx - r.cx) + sn * (gy - r.cy)
        ly = -sn * (gx - r.cx) + c * (gy - r.cy)
        occ |= (np.abs(lx) <= r.hx) & (np.abs(ly) <= r.hy)
    hx, hy = round(0.37 / res), round(0.25 / res)
    k0 = np.ones((2 * hx + 1, 2 * hy + 1), dtype=bool)
    free0 = ~ndimage.binary_dilation(occ, structure=k0)
    free90 = ~ndimage.binary_dilation(occ, structure=k0.T)
    rr = math.ceil(math.hypot(0.37, 0.25) / res)
    yy, xx = np.mgrid[-rr : rr + 1, -rr : rr + 1]
    turn = ~ndimage.binary_dilation(occ, structure=(xx**2 + yy**2) <= rr * rr)
    lab0, _ = ndimage.label(free0)
    lab90, _ = ndimage.label(free90)
    i0, j0 = int(s.start.x / res), int(s.start.y / res)
    start_heading_0 = abs(math.sin(s.start.theta)) < 0.5
    comps0 = {int(lab0[i0, j0])} if start_heading_0 else set()
    comps90 = set() if start_heading_0 else {int(lab90[i0, j0])}
    assert (comps0 | comps90) != {0}, "start pose collides"
    changed = True
    while changed:
        changed = False
        m0 = np.isin(lab0, list(comps0)) & (lab0 > 0)
        new90 = set(np.unique(lab90[m0 & turn]).tolist()) - {0}
        m90 = np.isin(lab90, list(comps90)) & (lab90 > 0)
        new0 = set(np.unique(lab0[m90 & turn]).tolist()) - {0}
        if not new90 <= comps90 or not new0 <= comps0:
            comps90 |= new90
            comps0 |= new0
            changed = True
    reach = (np.isin(lab0, list(comps0)) & (lab0 > 0)) | (np.isin(lab90, list(comps90)) & (lab90 > 0))
    return np.stack([gx[reach], gy[reach]], axis=1), res


@pytest.mark.parametrize("name", SCENES)
def test_every_object_has_a_reachable_docking_pose(name: str) -> None:
    cells, _ = _reachable_cells(name)
    s = load_scene(name)
    for o in s.objects:
        if o.on == "floor":
            continue
        d = np.hypot(cells[:, 0] - o.at[0], cells[:, 1] - o.at[1])
        assert d.min() <= 0.85, f"{name}: no reachable base position within 0.85 m of {o.name} ({d.min():.2f} m)"


def _err(text: str) -> SceneError:
    with pytest.raises(SceneError) as ei:
        parse_scene(text, "bad.yaml")
    return ei.value


GOOD = """size: [5, 5]
start: [1, 1, 0]
furniture:
  - {name: t1, type: table, size: [1.2, 0.7, 0.75], pose: [3, 3, 0]}
objects:
  - {name: orange, shape: sphere, size: [0.075], colour: orange, on: t1, at: [3, 3]}
"""


def test_good_minimal_scene_parses() -> None:
    s = parse_scene(GOOD, "good.yaml")
    assert s.object("orange").on == "t1"


@pytest.mark.parametrize(
    ("text", "line", "fragment"),
    [
        (GOOD.replace("type: table", "type: tabel"), 4, "expected one of table"),
        (GOOD.replace("on: t1", "on: t2"), 6, "names no furniture"),
        (GOOD.replace("at: [3, 3]}", "at: [4.5, 4.5]}"), 6, "not on the surface"),
        (GOOD.replace("size: [0.075]", "size: [0.075, 2]"), 6, "must have 1 numbers"),
        (GOOD.replace("start: [1, 1, 0]", "start: [1, 1]"), 2, "must have 3 numbers"),
        (GOOD + "bogus: 1\n", 7, "unknown key 'bogus'"),
        (GOOD.replace("size: [5, 5]", "size: [5, five]"), 1, "must be a number"),
        ("size: [5, 5]\nstart: [1, 1, 0]\nfurniture: [\n", 4, "malformed YAML"),
        (GOOD + "human: {target: banana}\n", 7, "names no object"),
        (GOOD + "walls:\n  - {from: [0, 1]}\n", 8, "walls[0] has no 'to'"),
        (GOOD + "walls:\n  - {from: [0, 1], to: [9, 1]}\n", 8, "walls[0].to (9.0, 1.0) lies outside the room"),
        (GOOD.replace("type: table,", "type: shelf,"), 4, "a shelf needs 'levels'"),
        (GOOD + "containers:\n  - {name: b, type: bowl, size: [0.2], on: t1, at: [3, 3]}\n", 8, "must have 2"),
        (GOOD + "containers:\n  - {name: orange, type: bowl, size: [0.2, 0.1], on: t1, at: [3, 3]}\n", 6, "used"),
        (GOOD + "human: {surfaces: [floor]}\n", 7, "is no table, counter or shelf"),
        (GOOD + "human: {mode: at_times}\n", 7, "human.times is empty"),
    ],
)
def test_malformed_scenes_name_file_and_line(text: str, line: int, fragment: str) -> None:
    e = _err(text)
    assert str(e).startswith(f"bad.yaml:{line}: "), str(e)
    assert fragment in str(e)
    assert "\n" not in str(e)
    assert isinstance(e, ValueError)


def test_hostile_scene_files_are_refused_by_the_one_user_file_reader() -> None:
    # Scene files are written by users like trees and configurations, so they get the same guard: an alias
    # bomb or a thousands-deep nesting is refused from the event stream, quickly, with the file and line.
    bomb = GOOD + "x: &a [1, 1]\ny: &b [*a, *a]\nz: [*b, *b]\n"
    deep = "size: " + "[" * 3000 + "]" * 3000 + "\n"
    for text, words in ((bomb, "aliases"), (deep, "nested")):
        start = time.monotonic()
        e = _err(text)
        assert time.monotonic() - start < 1.0
        assert str(e).startswith("bad.yaml:") and words in str(e), str(e)


def test_cli_list_png_frame_and_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert scene_main(["--list"]) == 0
    out = capsys.readouterr().out
    assert all(n in out for n in SCENES)
    png = tmp_path / "top.png"
    assert scene_main(["S3", "--png", str(png)]) == 0
    img = np.asarray(Image.open(png))
    assert img.shape[0] > 1000 and img.shape[1] > 900
    frame_dir = tmp_path / "frame"
    assert scene_main(["S1", "--frame", str(frame_dir)]) == 0
    assert (frame_dir / "camera-intrinsics.txt").is_file()
    depth = np.asarray(Image.open(frame_dir / "frames" / "frame-000000.depth.png"))
    assert depth.dtype == np.uint16 and depth.shape == (480, 640) and depth.max() > 500
    color = np.asarray(Image.open(frame_dir / "frames" / "frame-000000.color.png"))
    assert color.shape == (480, 640, 3)
    pose = np.loadtxt(frame_dir / "frames" / "frame-000000.pose.txt")
    assert pose.shape == (4, 4) and np.allclose(pose[3], [0, 0, 0, 1])
    bad = tmp_path / "bad.yaml"
    bad.write_text(GOOD.replace("type: table", "type: tabel"))
    capsys.readouterr()
    assert scene_main([str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"{bad}:4: ")
    assert scene_main([str(tmp_path / "missing.yaml")]) == 2


def test_cli_frame_at_another_pose(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    here = tmp_path / "here"
    assert scene_main(["S1", "--frame", str(here), "--at", "2,4.6,90", "--arm", "home"]) == 0
    pose = np.loadtxt(here / "frames" / "frame-000000.pose.txt")
    start = np.loadtxt(_start_frame(tmp_path) / "frames" / "frame-000000.pose.txt")
    assert np.linalg.norm(pose[:2, 3] - start[:2, 3]) > 1.0  # the camera moved with the base
    capsys.readouterr()
    assert scene_main(["S1", "--frame", str(tmp_path / "inside"), "--at", "2,6.2,0"]) == 2  # inside table_1
    assert "collides with an obstacle" in capsys.readouterr().err


def _start_frame(tmp_path: Path) -> Path:
    start = tmp_path / "start"
    assert scene_main(["S1", "--frame", str(start)]) == 0
    return start
