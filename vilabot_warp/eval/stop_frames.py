"""How many pixels of its target a Find skill's frame shows when it stops, with gt labels.

    python -m vilabot_warp.eval.stop_frames --skill find_per [--split val] [--episodes 44] [--json]

``--seg pred`` looks at a stop again (``NavConfig.verify_stop_px``): the Find skills stop at
their target only while the frame shows at least that many pixels of it. How many is set by what
a right stop looks like with ground-truth labels, on the validation homes (training homes the
skills' training leaves out; the test homes play no part): the classical controller runs with gt,
and for every successful stop the frame's pixels of the target channel (the person, the goal
object, the target receptacle) are counted. The threshold is ``SHARE`` of the smallest of them
(``verify_threshold``: of those that show the target at all): a true target seen through the segmenter (person recall 0.73 at its confidence threshold) shows far
more, and a false detection left in the map by an earlier frame is mostly a small blob (with pred,
FindPer's wrong stops on the validation homes showed 3 to 2,000 person pixels, its right ones 736
and more).
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

#: The share of the smallest right stop's target pixels that a stop with pred must show.
SHARE = 0.1


def stop_frame_pixels(skill: str, split: str = "val", episodes: int = 44, seed: int = 0,
                      progress: bool = True) -> list[dict]:
    """One row per episode of the classical ``skill`` with gt labels in ``split``'s homes:
    ``home``, ``success``, ``stopped`` (not a time-out) and ``target_px``, the first mapped
    channel's pixels in the frame the episode's last action was chosen from."""
    from vilabot_warp.eval.homes import split_scenes
    from vilabot_warp.eval.skill_eval import make_eval_env, make_policy, run_episodes

    names, home_seed = split_scenes(split)
    env = make_eval_env(skill, names, len(names), "gt", None, None, seed, home_seed, progress=progress)
    act, reset = make_policy("heuristic", env)
    channel = 1 + env.task.channels.index(act.__self__.mapped_channels[0])
    rows: list[dict] = []

    def target_px(obs):  # the frame the last action was chosen from
        return (obs["image"][:, channel] > 0).flatten(1).sum(1).cpu().numpy()

    def episode_done(i, px, extras):
        rows.append({"home": names[i], "success": bool(extras["episode_stats"]["success"][i]),
                     "stopped": not bool(extras["time_outs"][i]), "target_px": int(px[i])})

    run_episodes(env, act, reset, episodes, f"stop frames {skill}", progress, target_px, episode_done)
    return rows


def verify_threshold(rows: list[dict], share: float = SHARE) -> int:
    """``share`` of the fewest target pixels of a successful stop that shows its target (at
    least 1). A right stop whose frame shows none of it was made on what the map remembers (a
    small object below the view from close by: 3 of FindObj's 41 on the validation homes) and
    says nothing of the size."""
    right = [r["target_px"] for r in rows if r["success"] and r["target_px"] > 0]
    if not right:
        raise ValueError("no successful stop to measure")
    return max(1, int(share * min(right)))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--skill", required=True, choices=("find_per", "find_obj", "find_tar"))
    parser.add_argument("--split", default="val", help="homes to measure in (default val)")
    parser.add_argument("--episodes", type=int, default=44, help="episodes (default 44, 4 a validation home)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error(f"--episodes must be >= 1, got {args.episodes}")
    rows = stop_frame_pixels(args.skill, args.split, args.episodes)
    if not any(r["success"] and r["target_px"] > 0 for r in rows):
        print(f"stop_frames: no successful {args.skill} stop in {len(rows)} episodes shows its target; "
              "nothing to size the threshold by", file=sys.stderr)
        return 2
    right = sorted(r["target_px"] for r in rows if r["success"])
    shown = [px for px in right if px > 0]
    result = {"skill": args.skill, "split": args.split, "episodes": len(rows), "successes": len(right),
              "right_stop_px": right, "verify_stop_px": verify_threshold(rows)}
    if args.json:
        print(json.dumps(result))
    else:
        print(f"{args.skill} on {args.split}: {len(right)} successful stops of {len(rows)}; their frames show "
              f"{right[0]}..{right[-1]} target pixels (median {int(np.median(right))}); "
              f"verify_stop_px = {SHARE} x {shown[0]} = {result['verify_stop_px']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
