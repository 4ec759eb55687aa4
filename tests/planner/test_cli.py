"""``vilabot plan`` / ``plan-eval``: JSON output, homes from flags, bad input -> exit 2, one line."""

import json
from pathlib import Path

import pytest

from vilabot_warp.cli import main


def test_plan_json(capsys):
    assert main(["plan", "I am feeling hungry, bring me something sweet", "--objects", "cookie,mug,book",
                 "--receptacles", "counter", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out == {"query": "I am feeling hungry, bring me something sweet",
                   "steps": ["Find cookie", "Pick it", "Bring it to person", "Done"]}


def test_plan_default_home_is_the_catalogue(capsys):
    assert main(["plan", "Move the knife to the counter"]) == 0
    assert capsys.readouterr().out.splitlines() == ["1. Find knife", "2. Pick it", "3. Find counter",
                                                    "4. Place it", "5. Done"]


@pytest.mark.parametrize("argv", [
    ["plan", ""],
    ["plan", "what's the weather like?"],
    ["plan", "Bring me the cookie", "--objects", "apple,mug"],
    ["plan", "Bring me the cookie", "--objects", "apple,toaster"],
    ["plan", "Bring me the cookie", "--scene", "no/such/home.usda"],
    ["plan", "Bring me the cookie", "--backend", "llm"],
    ["plan-eval", "--split", "test", "--limit", "0"],
])
def test_bad_input_exits_2_with_one_line(capsys, argv):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and err.startswith(f"vilabot {argv[0]}: error: ")


def test_plan_eval_json(capsys):
    assert main(["plan-eval", "--split", "test", "--limit", "12", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["overall"]["count"] == 12 and summary["plans_per_second"] > 0
    assert set(summary["per_type"]) == {"structured"}  # the first records are structured
    assert 0.0 <= summary["non_task_refused"] <= 1.0
    # The open-vocabulary test split is its own row.
    assert summary["open_vocab"]["overall"]["count"] == 12


def test_plan_in_a_usd_home(capsys):
    from vilabot_warp.scene.catalog import OBJECT_BY_NAME
    from vilabot_warp.scene.usd_loader import load_stage

    home = Path(__file__).resolve().parents[2] / "scenes_usd" / "homes" / "demo_home.usda"
    if not home.exists():
        pytest.skip("no committed demo home")
    present = {i.class_name for i in load_stage(home).instances}
    assert main(["plan", "I am feeling hungry, bring me something sweet", "--scene", str(home), "--json"]) == 0
    steps = json.loads(capsys.readouterr().out)["steps"]
    goal = steps[0].removeprefix("Find ")
    assert goal in present and "sweet" in OBJECT_BY_NAME[goal].tags
    assert main(["plan", "Bring me the cookie", "--scene", str(home), "--objects", "cookie"]) == 2
