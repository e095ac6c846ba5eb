"""The command line: exit codes, messages, and the files it writes."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from cli_helpers import run_cli, write_skill_rules  # type: ignore[import-not-found]
from tests_core_helpers import COMPANIONS, PALETTE  # type: ignore[import-not-found]

from dream_bt.app.cli import main


def test_validate_ok_and_exit_0(repo_root: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["validate", str(repo_root / "trees/pick_and_place.xml")]) == 0
    assert "OK (5 trees" in capsys.readouterr().out


def test_validate_reports_file_line_and_exits_2(tmp_path: Path) -> None:
    bad = tmp_path / "bad.xml"
    bad.write_text('<root BTCPP_format="4">\n<BehaviorTree ID="T">\n<Sequense/>\n</BehaviorTree>\n</root>\n')
    result = run_cli("validate", str(bad))
    assert result.returncode == 2
    assert result.stderr.strip() == f"{bad}:3: unknown node type 'Sequense'; did you mean 'Sequence'?"
    assert "Traceback" not in result.stderr


def test_bad_input_never_shows_a_traceback(tmp_path: Path) -> None:
    cases = {
        "empty.xml": "",
        "binary.xml": "\x00\x01\x02",
        "nested.yaml": "trees:\n  T: " + "[" * 5000 + "\n",
        "truncated.xml": '<root BTCPP_format="4"><BehaviorTree ID="T"><Seq',
    }
    for name, text in cases.items():
        path = tmp_path / name
        path.write_text(text)
        for command in (["validate", str(path)], ["show", str(path)], ["tick", str(path)]):
            result = run_cli(*command)
            assert result.returncode == 2, (name, command, result.stderr)
            assert "Traceback" not in result.stderr
            assert result.stderr.startswith(str(path)), result.stderr
    missing = run_cli("validate", str(tmp_path / "nope.xml"))
    assert missing.returncode == 2 and missing.stderr.strip() == f"{tmp_path / 'nope.xml'}: no such file"


def test_every_btcpp_file_validates_and_renders_as_svg(shared_dir: Path, tmp_path: Path) -> None:
    files = sorted((shared_dir / "data/bt_xml").rglob("*.xml"))
    for index, path in enumerate(files):
        extra: list[str] = []
        for companion in COMPANIONS.get(path.name, []):
            extra += ["--with", str(path.parent / companion)]
        svg = tmp_path / f"{index}.svg"
        assert main(["validate", str(path), "--nodes", str(PALETTE), *extra]) == 0, path
        assert main(["show", str(path), "--nodes", str(PALETTE), *extra, "--format", "svg", "-o", str(svg)]) == 0
        ET.parse(svg)  # a well-formed SVG document


def test_show_text_dot_and_png(repo_root: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    tree = str(repo_root / "trees/pick_and_place.xml")
    assert main(["show", tree]) == 0
    text = capsys.readouterr().out
    assert 'Pickup "pickup"  query={object} target={object_target}' in text
    assert main(["show", tree, "--collapse-subtrees", "--no-ports"]) == 0
    collapsed = capsys.readouterr().out
    assert "\nAcquireTarget\n" in collapsed and "query=" not in collapsed
    assert main(["show", tree, "--format", "dot"]) == 0
    assert capsys.readouterr().out.startswith("digraph")
    png = tmp_path / "tree.png"
    assert main(["show", tree, "--format", "png", "-o", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["show", tree, "--format", "svg"]) == 2  # SVG needs -o


def test_convert_round_trip(repo_root: Path, tmp_path: Path) -> None:
    yaml_path, xml_path = tmp_path / "t.yaml", tmp_path / "t.xml"
    assert main(["convert", str(repo_root / "trees/pick_and_place.xml"), str(yaml_path)]) == 0
    assert main(["convert", str(yaml_path), str(xml_path)]) == 0
    from dream_bt.loader import read_document

    assert read_document(xml_path) == read_document(repo_root / "trees/pick_and_place.xml")
    assert main(["convert", str(yaml_path), str(tmp_path / "t.json")]) == 2


def test_nodes_prints_a_groot2_palette(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["nodes", "--format", "xml"]) == 0
    root = ET.fromstring(capsys.readouterr().out)
    models = {element.get("ID"): element for element in root.find("TreeNodesModel")}  # type: ignore[union-attr]
    assert {"Sequence", "Navigate", "Pickup", "Place", "RecoveryNode", "ScriptedStatus"} <= set(models)
    navigate = models["Navigate"]
    assert navigate.tag == "Action"
    ports = {p.get("name"): p for p in navigate}
    assert ports["docking_distance"].get("type") == "double" and ports["docking_distance"].get("default") == "0.85"
    assert ports["target"].tag == "inout_port"
    assert models["Sleep"].find("input_port").get("type") == "int"  # type: ignore[union-attr]


def test_tick_json_on_the_pick_and_place_tree(repo_root: Path, tmp_path: Path) -> None:
    rules = tmp_path / "rules.json"
    skills = ("Localize", "Explore", "Navigate", "Reacquire", "Place")
    rules.write_text(
        json.dumps(
            [{"name": "pickup", "with": "ScriptedStatus", "pattern": "FFS"}]
            + [{"type": t, "with": "ScriptedStatus", "pattern": "S"} for t in skills]
        )
    )
    result = run_cli("tick", str(repo_root / "trees/pick_and_place.xml"), "--mock", str(rules), "--json")
    assert result.returncode == 0, result.stderr
    lines = [json.loads(line) for line in result.stdout.splitlines()]
    assert lines[-1]["root"] == "SUCCESS"
    assert lines[-1]["blackboard"]["ticks_pickup"] == 3 and lines[-1]["blackboard"]["ticks_reacquire_object"] == 2
    assert set(lines[0]) == {"tick", "root", "statuses", "blackboard"}
    assert all(status in ("IDLE", "RUNNING", "SUCCESS", "FAILURE") for status in lines[0]["statuses"].values())


def test_tick_stops_at_the_tick_limit_and_prints_a_table(tmp_path: Path) -> None:
    tree = tmp_path / "t.xml"
    tree.write_text(
        '<root BTCPP_format="4"><BehaviorTree ID="T"><ScriptedStatus name="A" pattern="R"/></BehaviorTree></root>'
    )
    result = run_cli("tick", str(tree), "--ticks", "3")
    assert result.returncode == 0
    assert result.stdout.count("root RUNNING") == 3
    assert "blackboard: ticks_A=3" in result.stdout


def test_a_script_error_in_tick_exits_2_with_the_message(tmp_path: Path) -> None:
    tree = tmp_path / "t.xml"
    tree.write_text(
        '<root BTCPP_format="4"><BehaviorTree ID="T">\n<Script name="s" code="y := x + 1"/></BehaviorTree></root>'
    )
    result = run_cli("tick", str(tree))
    assert result.returncode == 2
    assert result.stderr.startswith(f"{tree}:2: node T/s: script 'y := x + 1' failed")
    assert "Traceback" not in result.stderr


def test_run_starts_the_task_with_every_skill_and_stops_at_its_time_limit(tmp_path: Path) -> None:
    result = run_cli(
        "run", "put the orange into the green bowl", "--max-time", "3", "--quiet", "--run-dir", str(tmp_path / "r")
    )
    # Every leaf of the task tree has its behaviour: the run starts (no "skill leaves (...)" missing) and ends at
    # its limit with the robot stopped and the logs kept.
    assert result.returncode == 1, result.stderr
    assert "skill leaves (" not in result.stderr and "Traceback" not in result.stderr
    assert "TIMEOUT" in result.stderr
    saved = json.loads((tmp_path / "r" / "result.json").read_text())
    assert saved["status"] == "TIMEOUT"


def test_a_script_error_gives_the_same_status_under_tick_and_run(tmp_path: Path) -> None:
    tree = tmp_path / "t.xml"
    tree.write_text(
        '<root BTCPP_format="4"><BehaviorTree ID="T">\n<Sequence><ScriptedStatus name="s" pattern="RS"\n'
        '_onSuccess="y := nope + 1"/></Sequence></BehaviorTree></root>'
    )
    ticked = run_cli("tick", str(tree))
    run_dir = tmp_path / "run"
    ran = run_cli("run", "put the orange into the green bowl", "--tree", str(tree), "--backend", "none",
                  "--quiet", "--run-dir", str(run_dir))  # fmt: skip
    assert ticked.returncode == ran.returncode == 2, (ticked.stderr, ran.stderr)
    saved = json.loads((run_dir / "result.json").read_text())
    assert (saved["status"], saved["cause"], saved["failed_node"]) == ("ERROR", "tree", "T/Sequence/s")
    assert "_onSuccess script 'y := nope + 1' failed" in ran.stderr and "Traceback" not in ran.stderr


def test_run_rejects_an_instruction_it_cannot_parse() -> None:
    result = run_cli("run", "sing a song")
    assert result.returncode == 2
    assert "is not an instruction dream-bt understands" in result.stderr
    assert '"pick up the hot dog"' in result.stderr and '"find the tennis ball"' in result.stderr
    assert "Traceback" not in result.stderr


def test_run_with_scripted_skills_writes_the_run_folder(repo_root: Path, tmp_path: Path) -> None:
    rules = write_skill_rules(tmp_path / "rules.yaml", Pickup="RRS")
    run_dir = tmp_path / "run"
    result = run_cli("run", "put the orange into the green bowl", "--mock", str(rules), "--run-dir", str(run_dir))
    assert result.returncode == 0, result.stderr
    task = json.loads((run_dir / "task.json").read_text())
    assert (task["pick"], task["place"]) == ("orange", "green bowl")
    assert json.loads((run_dir / "result.json").read_text())["status"] == "SUCCESS"
    assert (run_dir / "tree.svg").read_text().lstrip().startswith(("<?xml", "<svg", "<!DOCTYPE"))
    events = (run_dir / "events.jsonl").read_text().splitlines()
    assert json.loads(events[0])["event"] == "tree"
    # Not a terminal: the compact live view prints a line when a leaf starts or ends, not every transition.
    assert "pickup started (PickAndPlace/" in result.stdout and "pickup SUCCESS -- pattern RRS" in result.stdout
    assert "IDLE -> RUNNING" not in result.stdout
    # The summary: the paper's four stages in order, each with its attempts and result.
    summary = json.loads((run_dir / "summary.json").read_text())
    stages = [(s["label"], s["attempts"], s["success"]) for s in summary["stages"]]
    assert stages == [
        ("Navigate (navigate_to_object)", 1, True),
        ("Pickup (approach_and_pick)", 1, True),
        ("Navigate (navigate_to_container)", 1, True),
        ("Place (approach_and_place)", 1, True),
    ]
    assert summary["result"]["status"] == "SUCCESS"
    printed = [line.split() for line in result.stderr.splitlines() if line.startswith("Pickup (approach_and_pick)")]
    assert printed and printed[0][2:4] == ["success", "1"], result.stderr


def test_run_picks_the_tree_of_the_task_the_instruction_names(tmp_path: Path) -> None:
    rules = write_skill_rules(tmp_path / "rules.yaml")
    for instruction, tree, first_stage in (
        ("find the tennis ball", "find.xml", None),
        ("go to the blue mug", "go_to.xml", "Navigate (navigate_to_object)"),
        ("pick up the hot dog", "pick_up.xml", "Navigate (navigate_to_object)"),
    ):
        run_dir, out = tmp_path / tree, tmp_path / f"{tree}.json"
        result = run_cli("run", instruction, "--mock", str(rules), "--backend", "none", "--quiet",
                         "--run-dir", str(run_dir), "--json", str(out))  # fmt: skip
        assert result.returncode == 0, result.stderr
        task = json.loads((run_dir / "task.json").read_text())
        assert Path(task["tree"]).name == tree
        summary = json.loads(out.read_text())
        assert summary["result"]["status"] == "SUCCESS"
        assert [s["label"] for s in summary["stages"]][:1] == ([first_stage] if first_stage else [])


def test_room_commands_are_listed() -> None:
    result = run_cli("--help")
    for command in ("run", "validate", "show", "convert", "nodes", "tick", "scene", "replay", "bench"):
        assert command in result.stdout


def test_tick_without_mocks_on_skill_leaves_says_to_script_them(tmp_path: Path) -> None:
    tree = tmp_path / "pick.xml"
    tree.write_text(
        '<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence>'
        '<Pickup query="orange" target="1;2;0.8"/></Sequence></BehaviorTree></root>'
    )
    result = run_cli("tick", str(tree))
    # A skill leaf needs a robot, which `tick` does not have: a tree error that says how to script it.
    assert result.returncode == 2
    assert "T/Sequence/Pickup" in result.stderr and "needs the resource 'robot'" in result.stderr
    assert "--mock RULES" in result.stderr and "Traceback" not in result.stderr


def test_an_internal_error_is_one_paragraph_unless_debugging(monkeypatch: pytest.MonkeyPatch) -> None:
    import dream_bt.app.cli as cli

    def broken(args: object) -> int:
        raise RuntimeError("boom")

    monkeypatch.setattr(cli, "cmd_nodes", broken)
    monkeypatch.delenv("DREAM_BT_DEBUG", raising=False)
    assert cli.main(["nodes"]) == 1
    monkeypatch.setenv("DREAM_BT_DEBUG", "1")
    with pytest.raises(RuntimeError, match="boom"):
        cli.main(["nodes"])
