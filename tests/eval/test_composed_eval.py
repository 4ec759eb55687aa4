"""The composed evaluation: episodes, tables, the resumable record, and the end-to-end run on the
demo home (same lines for 1 worker, 2 workers and a local Ray; a run killed with -9 resumes)."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from vilabot_warp.eval.results import RecordWriter, canonicalise, read_records
from vilabot_warp.eval.tables import summarise, wilson

ROOT = Path(__file__).resolve().parents[2]
ARGS = ["eval", "--task", "V2.1", "--episodes-per-scene", "3", "--figures", "0", "--caster-backend", "taichi"]


def test_wilson_interval_matches_the_closed_form():
    lo, hi = wilson(5, 10)
    assert lo == pytest.approx(0.2366, abs=1e-4) and hi == pytest.approx(0.7634, abs=1e-4)
    assert wilson(0, 20)[0] == 0.0 and wilson(20, 20)[1] == 1.0


def test_table_rates_and_partial():
    ok = {"FindPer": True, "FindObj": True, "PickObj": False, "FindTar": False, "Overall": False}
    none = dict.fromkeys(ok, False)
    rows = summarise([{"seg": "gt", "task": "V1.1", "success": ok}, {"seg": "gt", "task": "V1.1", "success": none}])
    (row,) = rows
    assert row["FindPer"]["rate"] == 50.0 and row["PickObj"]["rate"] == 0.0
    assert row["Partial"]["rate"] == 20.0  # (2/5 + 0) / 2
    assert row["Overall"]["paper"] == 31.66


def test_a_torn_last_line_is_dropped_and_the_next_append_starts_clean(tmp_path):
    path = tmp_path / "episodes.jsonl"
    rec = {"task": "V1.1", "seg": "gt", "scene": "a", "episode": 1, "success": {}}
    path.write_text(json.dumps(rec) + "\n" + '{"task": "V1.1", "seg": "gt", "sce')
    assert len(read_records(path)) == 1
    w = RecordWriter(path)
    w.append({**rec, "episode": 0})
    w.close()
    records = canonicalise(path)
    assert [r["episode"] for r in records] == [0, 1]
    assert path.read_text().count("\n") == 2


def _episodes_draw_same_twice():
    from vilabot_warp.env.config import EnvConfig
    from vilabot_warp.env.scene_index import SceneIndex
    from vilabot_warp.env.world import build_world
    from vilabot_warp.eval.composed_episodes import draw_episode, satisfiable
    from vilabot_warp.planner.dataset_builder import load_split

    world = build_world(EnvConfig(scenes=("demo_home",), caster_backend="warp"))
    scene = SceneIndex(world.scenes[0], world.grids[0], 0)
    records = load_split("test")
    a = [draw_episode(scene, 0, "V1.2", e, records) for e in range(4)]
    b = [draw_episode(scene, 0, "V1.2", e, records) for e in range(4)]
    return scene, records, a, b, satisfiable


def test_episodes_are_seeded_and_satisfiable_in_their_home():
    from vilabot_warp.eval.composed_episodes import home_vocabulary, reachable_targets

    scene, records, a, b, satisfiable = _episodes_draw_same_twice()
    assert a == b
    objects, _ = home_vocabulary(scene)
    by_id = {r["id"]: r for r in records}
    for ep in a:
        assert not ep.told and ep.target in reachable_targets(scene)
        assert satisfiable(by_id[ep.request_id], "relocate", set(objects), reachable_targets(scene))
        assert set(ep.accepted) <= set(objects) and ep.person in scene.people


def test_episodes_ask_for_objects_within_reach():
    """An episode's request accepts an object with an instance whose centre is within 0.8 m of
    a free cell (brute force over every free cell of the home; the filter searches a window)."""
    from vilabot_warp.eval.composed_episodes import reachable_objects

    scene, _, a, _, _ = _episodes_draw_same_twice()
    cells = scene.origin + (np.argwhere(scene.free)[:, ::-1] + 0.5) * scene.cell_m
    brute = [int(o) for o in scene.objects
             if np.linalg.norm(cells - scene.center[int(o), :2], axis=1).min() <= 0.8]
    assert reachable_objects(scene) == brute and brute
    in_reach = {scene.class_name(o) for o in brute}
    assert all(set(ep.accepted) & in_reach for ep in a)


def test_an_object_farther_than_reach_from_every_free_cell_is_out_of_reach():
    """A 4 x 4 m home of 0.1 m cells, free only in its left metre (x < 1): an object at x = 1.7
    (0.75 m from the last free cell centre, 0.95) is in reach, one at x = 1.9 (0.95 m) is not."""
    from types import SimpleNamespace

    from vilabot_warp.eval.composed_episodes import reachable_objects

    free = np.zeros((40, 40), bool)
    free[:, :10] = True
    center = np.zeros((3, 3))
    center[1], center[2] = (1.7, 2.0, 0.5), (1.9, 2.0, 0.5)
    scene = SimpleNamespace(free=free, origin=np.zeros(2), cell_m=0.1, objects=[1, 2], center=center)
    assert reachable_objects(scene) == [1]


@pytest.fixture(scope="module")
def demo_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("homes")
    shutil.copy(ROOT / "scenes_usd" / "homes" / "demo_home.usda", d / "demo_home.usda")
    return d


def _env():
    return dict(os.environ, TI_SKIP_VERSION_CHECK="ON", HF_HUB_OFFLINE="1", TRANSFORMERS_OFFLINE="1")


def _run(args, cwd=ROOT, **kw):
    return subprocess.run([sys.executable, "-m", "vilabot_warp.cli", *args], capture_output=True, text=True,
                          env=_env(), cwd=cwd, timeout=900, check=False, **kw)


@pytest.fixture(scope="module")
def reference(demo_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "run"
    done = _run([*ARGS, "--scenes", str(demo_dir), "--out", str(out)])
    assert done.returncode == 0, done.stderr[-3000:]
    return out


def test_the_run_writes_lines_tables_and_config(reference):
    lines = (reference / "episodes.jsonl").read_text().splitlines()
    assert len(lines) == 3
    rec = json.loads(lines[0])
    for key in ("scene", "episode", "task", "seg", "query", "plan", "steps", "collisions", "stage_steps", "success"):
        assert key in rec
    assert set(rec["success"]) == {"FindPer", "FindObj", "PickObj", "FindTar", "Overall"}
    assert rec["steps"] <= 2050
    table = json.loads((reference / "table.json").read_text())
    assert table[0]["task"] == "V2.1" and table[0]["episodes"] == 3
    assert (reference / "table.md").is_file() and (reference / "table.csv").is_file()
    assert json.loads((reference / "config.json").read_text())["episodes_per_scene"] == 3


def test_two_workers_give_the_same_lines_and_a_rerun_the_same_bytes(reference, demo_dir, tmp_path):
    out = tmp_path / "two"
    done = _run([*ARGS, "--scenes", str(demo_dir), "--out", str(out), "--workers", "2"])
    assert done.returncode == 0, done.stderr[-3000:]
    assert (out / "episodes.jsonl").read_bytes() == (reference / "episodes.jsonl").read_bytes()
    again = _run([*ARGS, "--scenes", str(demo_dir), "--out", str(out)])  # all done: nothing re-run
    assert again.returncode == 0 and (out / "episodes.jsonl").read_bytes() == (reference / "episodes.jsonl").read_bytes()


def test_local_ray_gives_the_same_lines(reference, demo_dir, tmp_path):
    pytest.importorskip("ray")
    out = tmp_path / "ray"
    done = _run([*ARGS, "--scenes", str(demo_dir), "--out", str(out), "--ray-address", "local", "--workers", "2"])
    assert done.returncode == 0, done.stderr[-3000:]
    assert (out / "episodes.jsonl").read_bytes() == (reference / "episodes.jsonl").read_bytes()


def test_a_run_killed_with_sigkill_resumes_without_losing_or_repeating_a_line(reference, demo_dir, tmp_path):
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "vilabot_warp.cli", *ARGS, "--scenes", str(demo_dir), "--out", str(out)]
    proc = subprocess.Popen(cmd, env=_env(), cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    path = out / "episodes.jsonl"
    deadline = time.time() + 600
    while time.time() < deadline and proc.poll() is None:
        if path.is_file() and path.read_text().count("\n") >= 1:
            break
        time.sleep(0.2)
    if proc.poll() is None:
        proc.send_signal(signal.SIGKILL)
    proc.wait()
    kept = read_records(path)
    assert 1 <= len(kept) <= 3
    done = _run([*ARGS, "--scenes", str(demo_dir), "--out", str(out)])
    assert done.returncode == 0, done.stderr[-3000:]
    assert f"{3 - len(kept)} of 3 episodes to run" in done.stderr or len(kept) == 3
    assert path.read_bytes() == (reference / "episodes.jsonl").read_bytes()


@pytest.mark.parametrize("extra, message", [
    (["--task", "V3.1"], "unknown task"),
    (["--skills", "find_thing=heuristic"], "not skill="),
    (["--split", "nosuch"], "unknown split"),
    (["--seg", "pred", "--segmenter", "/nonexistent/segmenter"], "no segmenter checkpoint"),
    (["--seg", "dino"], "gt or pred"),
    (["--planner", "llm", "--llm-url", "http://127.0.0.1:9/v1", "--llm-model", "x"], "unreachable"),
    (["--episodes-per-scene", "0"], ">= 1"),
])
def test_bad_input_is_one_line_exit_2_and_leaves_no_folder(tmp_path, extra, message):
    from vilabot_warp.cli import main

    out = tmp_path / "run"
    args = ["eval", "--task", "V1.1", "--out", str(out)]
    import contextlib
    import io

    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        code = main(args + extra)
    assert code == 2 and message in err.getvalue() and len(err.getvalue().strip().splitlines()) == 1
    assert not out.exists()


def test_a_checkpoint_of_another_skill_is_refused(tmp_path):
    from vilabot_warp.cli import main

    ckpt = tmp_path / "ck"
    ckpt.mkdir()
    (ckpt / "config.json").write_text(json.dumps({"env": {"skill": "find_tar"}, "train": {"actor": {}}}))
    (ckpt / "model_1.pt").write_bytes(b"junk")
    assert main(["eval", "--skills", f"find_per={ckpt}", "--out", str(tmp_path / "run")]) == 2
    assert not (tmp_path / "run").exists()


def test_a_rerun_may_extend_the_run_but_not_change_what_an_episode_is(tmp_path):
    from vilabot_warp.errors import UserError
    from vilabot_warp.eval.composed_eval import write_config

    base = {"seg": "gt", "seed": 0, "code": "abc", "episodes_per_scene": 10, "tasks": ["V1.1"], "workers": 2}
    write_config(tmp_path, base)
    write_config(tmp_path, {**base, "episodes_per_scene": 100, "tasks": ["V1.1", "V2.1"], "workers": 1})
    assert json.loads((tmp_path / "config.json").read_text())["episodes_per_scene"] == 100
    for changed in ({"seed": 1}, {"code": "def"}, {"seg": "pred"}):
        with pytest.raises(UserError, match=next(iter(changed))):
            write_config(tmp_path, {**base, **changed})


def test_an_env_whose_home_has_nothing_left_takes_over_another_homes_episodes_with_the_same_lines(reference,
                                                                                                demo_dir, tmp_path,
                                                                                                monkeypatch):
    """A batch over two homes (the demo home and a twin under another name) given only the demo
    home's three episodes: the twin's env has none of its own from the start, so it moves to the
    demo home and takes over part of its queue. Every line equals the reference run's, where one
    env ran all three."""
    from vilabot_warp.eval import composed_eval as ce
    from vilabot_warp.eval.composed_runner import SKILLS, ComposedRunner
    from vilabot_warp.eval.skill_eval import make_policy
    from vilabot_warp.planner.dataset_builder import load_non_tasks, load_split
    from vilabot_warp.planner.offline import OfflinePlanner
    from vilabot_warp.skills.registry import make_env

    homes = tmp_path / "homes"
    homes.mkdir()
    shutil.copy(demo_dir / "demo_home.usda", homes / "demo_home.usda")
    shutil.copy(demo_dir / "demo_home.usda", homes / "demo_twin.usda")
    settings = ce.EvalSettings(tasks=("V2.1",), seg="gt", policies=ce.parse_skills("heuristic"),
                               scenes=("demo_home", "demo_twin"), home_seed=None, scenes_dir=str(homes),
                               episodes_per_scene=3, caster_backend="taichi")
    world, cfg = ce.build_homes(settings)
    episodes = [ep for ep in ce.draw_all(settings, world) if ep.scene == "demo_home"]
    plans = ce.plan_all(episodes, OfflinePlanner(load_split("train"), non_tasks=load_non_tasks("train")))
    env = make_env(cfg, world=world, skills=SKILLS)
    policies = {name: make_policy(policy, env, name) for name, policy in settings.policies}
    runner = ComposedRunner(env, policies, lambda ep: plans[ep.key], seed=settings.seed)

    moved = []
    start = ComposedRunner._start

    def spy(self, i, queues):
        slot = start(self, i, queues)
        if slot is not None and slot.episode.home != i % len(self.env.scenes):
            moved.append((i, slot.episode.episode))
        return slot

    monkeypatch.setattr(ComposedRunner, "_start", spy)
    lines = []
    runner.run(episodes, lambda record, trace: lines.append(record))
    assert moved and all(i == 1 for i, _ in moved), moved
    expected = {r["episode"]: r for r in map(json.loads, (reference / "episodes.jsonl").read_text().splitlines())}
    assert sorted(r["episode"] for r in lines) == sorted(expected)
    for r in lines:
        want = expected[r["episode"]]
        assert {k: r[k] for k in r if k in want} == {k: want[k] for k in r if k in want}
