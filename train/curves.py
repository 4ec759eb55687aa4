"""A training-curve PNG from a run's TensorBoard scalars.

    python train/curves.py runs/dagger/find_per checkpoints/find_per/curve.png

``plot_training_curve(log_dir, png)`` reads every scalar in the event files under ``log_dir``
(tensorboard's ``EventAccumulator``) and draws one panel per tag against the iteration.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

if not __package__:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

#: The tags drawn first, when present (the rest follow in name order).
PREFERRED = ("episodes/student_success", "dagger/student_agreement", "dagger/train_loss", "dagger/beta",
             "Train/mean_reward", "Train/mean_episode_length")


def read_scalars(log_dir) -> dict[str, tuple[list[int], list[float]]]:
    """tag -> (steps, values) of every scalar logged under ``log_dir``."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    acc = EventAccumulator(str(log_dir), size_guidance={"scalars": 0})
    acc.Reload()
    return {tag: ([e.step for e in acc.Scalars(tag)], [e.value for e in acc.Scalars(tag)])
            for tag in acc.Tags().get("scalars", [])}


def plot_training_curve(log_dir, png, title: str | None = None, max_panels: int = 6) -> list[str]:
    """Write ``png`` with up to ``max_panels`` scalar panels of ``log_dir``; the tags drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scalars = read_scalars(log_dir)
    if not scalars:
        raise ValueError(f"no TensorBoard scalars under {log_dir}")
    tags = [t for t in PREFERRED if t in scalars] + sorted(t for t in scalars if t not in PREFERRED)
    tags = tags[:max_panels]
    cols = min(3, len(tags))
    rows = math.ceil(len(tags) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.0 * rows), squeeze=False)
    for ax, tag in zip(axes.flat, tags):
        steps, values = scalars[tag]
        ax.plot(steps, values, marker="." if len(steps) < 60 else None)
        ax.set_title(tag, fontsize=9)
        ax.set_xlabel("iteration", fontsize=8)
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(tags):]:
        ax.axis("off")
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=90)
    plt.close(fig)
    return tags


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print("usage: python train/curves.py LOG_DIR OUT.png", file=sys.stderr)
        sys.exit(2)
    print("\n".join(plot_training_curve(sys.argv[1], sys.argv[2], title=Path(sys.argv[1]).name)))
