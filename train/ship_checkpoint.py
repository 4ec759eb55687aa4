"""Copy a DAgger run's policy into ``checkpoints/<skill>/`` with its config, curve and README.

    python train/ship_checkpoint.py runs/dagger/find_per --iteration 20 --command "python train/dagger_train.py ..." \
        --note "shared 2-core VM, load ~7"

A PPO fine-tune of a shipped DAgger actor (``rsl_train.py --warm-start checkpoints/<skill>``) is
shipped the same way; its README then keeps the DAgger stage's (the first stage of the recipe),
and that stage's curve as ``dagger_curve.png``.

Takes ``model_<iteration>.pt`` (default: the newest) without its optimizer state as ``policy.pt``,
``config.json`` as it is, draws ``curve.png`` from the TensorBoard scalars up to that iteration
(``train/curves.py``), and writes ``README.md``: the command, the iteration, the training loop's
wall time (the sum of the logged iteration times) and the note on the machine.
"""

from __future__ import annotations

import argparse
import json
import platform
import shutil
import sys
from pathlib import Path

if not __package__:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from train.curves import plot_training_curve, read_scalars  # noqa: E402


def ship(run: Path, iteration: int | None, command: str, note: str, dest_root: Path = Path("checkpoints")) -> Path:
    import torch

    models = sorted(run.glob("model_*.pt"), key=lambda p: int(p.stem.split("_")[1]))
    model = run / f"model_{iteration}.pt" if iteration is not None else models[-1]
    state = torch.load(model, map_location="cpu", weights_only=False)
    conf = json.loads((run / "config.json").read_text())
    skill = conf["env"]["skill"]
    dest = dest_root / skill
    dest.mkdir(parents=True, exist_ok=True)
    if conf.get("run", {}).get("warm_start"):
        return _ship_fine_tune(run, state, conf, dest, command, note)
    torch.save({k: v for k, v in state.items() if k != "optimizer_state_dict"}, dest / "policy.pt")
    shutil.copy(run / "config.json", dest / "config.json")
    it = int(state["iter"])
    scalars = read_scalars(run)
    steps, times = scalars.get("perf/iteration_s", ([], []))
    loop_s = sum(t for s, t in zip(steps, times) if s <= it)
    steps_sr, sr = scalars.get("episodes/student_success", ([], []))
    fields = conf.get("run", {}).get("teacher") == "fields"
    # Each skill's memory teacher (field_teacher.memory_teacher), the file it lives in and what it reads.
    name, source, reads = {
        "gaze_at_obj": ("the aim teacher", "aim_teacher.py",
                        "its aim features: the object in view, the lattice direction that hits it"),
        "place_obj": ("the place teacher", "place.py",
                      "the classical PlaceObj's tests of its depth, segmentation, pose and joints, decided"),
    }.get(skill, ("the field teacher", "field_teacher.py", "its fields, their bearings, its map"))
    teacher = name if fields else "the classical controller"
    plot_training_curve(run, dest / "curve.png", title=f"{skill}: DAgger from {teacher}")
    why = (f"\n- Teacher: `skills/learned/{source}` (`--teacher fields`), which decides from the\n"
           f"  student's own memory ({reads}), so its labels can be imitated;\n"
           "  its own score: `vilabot skill-eval --skill " + skill + " --policy field-teacher`.") if fields else ""
    (dest / "README.md").write_text(f"""# {skill}: learned policy (DAgger warm start from {teacher})

- Command (run from the repository root, `.venv` active):

      {command}

- Shipped: `policy.pt` = `model_{it}.pt` of that run ({it} iterations), without the optimizer state;
  `config.json` is the run's (env, train, memory, action_names, channels, run).{why}
- Training loop wall time to iteration {it}: {loop_s:.0f} s ({loop_s / 60:.1f} min; the sum of the logged
  iteration times, plus about half a minute of set-up: homes, Warp kernels).
- Machine: {platform.machine()} CPU VM, 2 cores, no GPU, {note}.
- Train homes only (`scenes_usd/splits.json` train split); the student saw
  {len(sr)} iterations with student-driven episodes ending, last student success
  on the train homes {sr[-1] if sr else float('nan'):.2f}.
- `curve.png`: the TensorBoard scalars (student success on the train homes, agreement with the
  teacher on every visited state, the imitation loss, beta).

Evaluate: `vilabot skill-eval --skill {skill} --policy checkpoints/{skill} --split test --episodes 110 --json`.
""")
    return dest


def _ship_fine_tune(run: Path, state: dict, conf: dict, dest: Path, command: str, note: str) -> Path:
    """``ship`` for a PPO fine-tune: its policy and config, its curve, and a README of both stages."""
    import torch

    warm = Path(conf["run"]["warm_start"])
    first_stage = (warm / "README.md").read_text() if (warm / "README.md").is_file() else ""
    if (warm / "curve.png").is_file() and warm.resolve() == dest.resolve():
        shutil.copy(warm / "curve.png", dest / "dagger_curve.png")
    torch.save({k: v for k, v in state.items() if k != "optimizer_state_dict"}, dest / "policy.pt")
    shutil.copy(run / "config.json", dest / "config.json")
    it = int(state["iter"])
    scalars = read_scalars(run)
    loop_s = sum(t for key in ("Perf/collection_time", "Perf/learning_time")
                 for s, t in zip(*scalars.get(key, ([], [])), strict=True) if s <= it)
    skill = conf["env"]["skill"]
    plot_training_curve(run, dest / "curve.png", title=f"{skill}: PPO fine-tune of the DAgger actor")
    stage = first_stage.split("\n", 1)[1] if first_stage.startswith("# ") else first_stage
    stage = "\n".join(line for line in stage.splitlines() if not line.startswith("Evaluate:")).rstrip() + "\n"
    (dest / "README.md").write_text(f"""# {skill}: learned policy (DAgger warm start, then a PPO fine-tune)

## Stage 2: PPO fine-tune (rsl-rl), the shipped `policy.pt`

- Command (run from the repository root, `.venv` active):

      {command}

- Shipped: `policy.pt` = `model_{it}.pt` of that run ({it + 1} PPO iterations: rsl-rl numbers them
  from 0), without the optimizer state; `config.json` is the run's (env, train: the DAgger actor
  and a critic that also reads `privileged`, memory, run).
- Training loop wall time to iteration {it}: {loop_s:.0f} s ({loop_s / 60:.1f} min; rsl-rl's logged collection
  and learning times, plus about a minute of set-up: homes, Warp kernels).
- Machine: {platform.machine()} CPU VM, 2 cores, no GPU, {note}.
- `curve.png`: the TensorBoard scalars of this stage (rsl-rl's mean reward and episode length,
  the success rate of the episodes that ended each iteration).

## Stage 1: the DAgger warm start it started from (`{warm}` as it was; its curve: `dagger_curve.png`)
{stage}
Evaluate: `vilabot skill-eval --skill {skill} --policy checkpoints/{skill} --split test --episodes 110 --json`.
""")
    return dest


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("run", type=Path)
    p.add_argument("--iteration", type=int, default=None)
    p.add_argument("--command", required=True)
    p.add_argument("--note", required=True)
    a = p.parse_args()
    print(ship(a.run, a.iteration, a.command, a.note))
    return 0


if __name__ == "__main__":
    sys.exit(main())
