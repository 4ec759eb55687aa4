"""The command-line contract (issue 10), checked on fresh processes.

Bad input to any command (``vilabot ...`` and ``train/rsl_train.py``) is one line on stderr and
exit status 2: no traceback, nothing on stdout, no file or folder left behind, and it is answered
before anything heavy loads (no ray caster, no model, no training). A default run prints only
the command's own output; ``--verbose`` brings the libraries' banners back.

The rows run in fresh processes that start without the settings
``vilabot_warp.runtime.configure_process`` makes (to check that the entry points make them).
The cheap rows of one command share a process (``BATCH_DRIVER`` calls each entry point's
``main(argv)`` in turn, capturing what it prints), a few run alone as a real command line does,
and so do the rows marked for the lead. "Answered before heavy loading" is checked by the
modules a row imported, not by the clock, so a busy machine does not make it flaky.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
DEMO = REPO / "scenes_usd" / "homes" / "demo_home.usda"
TRAIN = REPO / "train" / "rsl_train.py"
#: Imported only once a command does real work: casting rays, training, loading a language model.
HEAVY = ("taichi", "warp", "torch", "rsl_rl", "sentence_transformers", "transformers")
#: What configure_process sets; removed from the children's environment (see the module doc).
PROCESS_SETTINGS = ("TI_SKIP_VERSION_CHECK", "HF_HUB_OFFLINE", "TRANSFORMERS_OFFLINE",
                    "HF_HUB_DISABLE_PROGRESS_BARS", "TRANSFORMERS_VERBOSITY", "TRANSFORMERS_NO_ADVISORY_WARNINGS",
                    "ENABLE_TAICHI_HEADER_PRINT", "TI_ENABLE_PYBUF", "VILABOT_VERBOSE")

# Runs `vilabot ARGS` (the console script's main) or a script as `python SCRIPT ARGS`, then writes
# the top-level modules it imported to $CONTRACT_MODULES_OUT. A traceback still surfaces (the
# exception propagates after `finally`), and so does the exit status.
DRIVER = """
import json, os, runpy, sys
entry, *argv = sys.argv[1:]
code = 0
try:
    if entry == "vilabot":
        from vilabot_warp.cli import main
        code = main(argv)
    else:
        sys.argv = [entry, *argv]
        runpy.run_path(entry, run_name="__main__")
except SystemExit as stop:
    code = stop.code
finally:
    with open(os.environ["CONTRACT_MODULES_OUT"], "w") as f:
        json.dump(sorted({name.split(".")[0] for name in sys.modules}), f)
sys.exit(code)
"""


# Runs rows [[entry, argv], ...] one after the other in this one process, in the folder argv[2]:
# what each printed, its exit status, the top-level modules it imported that were not there
# before it, and what it left in the folder. Prints the list as JSON.
BATCH_DRIVER = """
import contextlib, io, json, sys, traceback
from pathlib import Path
rows, work = json.loads(sys.argv[1]), Path(sys.argv[2])
tree = lambda: {str(p.relative_to(work)) for p in work.rglob("*")}
results = []
for entry, argv in rows:
    before, modules = tree(), set(sys.modules)
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            if entry == "vilabot":
                from vilabot_warp.cli import main
            else:
                from train.rsl_train import main
            rc = main(argv)
        except SystemExit as stop:
            rc = stop.code
        except BaseException:
            traceback.print_exc()
            rc = 1
    results.append({"rc": rc, "out": out.getvalue(), "err": err.getvalue(), "left": sorted(tree() - before),
                    "modules": sorted({m.split(".")[0] for m in set(sys.modules) - modules})})
print(json.dumps(results))
"""


@dataclass
class Ran:
    rc: int
    out: str
    err: str
    modules: list[str]
    seconds: float


def child_env(tmp: Path, **extra) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in PROCESS_SETTINGS}
    env.update(PYTHONPATH=str(REPO), WARP_CACHE_PATH=os.environ.get("WARP_CACHE_PATH", str(REPO / ".warp_cache")),
               CONTRACT_MODULES_OUT=str(tmp.parent / f"{tmp.name}.modules.json"), **extra)
    return env


def run(entry: str, argv: list[str], tmp: Path, timeout: float = 120, **extra_env) -> Ran:
    """Run ``entry`` ("vilabot" or a script path) with ``argv`` in ``tmp`` (its cwd)."""
    env = child_env(tmp, **extra_env)
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", DRIVER, entry, *argv], cwd=tmp, env=env, capture_output=True,
                          text=True, timeout=timeout, check=False)
    seconds = time.perf_counter() - t0
    modules_file = Path(env["CONTRACT_MODULES_OUT"])
    modules = json.loads(modules_file.read_text()) if modules_file.exists() else []
    return Ran(done.returncode, done.stdout, done.stderr, modules, seconds)


GARBAGE_USDA = "this is not usda {\n"
TINY_USDA = """#usda 1.0
(
    upAxis = "Z"
    metersPerUnit = 1
)
def Xform "World"
{
    def Cube "wall"
    {
        double size = 1
        double3 xformOp:translate = (4.1, 0, 1.5)
        float3 xformOp:scale = (0.2, 20, 3)
        uniform token[] xformOpOrder = ["xformOp:translate", "xformOp:scale"]
        token[] semantics:labels:class = ["wall"]
    }
}
"""


@pytest.fixture()
def sandbox(tmp_path) -> dict:
    """The files the rows point at: a plain file, a file named like a USD stage, broken inputs."""
    work = tmp_path / "work"
    work.mkdir()
    (work / "afile").write_text("a plain file, not a folder\n")
    (work / "notusd.usda").write_text(GARBAGE_USDA)
    (work / "garbage.usda").write_text(GARBAGE_USDA)
    (work / "bad.json").write_text("{not json")
    junk = work / "junk_run"
    junk.mkdir()
    from train.config import TrainConfig

    # A real config.json beside a .pt that is not a checkpoint.
    (junk / "config.json").write_text(json.dumps({"env": {"skill": "find_per"},
                                                  "train": TrainConfig.for_skill(4, False).runner_dict()}))
    (junk / "model_0.pt").write_text("not a torch checkpoint")
    badseg = work / "badseg"  # a segmenter folder whose config is not one
    badseg.mkdir()
    (badseg / "config.json").write_text("{not json")
    (badseg / "segmenter.pt").write_text("not weights")
    return {"tmp": str(work), "file": str(work / "afile"), "notusd": str(work / "notusd.usda"),
            "garbage": str(work / "garbage.usda"), "badjson": str(work / "bad.json"),
            "junkpt": str(junk / "model_0.pt"), "demo": str(DEMO), "badseg": str(badseg)}


def tree(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*")}


HAS_CUDA = os.path.exists("/dev/nvidiactl")


@dataclass(frozen=True)
class Row:
    """One bad input: ``match`` must be in the one line on stderr; ``allow``: heavy modules it may
    import; ``alone``: run in a process of its own, with this timeout (s)."""

    entry: str
    argv: tuple[str, ...]
    match: str
    allow: tuple[str, ...] = ()
    alone: float | None = None
    marks: tuple = ()
    id: str = ""


def row(entry, argv, match, *, allow=(), alone=None, marks=(), id=""):
    marks = tuple(marks) if isinstance(marks, (list, tuple)) else (marks,)
    return Row(entry, tuple(argv), match, tuple(allow), alone, marks, id)


V, T = "vilabot", str(TRAIN)
OUT = ["--out", "{tmp}/o.npz"]
RENDER = ["render", "{demo}", "--eye", "8", "2", "1.3"]
BAD_INPUT = [
    # --- the command itself
    row(V, ["nosuchcommand"], "invalid choice", id="unknown-command"),
    row(V, ["scenes", "frobnicate"], "invalid choice", id="scenes-unknown-subcommand"),
    # --- vilabot render
    row(V, [*RENDER, "--out", "/nonexistent/o.npz"], "does not exist", id="render-out-nonexistent-folder"),
    row(V, [*RENDER, "--out", "{file}/o.npz"], "is a file", id="render-out-under-a-file"),
    row(V, [*RENDER, "--out", "{tmp}/o.png"], ".npz", id="render-out-not-npz"),
    row(V, [*RENDER, "--out", "{tmp}", ], ".npz", id="render-out-a-folder"),
    row(V, [*RENDER, *OUT, "--png", "{tmp}/nodir/p.png"], "does not exist", id="render-png-nonexistent-folder"),
    row(V, [*RENDER, *OUT, "--png", "{tmp}/p.jpg"], ".png", id="render-png-not-png"),
    row(V, ["render", "{tmp}/missing.usda", "--eye", "8", "2", "1.3", *OUT], "no such file", id="render-missing-scene"),
    row(V, ["render", "{garbage}", "--eye", "8", "2", "1.3", *OUT], "cannot read", id="render-garbage-scene"),
    row(V, ["render", "{badjson}", "--eye", "8", "2", "1.3", *OUT], "not a USD file", id="render-not-usd"),
    row(V, ["render", "{demo}", "--eye", "nan", "2", "1.3", *OUT], "finite", id="render-eye-nan"),
    row(V, ["render", "{demo}", "--eye", "8", "2", *OUT], "expected 3 arguments", id="render-eye-two-numbers"),
    row(V, ["render", "{demo}", "--eye", "1e30", "2", "1.3", *OUT], "outside the scene", id="render-eye-1e30"),
    row(V, ["render", "{demo}", "--eye", "50", "50", "1.3", *OUT], "outside the scene", id="render-eye-far-outside"),
    row(V, [*RENDER, "--yaw", "inf", *OUT], "--yaw", id="render-yaw-inf"),
    row(V, [*RENDER, "--yaw", "north", *OUT], "invalid float", id="render-yaw-not-a-number"),
    row(V, [*RENDER, "--pitch", "120", *OUT], "--pitch", id="render-pitch-past-vertical"),
    row(V, [*RENDER, "--width", "0", *OUT], "size", id="render-width-0"),
    row(V, [*RENDER, "--height", "5000", *OUT], "size", id="render-height-5000"),
    row(V, [*RENDER, "--hfov", "200", *OUT], "hfov", id="render-hfov-200"),
    row(V, [*RENDER, "--max-range", "-1", *OUT], "max range", id="render-max-range-negative"),
    row(V, [*RENDER, "--backend", "vulkan", *OUT], "invalid choice", id="render-backend-vulkan"),
    # --- vilabot scenes (and its alias, scene)
    row(V, ["scenes", "show", "{tmp}/missing.usda", "--out", "{tmp}/s.png"], "no such file", id="show-missing-scene"),
    row(V, ["scenes", "show", "{demo}", "--out", "{notusd}/s.png"], "is a file", id="show-out-under-a-usd-file"),
    row(V, ["scenes", "show", "{demo}", "--out", "{tmp}/s.usda"], ".png", id="show-out-not-png"),
    row(V, ["scenes", "show", "{demo}", "--out", "/nonexistent/s.png"], "does not exist", id="show-out-nonexistent"),
    row(V, ["scenes", "build", "--out", "{file}"], "not a folder", id="build-out-a-file"),
    row(V, ["scenes", "build", "--out", "{file}/homes"], "is a file", id="build-out-under-a-file"),
    row(V, ["scenes", "build", "--out", "{tmp}/h", "--workers", "0"], "--workers", id="build-workers-0"),
    row(V, ["scenes", "build", "--out", "{tmp}/h", "--split", "dev"], "invalid choice", id="build-split-dev"),
    row(V, ["scenes", "build", "--out", "{tmp}/h", "--splits", "{badjson}"], "not JSON", id="build-splits-not-json"),
    row(V, ["scenes", "build", "--out", "{tmp}/h", "--splits", "{tmp}/none.json"], "not found",
        id="build-splits-missing"),
    row(V, ["scenes", "samples", "--out", "{file}/homes"], "is a file", id="samples-out-under-a-file"),
    row(V, ["scenes", "info", "{tmp}/missing.usda"], "no such file", id="info-missing"),
    row(V, ["scene", "info", "{garbage}"], "cannot read", id="scene-info-garbage"),
    row(V, ["scenes", "info", "{demo}", "--taxonomy", "room"], "taxonom", id="info-unknown-taxonomy"),
    # --- vilabot demo
    row(V, ["demo", "--scene", "{tmp}/nope.usda", "--out", "{tmp}/d"], "no such file", id="demo-missing-scene"),
    row(V, ["demo", "--scene", "{garbage}", "--out", "{tmp}/d"], "cannot read", id="demo-garbage-scene"),
    row(V, ["demo", "--out", "{file}/d"], "is a file", id="demo-out-under-a-file"),
    row(V, ["demo", "--out", "{file}"], "not a folder", id="demo-out-a-file"),
    row(V, ["demo", "--query", "  ", "--out", "{tmp}/d"], "empty", id="demo-empty-query"),
    # --- vilabot plan, plan-eval (the planner's own checks)
    row(V, ["plan", ""], "empty", id="plan-empty-query"),
    row(V, ["plan-eval", "--split", "dev"], "invalid choice", id="plan-eval-split-dev"),
    row(V, ["plan", "Bring me an apple", "--objects", "", "--receptacles", "counter"], "--objects is empty",
        id="plan-empty-objects"),
    row(V, ["plan", "Bring me an apple", "--objects", " , ", "--receptacles", "counter"], "--objects is empty",
        id="plan-blank-objects"),
    row(V, ["plan", "Bring me an apple", "--objects", "apple,...", "--receptacles", "counter"], "no letter or digit",
        id="plan-punctuation-object"),
    row(V, ["plan", "Bring me an apple", "--objects", "apple", "--receptacles", "?"], "no letter or digit",
        id="plan-punctuation-receptacle"),
    # --- vilabot skill-eval (the lead's; it imports torch at the top, hence allow)
    row(V, ["skill-eval", "--skill", "nope", "--episodes", "1"], "unknown skill", allow=("torch",),
        id="skill-eval-unknown-skill"),
    row(V, ["skill-eval", "--skill", "find_per", "--episodes", "0"], "--episodes", allow=("torch",),
        id="skill-eval-episodes-0"),
    row(V, ["skill-eval", "--skill", "find_per", "--num-envs", "0"], "--num-envs", allow=("torch",),
        id="skill-eval-num-envs-0"),
    row(V, ["skill-eval", "--skill", "find_per", "--seg", "pred", "--segmenter", "{tmp}/none"],
        "no segmenter checkpoint", allow=("torch",), id="skill-eval-seg-pred-no-model"),
    row(V, ["skill-eval", "--skill", "find_per", "--seg", "pred", "--segmenter", "{badseg}"],
        "not a segmenter config", allow=("torch",), id="skill-eval-seg-pred-broken-model"),
    row(V, ["skill-eval", "--skill", "find_per", "--seg", "dino"], "dino", allow=("torch",),
        id="skill-eval-seg-dino"),
    row(V, ["skill-eval", "--skill", "find_per", "--policy", "{tmp}/none.pt"], "no such checkpoint",
        allow=("torch",), id="skill-eval-missing-checkpoint"),
    row(V, ["skill-eval", "--skill", "find_per", "--episodes", "1", "--trace", "{file}/t"], "folder",
        allow=("torch",), id="skill-eval-trace-under-a-file"),
    row(V, ["skill-eval", "--skill", "find_per", "--episodes", "1", "--caster-backend", "vulkan"], "vulkan",
        allow=("torch",), id="skill-eval-caster-vulkan"),
    row(V, ["skill-eval", "--skill", "find_per", "--episodes", "1", "--segmentation", "predicted"], "unrecognized",
        allow=("torch",), id="skill-eval-predicted-no-model"),
    row(V, ["skill-eval", "--skill", "find_per", "--episodes", "1", "--policy", "{junkpt}"], "checkpoint",
        allow=("torch",), id="skill-eval-junk-checkpoint"),
    row(V, ["skill-eval", "--skill", "find_per", "--episodes", "1", "--policy", "do_nothing"], "do-nothing",
        allow=("torch",), id="skill-eval-unknown-named-policy"),
    # --- vilabot eval (the lead's composed evaluation)
    row(V, ["eval", "--task", "V9", "--out", "{tmp}/e"], "V9", allow=("torch",), id="eval-unknown-task"),
    row(V, ["eval", "--episodes-per-scene", "0", "--out", "{tmp}/e"], "--episodes-per-scene", allow=("torch",),
        id="eval-episodes-0"),
    row(V, ["eval", "--seg", "pred", "--segmenter", "{tmp}/none", "--out", "{tmp}/e"], "no segmenter checkpoint",
        allow=("torch",), id="eval-seg-pred-no-model"),
    row(V, ["eval", "--seg", "dino", "--out", "{tmp}/e"], "gt or pred", allow=("torch",), id="eval-seg-dino"),
    # --- vilabot perception
    row(V, ["perception", "eval", "--checkpoint", "{tmp}/none"], "no segmenter checkpoint", id="perception-eval-no-model"),
    row(V, ["perception", "eval", "--checkpoint", "{badseg}"], "not a segmenter config", id="perception-eval-broken-model"),
    row(V, ["perception", "eval", "--views-per-home", "0"], "--views-per-home", id="perception-eval-views-0"),
    row(V, ["perception", "train", "--steps", "0", "--out", "{tmp}/p"], "--steps", id="perception-train-steps-0"),
    row(V, ["perception", "train", "--out", "{file}"], "not a folder", id="perception-train-out-a-file"),
    row(V, ["perception", "train", "--lr", "0", "--out", "{tmp}/p"], "--lr", id="perception-train-lr-0"),
    row(V, ["perception", "train", "--init", "{tmp}/none", "--out", "{tmp}/p"], "no segmenter checkpoint",
        id="perception-train-init-missing"),
    row(V, ["perception", "train", "--focus", "1.5", "--out", "{tmp}/p"], "--focus", id="perception-train-focus-1.5"),
    row(V, ["perception", "train", "--weight-c", "1", "--out", "{tmp}/p"], "--weight-c", id="perception-train-weight-c-1"),
    row(V, ["perception", "train", "--eval-every", "0", "--out", "{tmp}/p"], "--eval-every",
        id="perception-train-eval-every-0"),
    row(V, ["perception", "segments", "--steps", "0"], "--steps", id="perception-segments-steps-0"),
    row(V, ["perception", "segments", "--weight", "-1"], "--weight", id="perception-segments-weight-negative"),
    row(V, ["perception", "segments", "--checkpoint", "{tmp}/none"], "no segmenter checkpoint",
        id="perception-segments-no-model"),
    row(V, ["perception", "frobnicate"], "invalid choice", id="perception-unknown-subcommand"),
    row(V, ["eval", "--caster-backend", "vulkan", "--out", "{tmp}/e"], "vulkan", allow=("torch",),
        id="eval-caster-vulkan"),
    row(V, ["eval", "--planner", "llm", "--out", "{tmp}/e"], "--llm-url", allow=("torch",), id="eval-llm-no-url"),
    row(V, ["eval", "--out", "{file}"], "file", allow=("torch",), id="eval-out-a-file"),
    # It builds the 11 test homes (about a minute here) before it fails: a short timeout stands
    # for "answered in a few seconds".
    row(V, ["eval", "--out", "{file}/e"], "file", allow=("torch",), alone=15,
        id="eval-out-under-a-file"),
    # --- train/rsl_train.py
    row(T, ["--scenes", "nosuchhome", "--out", "{tmp}/run"], "unknown home", id="train-unknown-home"),
    row(T, ["--scenes", "train_000", "--scenes-dir", "{tmp}/nodir", "--out", "{tmp}/run"], "no such folder",
        id="train-scenes-dir-missing"),
    row(T, ["--iterations", "0", "--out", "{tmp}/run"], "--iterations", id="train-iterations-0"),
    row(T, ["--iterations", "-3", "--out", "{tmp}/run"], "--iterations", id="train-iterations-negative"),
    row(T, ["--iterations", "many", "--out", "{tmp}/run"], "invalid int", id="train-iterations-not-a-number"),
    row(T, ["--steps-per-env", "0", "--out", "{tmp}/run"], "--steps-per-env", id="train-steps-per-env-0"),
    row(T, ["--num-envs", "1", "--steps-per-env", "1", "--out", "{tmp}/run"], "mini-batches",
        id="train-rollout-smaller-than-mini-batches"),
    row(T, ["--num-envs", "0", "--out", "{tmp}/run"], "--num-envs", id="train-num-envs-0"),
    row(T, ["--save-interval", "0", "--out", "{tmp}/run"], "--save-interval", id="train-save-interval-0"),
    row(T, ["--max-episode-steps", "0", "--out", "{tmp}/run"], "--max-episode-steps", id="train-episode-steps-0"),
    row(T, ["--torch-threads", "-1", "--out", "{tmp}/run"], "--torch-threads", id="train-torch-threads-negative"),
    row(T, ["--skill", "nope", "--out", "{tmp}/run"], "invalid choice", id="train-unknown-skill"),
    row(T, ["--image", "64by48", "--out", "{tmp}/run"], "--image", id="train-image-not-wxh"),
    row(T, ["--image", "4x3", "--out", "{tmp}/run"], "--image", id="train-image-too-small"),
    row(T, ["--resume", "{tmp}/nosuchrun", "--out", "{tmp}/run"], "--resume", id="train-resume-missing"),
    row(T, ["--resume", "{tmp}", "--out", "{tmp}/run"], "no model_", id="train-resume-folder-without-models"),
    row(T, ["--resume", "{file}", "--out", "{tmp}/run"], "not a torch checkpoint", id="train-resume-not-a-checkpoint"),
    row(T, ["--resume", "{junkpt}", "--out", "{tmp}/run"], "not a torch checkpoint", id="train-resume-junk-pt"),
    row(T, ["--device", "tpu", "--out", "{tmp}/run"], "invalid choice", id="train-device-tpu"),
    row(T, ["--seg", "dino", "--out", "{tmp}/run"], "invalid choice", id="train-seg-dino"),
    row(T, ["--out", "{file}/run"], "is a file", id="train-out-under-a-file"),
    row(T, ["--out", "{file}"], "not a folder", id="train-out-a-file"),
    row(T, ["--device", "cuda", "--scenes", "box_home", "--out", "{tmp}/run"], "cuda", allow=("torch",), alone=60,
        marks=pytest.mark.skipif(HAS_CUDA, reason="this machine has CUDA: the run would train"),
        id="train-cuda-without-a-gpu"),
]


# Also alone, as a user types them: one row of each entry point's kinds of check.
for _id in ("render-out-nonexistent-folder", "show-out-not-png", "demo-missing-scene", "train-iterations-0",
            "train-unknown-home", "unknown-command"):
    _i = next(i for i, r in enumerate(BAD_INPUT) if r.id == _id)
    BAD_INPUT[_i] = dataclasses.replace(BAD_INPUT[_i], alone=60)


def group_of(r: Row) -> str:
    return "train" if r.entry == T else {"scene": "scenes", "plan-eval": "plan", "eval": "skill-eval"}.get(
        r.argv[0], r.argv[0])


assert all(r.alone for r in BAD_INPUT if r.marks), "a marked row runs alone: a group cannot carry its mark"
GROUPS: dict[str, list[Row]] = {}
for _r in BAD_INPUT:
    if _r.alone is None:
        GROUPS.setdefault(group_of(_r), []).append(_r)


def problems(r: Row, rc, out: str, err: str, modules, left) -> list[str]:
    """What is wrong with how a bad input was answered (nothing, if all is well)."""
    lines = err.splitlines()
    found = []
    if rc != 2:
        found.append(f"exit status {rc}, not 2")
    if "Traceback" in err:
        found.append("a traceback")
    if len(lines) != 1:
        found.append(f"{len(lines)} lines on stderr, not 1")
    elif r.match not in lines[0] or ": error: " not in lines[0]:
        found.append(f"the line does not say {r.match!r}")
    if out:
        found.append("output on stdout")
    if left:
        found.append(f"left behind {sorted(left)}")
    if Path("/nonexistent").exists():
        found.append("made /nonexistent")
    heavy = [m for m in HEAVY if m in modules and m not in r.allow]
    if heavy:
        found.append(f"loaded {heavy} before answering")
    return [f"{r.id}: {'; '.join(found)}\n    stderr: {err[-1500:]!r}"] if found else []


@pytest.mark.parametrize("group", list(GROUPS))
def test_bad_input_is_one_line_exit_2_nothing_written_nothing_heavy(sandbox, group):
    rows = GROUPS[group]
    work = Path(sandbox["tmp"])
    batch = [[r.entry, [a.format(**sandbox) for a in r.argv]] for r in rows]
    done = subprocess.run([sys.executable, "-c", BATCH_DRIVER, json.dumps(batch), str(work)], cwd=work,
                          env=child_env(work), capture_output=True, text=True, timeout=240, check=False)
    assert done.returncode == 0, done.stderr[-3000:]
    results = json.loads(done.stdout.splitlines()[-1])
    found = [p for r, res in zip(rows, results, strict=True)
             for p in problems(r, res["rc"], res["out"], res["err"], res["modules"], res["left"])]
    assert not found, "\n".join(found)


@pytest.mark.parametrize("r", [pytest.param(r, marks=r.marks, id=r.id) for r in BAD_INPUT if r.alone])
def test_bad_input_alone_in_its_process(sandbox, r):
    work = Path(sandbox["tmp"])
    before = tree(work)
    try:
        ran = run(r.entry, [a.format(**sandbox) for a in r.argv], work, timeout=r.alone)
    except subprocess.TimeoutExpired:
        pytest.fail(f"no answer within {r.alone} s")
    found = problems(r, ran.rc, ran.out, ran.err, ran.modules, tree(work) - before)
    assert not found, "\n".join(found)


# ------------------------------------------------------------------------- a default run is quiet


@pytest.mark.parametrize("backend, extra", [("taichi", ["--yaw", "1e300"]), ("warp", [])], ids=["taichi", "warp"])
def test_a_default_render_prints_only_its_own_line(tmp_path, backend, extra):
    """No Taichi banner, no "wrapped sys.stdout", no CUDA-driver warning, no numpy overflow
    warning (a yaw of 1e300 degrees is a direction like any other)."""
    (tmp_path / "tiny.usda").write_text(TINY_USDA)
    ran = run("vilabot", ["render", "tiny.usda", "--eye", "0", "0", "1.5", "--width", "32", "--height", "24",
                          "--backend", backend, *extra, "--out", "v.npz"], tmp_path)
    assert ran.rc == 0, ran.err[-2000:]
    assert ran.err == ""
    line = f"v.npz: 32x24, backend {backend}, 100% of pixels hit (the camera is outside the scene's bounds)"
    assert ran.out.splitlines() == [line]
    assert (tmp_path / "v.npz").stat().st_size > 0


def test_verbose_brings_the_library_banners_back(tmp_path):
    (tmp_path / "tiny.usda").write_text(TINY_USDA)
    ran = run("vilabot", ["render", "tiny.usda", "--eye", "0", "0", "1.5", "--width", "8", "--height", "6",
                          "--backend", "taichi", "--out", "v.npz", "--verbose"], tmp_path)
    assert ran.rc == 0, ran.err[-2000:]
    assert "[Taichi]" in ran.err
    assert len(ran.out.splitlines()) == 1  # banners never reach stdout: it carries results


def test_scenes_info_into_a_closed_pipe_stops_quietly(tmp_path):
    """`vilabot scenes info X | head -2`: the reader has gone; no BrokenPipeError."""
    env = child_env(tmp_path)
    proc = subprocess.Popen([sys.executable, "-c", DRIVER, "vilabot", "scenes", "info", str(DEMO)], cwd=tmp_path,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    proc.stdout.close()  # before it writes a line
    err = proc.stderr.read()
    proc.wait(timeout=120)
    assert err == "" and proc.returncode == 141


def test_configure_process_sets_the_process_environment(tmp_path):
    probe = ("import json, os, warnings; from vilabot_warp.runtime import configure_process; "
             "configure_process(verbose={v}); print(json.dumps(dict(os.environ)))")
    for verbose in (False, True):
        done = subprocess.run([sys.executable, "-c", probe.format(v=verbose)], env=child_env(tmp_path),
                              capture_output=True, text=True, check=True, timeout=60)
        env = json.loads(done.stdout)
        assert (env["TI_SKIP_VERSION_CHECK"], env["HF_HUB_OFFLINE"], env["TRANSFORMERS_OFFLINE"]) == ("ON", "1", "1")
        assert (env.get("HF_HUB_DISABLE_PROGRESS_BARS") == "1") is not verbose
        assert (env.get("ENABLE_TAICHI_HEADER_PRINT") == "0") is not verbose
        assert (env.get("VILABOT_VERBOSE") == "1") is verbose


def test_configure_process_defaults_to_one_torch_thread_and_keeps_a_users_choice(tmp_path):
    probe = ("from vilabot_warp.runtime import configure_process; configure_process(); "
             "import torch; print(torch.get_num_threads())")
    for given, expected in ((None, "1"), ("2", "2")):
        env = {k: v for k, v in child_env(tmp_path).items() if k != "OMP_NUM_THREADS"}
        if given is not None:
            env["OMP_NUM_THREADS"] = given
        done = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True, check=True,
                              timeout=120)
        assert done.stdout.strip() == expected


# ------------------------------------------------------------------------------ help and tables


def test_help_names_every_stage_and_describes_every_option():
    from train.rsl_train import build_parser as train_parser
    from vilabot_warp.cli import build_parser

    parser = build_parser()
    assert "FindPer" in parser.format_help()
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices
    assert "FindPer" in commands["demo"].format_help()
    scenes = next(a for a in commands["scenes"]._actions if isinstance(a, argparse._SubParsersAction)).choices
    assert commands["scene"] is commands["scenes"] and set(scenes) == {"build", "samples", "show", "info"}
    ours = [commands["render"], commands["demo"], *scenes.values(), train_parser()]
    for p in ours:
        for action in p._actions:
            assert action.help, f"{p.prog} {action.option_strings or action.dest} has no help"
    assert "(default: 100)" in train_parser().format_help()  # --iterations


def test_command_table_names_the_module_that_registers_each_command():
    from vilabot_warp import cli

    registered = {}
    for module in cli.COMMAND_MODULES:
        parser = cli.build_parser((module,))
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        registered.update({name: module for name in sub.choices})
    assert registered == cli.COMMANDS


def test_tables_kept_beside_their_sources_agree():
    from train.rsl_train import SKILL_NAMES
    from vilabot_warp.paths import USD_SUFFIXES
    from vilabot_warp.scene.usd_loader import USD_SUFFIXES as LOADER_SUFFIXES
    from vilabot_warp.sensors.caster import BACKENDS
    from vilabot_warp.sensors.cli import BACKENDS as CLI_BACKENDS
    from vilabot_warp.skills.registry import SKILLS

    assert set(SKILL_NAMES) == set(SKILLS)
    assert USD_SUFFIXES == LOADER_SUFFIXES
    assert CLI_BACKENDS == BACKENDS


def test_the_landed_train_config_is_the_runner_dict_rsl_rl_was_given_before():
    # TrainConfig.landed is the benchmark's baseline (kernels/bench_train.py): the config as it was.
    from train.config import TrainConfig
    from train.rsl_train import train_config

    cnn = {"output_channels": [16, 32, 32], "kernel_size": [8, 4, 3], "stride": [4, 2, 2],
           "activation": "elu", "global_pool": "avg"}
    model = {"class_name": "rsl_rl.models:CNNModel", "hidden_dims": [128, 64], "activation": "elu", "cnn_cfg": cnn}
    groups = ["image", "proprio", "goal"]
    before = {  # train/rsl_train.py's train_config(7, 16, 10, True) before the dataclass
        "num_steps_per_env": 16,
        "save_interval": 10,
        "obs_groups": {"actor": groups, "critic": groups},
        "actor": {**model, "distribution_cfg": {
            "class_name": "vilabot_warp.env.categorical:CategoricalDistribution", "num_categories": 7}},
        "critic": dict(model),
        "algorithm": {"class_name": "PPO", "learning_rate": 3e-4, "num_learning_epochs": 4,
                      "num_mini_batches": 4, "clip_param": 0.2, "gamma": 0.99, "lam": 0.95,
                      "value_loss_coef": 1.0, "entropy_coef": 0.01, "max_grad_norm": 1.0,
                      "desired_kl": 0.01, "schedule": "adaptive"},
        "check_for_nan": True,
    }
    config = TrainConfig.landed(7, has_goal=True, steps_per_env=16, save_interval=10)
    assert json.dumps(config.runner_dict()) == json.dumps(before)  # the same keys, in the same order
    assert train_config(7, 16, 10, True) == TrainConfig.for_skill(7, True, 16, 10).runner_dict()
    assert config.runner_dict() == json.loads(json.dumps(dataclasses.asdict(config)))
    assert TrainConfig.for_skill(4, has_goal=False).obs_groups["actor"] == ["image", "proprio"]
    with pytest.raises(dataclasses.FrozenInstanceError):
        config.save_interval = 1
