"""``vilabot demo`` end to end on the committed demo home: every stage leaves its output."""

import json

from vilabot_warp.cli import main


def test_demo_draws_sees_plans_and_finds_the_person(tmp_path, capsys):
    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out), "--query", "Move the book to the couch"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert (out / "home_topdown.png").stat().st_size > 0
    assert (out / "head_camera.png").stat().st_size > 0
    assert summary["people"] == 1 and "person" in summary["classes_seen"]
    assert summary["plans"] == [{**summary["plans"][0], "steps": ["Find book", "Pick it", "Find couch", "Place it", "Done"],
                                 "refused": None}]
    found = summary["find_per"]
    assert found["success"] and found["final_distance_to_goal_m"] <= 1.0
    assert (out / "find_per" / "episodes.jsonl").exists()
    assert found["picture"].endswith("ok_demo_home_0000.png")
    assert "found them" in capsys.readouterr().out
    composed = summary["composed"]
    lines = (out / "eval" / "episodes.jsonl").read_text().splitlines()
    assert len(lines) == composed["rows"]["episodes"] == 3
    assert composed["rows"]["task"] == "V2.1" and composed["figure"].endswith(".png")
    assert (out / "eval" / "table.md").exists()
