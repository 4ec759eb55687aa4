"""Training the segmenter on a ``SegmentationSet``, and scoring a segmenter on one.

``train_segmenter`` writes a checkpoint folder: ``segmenter.pt`` and ``config.json`` (what
``segmenter.load_segmenter`` reads), ``color_baseline.npy`` (the colour-only baseline fitted on the
same renders), ``curve.png`` and ``train_log.json`` (loss and held-out mIoU by step). It saves
``resume.pt`` every ``save_every`` steps and picks it up when started again with the same
arguments, so a killed run loses at most that many steps; the file is removed at the end.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from vilabot_warp.conventions import CAMERA_HFOV_DEG
from vilabot_warp.errors import UserError
from vilabot_warp.perception.color_baseline import fit_color_baseline
from vilabot_warp.perception.metrics import confusion, scores
from vilabot_warp.perception.segmenter import CONFIG, WEIGHTS, segment


@dataclass(frozen=True)
class TrainSettings:
    """Attributes:
        steps: optimiser steps (batches).
        batch: images a step.
        width: the U-Net's first-level channels.
        lr: AdamW's peak learning rate (one-cycle schedule).
        use_depth: feed depth as a fourth channel.
        val_fraction: views held out of training for the curve's mIoU.
        eval_every, save_every: steps between held-out scores and between resume files.
        seed: torch's seed and the batch order's.
        threads: torch threads.
        crop: (height, width) of the random crop a training image is cut to (the network is fully
            convolutional, so it runs on whole images after); None trains on whole images.
        focus: share of the crops centred on a pixel of a class drawn uniformly from the classes in
            the image (the rest are placed uniformly): small objects get into the crops as often as
            walls do.
        weight_c: the class weights' c (``class_weights``): nearer 1 weighs rare classes more.
        stem_stride: the U-Net's first stride (2: it thinks at half resolution).
        vocabulary: "all", or "home": the loss's softmax runs over each view's home vocabulary
            only (``perception.vocabulary``), as ``--seg pred`` then runs it, so the network need
            not tell apart classes no home of the view has together (an apple from an orange in a
            home without oranges) and spends itself on those it does.
        max_wall_s: 0, or training stops once it has run this long (the wall time the issue
            allows a model is a budget; the config then says ``steps_done`` < ``steps``).
    """

    steps: int = 4000
    batch: int = 16
    width: int = 16
    lr: float = 1e-2
    use_depth: bool = True
    val_fraction: float = 0.05
    eval_every: int = 1000
    save_every: int = 50
    seed: int = 0
    threads: int = 1
    crop: tuple[int, int] | None = (64, 80)
    focus: float = 0.5
    weight_c: float = 1.02
    stem_stride: int = 2
    vocabulary: str = "all"
    max_wall_s: float = 0.0


def class_weights(label: np.ndarray, num_classes: int, c: float = 1.1) -> np.ndarray:
    """(C,) float32 cross-entropy weights 1 / ln(c + pixel frequency) (ENet's rule). With c = 1.1
    they run from about 2.6 (walls) to 10.5 (the rarest object); with c = 1.02, the default since
    the mIoU counts every class alike, from about 3 to about 50, so small objects weigh more
    without walls and floors being ignored (README, "Perception", has the comparison)."""
    freq = np.bincount(np.asarray(label).ravel(), minlength=num_classes).astype(np.float64)
    freq /= max(freq.sum(), 1.0)
    w = 1.0 / np.log(c + freq)
    w[0] = 0.0  # no return: nothing to learn (the segmenter reads depth 0 as class 0)
    return w.astype(np.float32)


def _focus_origin(label: np.ndarray, crop: tuple[int, int], rng: np.random.Generator) -> tuple[int, int]:
    """Top-left corner of a ``crop`` window of the (H, W) ``label`` image centred (+- a quarter
    of the window) on a random pixel of a class drawn uniformly from those in it (not class 0)."""
    present = np.nonzero(np.bincount(label.ravel(), minlength=1)[1:])[0] + 1
    (h, w), (ch, cw) = label.shape, crop
    if len(present) == 0:
        return int(rng.integers(0, h - ch + 1)), int(rng.integers(0, w - cw + 1))
    rows, cols = np.nonzero(label == present[rng.integers(len(present))])
    k = rng.integers(len(rows))
    r = rows[k] - ch // 2 + rng.integers(-(ch // 4), ch // 4 + 1)
    c = cols[k] - cw // 2 + rng.integers(-(cw // 4), cw // 4 + 1)
    return int(np.clip(r, 0, h - ch)), int(np.clip(c, 0, w - cw))


def held_out_split(num_views: int, settings: TrainSettings) -> tuple[np.ndarray, np.ndarray]:
    """(held-out, training) view indices, each sorted: ``settings.val_fraction`` of the views,
    drawn with ``settings.seed`` (what the curve's mIoU and ``perception.confidence`` read)."""
    order = np.random.default_rng(settings.seed).permutation(num_views)
    n_val = round(settings.val_fraction * num_views)
    return np.sort(order[:n_val]), np.sort(order[n_val:])


def held_out_views(data, settings: TrainSettings):
    """The views of ``data`` (a ``SegmentationSet``) that training with ``settings`` holds out."""
    return _views(data, held_out_split(len(data), settings)[0])


def _views(data, idx: np.ndarray):
    """The views ``idx`` of ``data``, a ``SegmentationSet`` of the same homes."""
    from vilabot_warp.perception.dataset import SegmentationSet

    return SegmentationSet(rgb=data.rgb[idx], depth=data.depth[idx], label=data.label[idx], pitch=data.pitch[idx],
                           scene=data.scene[idx], homes=data.homes)


def predict(segmenter, data, batch: int = 32) -> np.ndarray:
    """(N, H, W) class ids of every view of ``data`` (a ``SegmentationSet``)."""
    out = np.zeros(data.label.shape, np.int64)
    for a in range(0, len(data), batch):
        out[a:a + batch] = segment(segmenter, data.rgb[a:a + batch], data.depth[a:a + batch].astype(np.float32),
                                   data.pitch[a:a + batch])
    return out


def evaluate(segmenter, data, class_names, goal_classes, batch: int = 32, vocabulary: np.ndarray | None = None) -> dict:
    """``metrics.scores`` of ``segmenter`` on ``data``, accumulated batch by batch; ``vocabulary``
    (homes, C) bool, where given, is each home's (``perception.vocabulary``), row ``data.scene``."""
    conf = np.zeros((len(class_names),) * 2, np.int64)
    for a in range(0, len(data), batch):
        rows = None if vocabulary is None else vocabulary[np.asarray(data.scene[a:a + batch], np.int64)]
        pred = segment(segmenter, data.rgb[a:a + batch], data.depth[a:a + batch].astype(np.float32),
                       data.pitch[a:a + batch], rows)
        conf += confusion(data.label[a:a + batch], pred, len(class_names))
    return scores(conf, tuple(class_names), tuple(goal_classes))


def _plot_curve(log: list, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    steps = [r["step"] for r in log if "loss" in r]
    loss = [r["loss"] for r in log if "loss" in r]
    vsteps = [r["step"] for r in log if "val_miou" in r]
    vmiou = [r["val_miou"] for r in log if "val_miou" in r]
    fig, ax = plt.subplots(figsize=(6, 3.5), dpi=100)
    ax.plot(steps, loss, color="tab:blue", lw=1, label="train loss (mean of 10 steps)")
    ax.set_xlabel("step")
    ax.set_ylabel("weighted cross-entropy", color="tab:blue")
    ax2 = ax.twinx()
    ax2.plot(vsteps, vmiou, "o-", color="tab:red", label="held-out views mIoU")
    ax2.set_ylabel("mIoU (held-out train views)", color="tab:red")
    ax2.set_ylim(0, 1)
    ax.set_title("segmenter training")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def train_segmenter(data, class_names: tuple[str, ...], out_dir, settings: TrainSettings = TrainSettings(),
                    goal_classes: tuple[str, ...] = (), progress: bool = True, extra_config: dict | None = None,
                    init_from=None, vocabulary_masks: np.ndarray | None = None) -> dict:
    """Train on ``data`` (a ``SegmentationSet``), write the checkpoint folder ``out_dir``; its config.
    ``init_from``: a checkpoint folder whose weights the network starts from (a second stage with
    its own learning-rate cycle); its config must match this one's network. ``vocabulary_masks``
    (homes of ``data``, C) bool: each home's vocabulary (``perception.vocabulary``), needed when
    ``settings.vocabulary`` is "home"."""
    import torch
    from torch.nn import functional as F
    from tqdm import tqdm

    from vilabot_warp.perception.segmenter import NetSegmenter
    from vilabot_warp.perception.unet import CompactUNet, to_input
    from vilabot_warp.perception.vocabulary import restrict_logits

    if settings.vocabulary not in ("all", "home"):
        raise UserError(f"vocabulary must be 'all' or 'home', got {settings.vocabulary!r}")
    masks = None
    if settings.vocabulary == "home":
        if vocabulary_masks is None or np.shape(vocabulary_masks) != (len(data.homes), len(class_names)):
            raise UserError(f"a home-vocabulary training needs a ({len(data.homes)}, {len(class_names)}) mask "
                            "of each home's classes")
        masks = torch.from_numpy(np.asarray(vocabulary_masks, bool))
        view_home = torch.from_numpy(np.asarray(data.scene, np.int64))
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(settings.threads)
    torch.manual_seed(settings.seed)
    c = len(class_names)
    val_idx, train_idx = held_out_split(len(data), settings)
    n_val = len(val_idx)
    rgb = torch.from_numpy(data.rgb)
    depth = torch.from_numpy(data.depth)
    pitch = torch.from_numpy(np.asarray(data.pitch, np.float32))
    label = torch.from_numpy(data.label)
    weights = torch.from_numpy(class_weights(data.label[train_idx], c, settings.weight_c))
    baseline = fit_color_baseline(data.rgb[train_idx], data.label[train_idx], c)

    net = CompactUNet(c, settings.width, 5 if settings.use_depth else 3, stem_stride=settings.stem_stride)
    if init_from is not None:
        from vilabot_warp.perception.segmenter import load_segmenter

        start = load_segmenter(init_from, tuple(class_names)).net
        try:
            net.load_state_dict(start.state_dict())
        except RuntimeError as error:
            raise UserError(f"--init {init_from}: its network does not fit these settings "
                            f"({str(error).splitlines()[0][:120]})") from error
        net.train()
    opt = torch.optim.AdamW(net.parameters(), lr=settings.lr, weight_decay=1e-4)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=settings.lr, total_steps=settings.steps, pct_start=0.1)
    config = {"class_names": list(class_names), "width": settings.width, "use_depth": settings.use_depth,
              "stem_stride": settings.stem_stride, "vocabulary": settings.vocabulary,
              "hfov_deg": CAMERA_HFOV_DEG,
              "image_height": int(data.rgb.shape[1]), "image_width": int(data.rgb.shape[2]),
              "train_homes": list(data.homes), "train_views": len(train_idx), "held_out_views": n_val,
              "settings": asdict(settings), "init_from": None if init_from is None else str(init_from),
              **(extra_config or {})}
    log, step, wall = [], 0, 0.0
    resume = out / "resume.pt"
    if resume.is_file():
        state = torch.load(resume, map_location="cpu", weights_only=False)
        if state["config"] == config:
            net.load_state_dict(state["net"])
            opt.load_state_dict(state["opt"])
            sched.load_state_dict(state["sched"])
            torch.set_rng_state(state["torch_rng"])
            log, step, wall = state["log"], state["step"], state["wall"]

    held_out = _views(data, val_idx)

    def held_out_miou() -> float:
        net.eval()
        miou = evaluate(NetSegmenter(net, config), held_out, class_names, goal_classes,
                        vocabulary=None if masks is None else masks.numpy())["miou"]
        net.train()
        return miou

    t0 = time.time() - wall
    net.train()
    recent = []
    bar = tqdm(total=settings.steps, initial=step, desc="training segmenter", unit="step", file=sys.stderr,
               disable=not progress)
    # The batch and its mirroring are a function of the step alone, so a resumed run draws the same.
    while step < settings.steps:
        if settings.max_wall_s and time.time() - t0 >= settings.max_wall_s:
            break
        draw = np.random.default_rng([settings.seed, step])
        idx = torch.from_numpy(draw.choice(train_idx, settings.batch, replace=False))
        x = to_input(rgb[idx], depth[idx], pitch[idx], settings.use_depth)
        y = label[idx].long()
        if settings.crop is not None:  # a random window of each image: a quarter of the pixels and cost
            ch, cw = min(settings.crop[0], x.shape[-2]), min(settings.crop[1], x.shape[-1])
            r0 = draw.integers(0, x.shape[-2] - ch + 1, len(idx))
            c0 = draw.integers(0, x.shape[-1] - cw + 1, len(idx))
            for i in np.nonzero(draw.random(len(idx)) < settings.focus)[0]:
                r0[i], c0[i] = _focus_origin(data.label[int(idx[i])], (ch, cw), draw)
            x = torch.stack([x[i, :, r:r + ch, c:c + cw] for i, (r, c) in enumerate(zip(r0, c0))])
            y = torch.stack([y[i, r:r + ch, c:c + cw] for i, (r, c) in enumerate(zip(r0, c0))])
        if draw.random() < 0.5:  # left-right mirror: a home seen the other way round
            x, y = x.flip(-1), y.flip(-1)
        x[:, :3] *= torch.empty(x.shape[0], 1, 1, 1).uniform_(0.8, 1.2)  # exposure
        logits = net(x)
        if masks is not None:  # a class the view's home lacks gets no share of the softmax
            allowed = masks[view_home[idx]]
            logits = restrict_logits(logits, allowed)
        loss = F.cross_entropy(logits, y, weight=weights)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        sched.step()
        step += 1
        recent.append(float(loss.detach()))
        bar.update(1)
        if step % 10 == 0:
            log.append({"step": step, "loss": round(float(np.mean(recent)), 4), "wall_s": round(time.time() - t0, 1)})
            recent = []
            bar.set_postfix(loss=log[-1]["loss"])
        last = step == settings.steps or bool(settings.max_wall_s and time.time() - t0 >= settings.max_wall_s)
        if n_val and (step % settings.eval_every == 0 or last):
            log.append({"step": step, "val_miou": held_out_miou(), "wall_s": round(time.time() - t0, 1)})
        if step % settings.save_every == 0 and step < settings.steps:
            torch.save({"config": config, "net": net.state_dict(), "opt": opt.state_dict(),
                        "sched": sched.state_dict(), "torch_rng": torch.get_rng_state(),
                        "log": log, "step": step,
                        "wall": time.time() - t0}, resume.with_suffix(".tmp"))
            resume.with_suffix(".tmp").replace(resume)
    bar.close()
    config["train_wall_s"] = round(time.time() - t0, 1)
    config["steps_done"] = step
    torch.save({k: v.detach().clone() for k, v in net.state_dict().items()}, out / WEIGHTS)
    (out / CONFIG).write_text(json.dumps(config, indent=1) + "\n")
    np.save(out / "color_baseline.npy", baseline.table.astype(np.uint8 if c <= 256 else np.int64))
    (out / "train_log.json").write_text(json.dumps(log) + "\n")
    _plot_curve(log, out / "curve.png")
    resume.unlink(missing_ok=True)
    return config
