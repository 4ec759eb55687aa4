"""rsl-rl's torch.distributed training under torchrun, 2 local CPU processes (gloo): the ranks
step different episodes and end with the same weights, the averaged update's."""

import json
import os
import subprocess
import sys
from pathlib import Path

import torch

REPO = Path(__file__).resolve().parents[2]

# Runs train/rsl_train.py's main in each process and saves that process's final actor, so the
# test can compare the ranks (only rank 0 writes checkpoints).
WRAPPER = """
import os, sys, torch
sys.path.insert(0, {repo!r})
from train import runner
learn = runner.HomeRunner.learn
def learn_and_dump(self, *args, **kwargs):
    learn(self, *args, **kwargs)
    torch.save({{"actor": self.alg.actor.state_dict(), "seed": self.env.env.cfg.seed}},
               os.path.join({out!r}, "rank" + os.environ["RANK"] + ".pt"))
runner.HomeRunner.learn = learn_and_dump
from train.rsl_train import main
sys.exit(main(sys.argv[1:]))
"""


def test_torchrun_two_cpu_processes_average_their_updates(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    script = tmp_path / "wrapper.py"
    script.write_text(WRAPPER.format(repo=str(REPO), out=str(out)))
    torchrun = Path(sys.executable).with_name("torchrun")
    cmd = [str(torchrun), "--nproc-per-node", "2", "--master-port", "29517", str(script),
           "--skill", "find_per", "--scenes", "box_home", "--num-envs", "2", "--steps-per-env", "4",
           "--iterations", "2", "--image", "48x36", "--out", str(out)]
    env = {**os.environ, "PYTHONPATH": str(REPO), "OMP_NUM_THREADS": "1"}
    ran = subprocess.run(cmd, check=False, capture_output=True, text=True, env=env, timeout=300, cwd=REPO)
    assert ran.returncode == 0, ran.stderr[-3000:]
    conf = json.loads((out / "config.json").read_text())
    assert conf["run"]["world_size"] == 2
    r0, r1 = (torch.load(out / f"rank{r}.pt", weights_only=False) for r in (0, 1))
    assert (r0["seed"], r1["seed"]) == (0, 1)  # each rank draws its own episodes
    final = torch.load(out / "model_1.pt", weights_only=False)["actor_state_dict"]
    before = torch.load(out / "model_0.pt", weights_only=False)["actor_state_dict"]
    for k, v in final.items():
        assert torch.equal(r0["actor"][k], v) and torch.equal(r1["actor"][k], v), k
    assert any(not torch.equal(before[k], v) for k, v in final.items())  # it did learn in between
    # Only rank 0 printed progress lines.
    assert sum(ln.startswith("it ") for ln in ran.stdout.splitlines()) == 2
