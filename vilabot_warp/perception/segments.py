"""A second look at the small objects: each object segment classified as a whole.

The U-Net labels pixels at 80x60 inside. On the views its training held out, the blobs it calls
"some pickable object" are mostly in the right place but under the wrong name: relabelled with
the class most of their true pixels have, a view's present object classes would be found 77% of
the time instead of 26% (README "Perception"). So, as a two-stage detector classifies each
proposal, every object segment is looked at again:

- *segments*: 4-connected pixels whose argmax is a pickable object, cut where depth jumps
  (``EDGE_FRAC`` of the depth), so that two touching objects at different depths part;
- *a crop classifier* (``SegmentClassifier``): a 32 x 32 crop around the segment at full
  resolution (RGB, the segment's mask, height above the floor, depth relative to the segment's
  median) and ``FEATURES`` (its size in metres from depth, its height above the floor, its colour
  statistics), trained on the true object segments of the segmenter's own training views;
- *the vote*: the segment's class is the argmax of log(mean U-Net probability) + ``weight`` x
  log(classifier probability), both over the classes the home's vocabulary allows, and its
  confidence the normalised product's maximum; every pixel of the segment takes both.

The classifier is a file beside the segmenter (``segments.pt``, with ``segments`` in the
config); ``NetSegmenter`` applies it where the checkpoint has one.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vilabot_warp.errors import UserError

#: The classifier's weights beside the segmenter's.
SEGMENT_WEIGHTS = "segments.pt"
#: Pixels whose depth differs from a neighbour's by more than this share of their depth are no
#: part of a segment (an object in front of another, or of the surface behind it).
EDGE_FRAC = 0.05
#: Crop side, px (the median object is ~18 px across at 160 x 120).
CROP_PX = 32
#: The crop's border around the segment's box, a share of the box's longer side.
CROP_MARGIN = 0.4
#: Segments smaller than this are left to the per-pixel rule, px.
MIN_SEGMENT_PX = 5
FEATURES = ("log_px", "log_area_m2", "width_m", "height_span_m", "top_m", "bottom_m", "depth_span_m",
            "depth_m", "r", "r_std", "g", "g_std", "b", "b_std")


@dataclass(frozen=True)
class Segments:
    """The object segments of a batch of images.

    Attributes:
        label: (N, H, W) int64, 0 outside a segment, k in 1..n inside segment k.
        count: n, the number of segments.
        view: (n,) int64 the image of each segment.
        pixels: (n,) int64 each segment's pixel count.
    """

    label: np.ndarray
    count: int
    view: np.ndarray
    pixels: np.ndarray


def depth_edges_cut(depth: np.ndarray) -> np.ndarray:
    """(N, H, W) bool: True where no neighbour above or to the left differs in depth by more than
    ``EDGE_FRAC`` of the depth (pixels at a depth jump are left out of segments)."""
    d = np.asarray(depth, np.float32)
    gy = np.abs(np.diff(d, axis=1, prepend=d[:, :1]))
    gx = np.abs(np.diff(d, axis=2, prepend=d[:, :, :1]))
    return np.maximum(gx, gy) < EDGE_FRAC * np.maximum(d, 0.1)


def find_segments(mask: np.ndarray, depth: np.ndarray, classes: np.ndarray | None = None) -> Segments:
    """The segments of ``mask`` (N, H, W) bool (4-connected within an image, cut at depth jumps);
    with ``classes`` (N, H, W), a segment also holds one class only (the true segments of a label
    image). Segments under ``MIN_SEGMENT_PX`` are dropped."""
    from scipy import ndimage

    structure = np.zeros((3, 3, 3), bool)
    structure[1] = [[0, 1, 0], [1, 1, 1], [0, 1, 0]]  # no link between images
    keep = np.asarray(mask, bool) & depth_edges_cut(depth)
    if classes is None:
        comp, n = ndimage.label(keep, structure=structure)
    else:
        comp, n = np.zeros(keep.shape, np.int64), 0
        for c in np.unique(classes[keep]):
            part, k = ndimage.label(keep & (classes == c), structure=structure)
            comp[part > 0] = part[part > 0] + n
            n += k
    comp = comp.astype(np.int64)
    pixels = np.bincount(comp.ravel(), minlength=n + 1)
    small = pixels < MIN_SEGMENT_PX
    small[0] = False
    if small.any():  # renumber without the small ones
        new = np.cumsum(~small) - 1
        new[small] = 0
        new[0] = 0
        comp = new[comp]
        pixels = pixels[~small]
        n = len(pixels) - 1
    view = np.zeros(n + 1, np.int64)
    view[comp.ravel()] = np.repeat(np.arange(comp.shape[0]), comp[0].size)
    return Segments(label=comp, count=int(n), view=view[1:], pixels=pixels[1:].astype(np.int64))


def segment_features(seg: Segments, rgb: np.ndarray, depth: np.ndarray, height: np.ndarray,
                     hfov_deg: float) -> np.ndarray:
    """(n, len(FEATURES)) float32: each segment's size and colour (see ``FEATURES``): the pixel
    count and the area it covers (px x (depth / f)^2, m^2), its width across the view (m), the
    span, top and bottom of its height above the floor (m), its depth span and mean (m), and the
    mean and spread of its R, G, B in [0, 1]."""
    n = seg.count
    if n == 0:
        return np.zeros((0, len(FEATURES)), np.float32)
    w = depth.shape[2]
    f = 0.5 * w / math.tan(0.5 * math.radians(hfov_deg))
    idx = seg.label.ravel()
    sel = idx > 0
    i = idx[sel] - 1
    u = np.broadcast_to(np.arange(w), depth.shape).ravel()[sel]
    d = np.asarray(depth, np.float32).ravel()[sel].astype(np.float64)
    h = np.asarray(height, np.float32).ravel()[sel].astype(np.float64)
    c = np.asarray(rgb).reshape(-1, 3)[sel].astype(np.float64) / 255.0
    x = (u + 0.5 - 0.5 * w) * d / f  # across the view, m
    count = seg.pixels.astype(np.float64)

    def mean(v):
        return np.bincount(i, v, minlength=n) / count

    def span(v):
        hi, lo = np.full(n, -np.inf), np.full(n, np.inf)
        np.maximum.at(hi, i, v)
        np.minimum.at(lo, i, v)
        return hi, lo

    md = mean(d)
    x_hi, x_lo = span(x)
    h_hi, h_lo = span(h)
    d_hi, d_lo = span(d)
    cols = [np.log(count), np.log(count * md ** 2 / f ** 2 + 1e-6), x_hi - x_lo, h_hi - h_lo, h_hi, h_lo,
            d_hi - d_lo, md]
    for k in range(3):
        m = mean(c[:, k])
        cols += [m, np.sqrt(np.maximum(mean(c[:, k] ** 2) - m ** 2, 0.0))]
    return np.stack(cols, 1).astype(np.float32)


def segment_crops(seg: Segments, rgb: np.ndarray, depth: np.ndarray, height: np.ndarray) -> np.ndarray:
    """(n, 6, CROP_PX, CROP_PX) float32: a square crop around each segment's box (``CROP_MARGIN``
    of its longer side around it, zero outside the image) resized to ``CROP_PX``: RGB in [0, 1],
    the segment's mask, height above the floor / 2 m, and depth minus the segment's median depth
    over 0.5 m, clipped to [-1, 1] (0 where no return)."""
    import torch
    from scipy import ndimage
    from torch.nn import functional as F

    out = np.zeros((seg.count, 6, CROP_PX, CROP_PX), np.float32)
    for k, box in enumerate(ndimage.find_objects(seg.label)):
        if box is None:
            continue
        b, rows, cols = box[0].start, box[1], box[2]
        side = round(max(rows.stop - rows.start, cols.stop - cols.start) * (1 + CROP_MARGIN) + 4)
        r0 = round(0.5 * (rows.start + rows.stop) - 0.5 * side)
        c0 = round(0.5 * (cols.start + cols.stop) - 0.5 * side)
        h, w = seg.label.shape[1:]
        rs, cs = max(r0, 0), max(c0, 0)
        re, ce = min(r0 + side, h), min(c0 + side, w)
        # Only the part of the image the window covers (it holds the whole segment's box): the
        # env runs this for every segment of every frame.
        mask = seg.label[b, rs:re, cs:ce] == k + 1
        d = np.asarray(depth[b, rs:re, cs:ce], np.float32)
        rel = np.where(d > 0, np.clip((d - np.median(d[mask])) / 0.5, -1.0, 1.0), 0.0)
        window = np.zeros((6, side, side), np.float32)
        inner = window[:, rs - r0:re - r0, cs - c0:ce - c0]
        inner[:3] = np.asarray(rgb[b, rs:re, cs:ce], np.float32).transpose(2, 0, 1) / 255.0
        inner[3], inner[4], inner[5] = mask, np.asarray(height[b, rs:re, cs:ce], np.float32) / 2.0, rel
        out[k] = F.interpolate(torch.from_numpy(window)[None], size=(CROP_PX, CROP_PX), mode="bilinear",
                               align_corners=False)[0].numpy()
    return out


def _classifier_module(num_features: int, num_classes: int):
    from torch import nn

    class SegmentClassifier(nn.Module):
        """Crop (6 x 32 x 32) and ``FEATURES`` (standardised) -> logits over the pickable objects."""

        def __init__(self):
            super().__init__()
            layers, c_in = [], 6
            for c_out in (32, 64, 96):
                layers += [nn.Conv2d(c_in, c_out, 3, padding=1), nn.BatchNorm2d(c_out), nn.ReLU(), nn.MaxPool2d(2)]
                c_in = c_out
            layers += [nn.Conv2d(c_in, 128, 3, padding=1), nn.BatchNorm2d(128), nn.ReLU(), nn.AdaptiveAvgPool2d(1)]
            self.conv = nn.Sequential(*layers)
            self.head = nn.Sequential(nn.Linear(128 + num_features, 128), nn.ReLU(), nn.Dropout(0.2),
                                      nn.Linear(128, num_classes))

        def forward(self, crops, features):
            import torch

            return self.head(torch.cat([self.conv(crops).flatten(1), features], 1))

    return SegmentClassifier()


@dataclass(frozen=True)
class SegmentModel:
    """A trained segment classifier and what it needs to run.

    Attributes:
        net: the ``SegmentClassifier`` (eval mode).
        object_ids: (K,) int64 the class ids (of the segmenter's ``class_names``) its K outputs are.
        feature_mean, feature_std: (len(FEATURES),) float32, the features' standardisation.
        weight: the classifier's log-probability weight in the vote (the U-Net's is 1).
    """

    net: object
    object_ids: np.ndarray
    feature_mean: np.ndarray
    feature_std: np.ndarray
    weight: float

    def log_probs(self, crops: np.ndarray, features: np.ndarray, allowed: np.ndarray) -> np.ndarray:
        """(n, K) log-probabilities over the objects; ``allowed`` (n, K) bool leaves the rest out."""
        import torch

        if len(crops) == 0:
            return np.zeros((0, len(self.object_ids)), np.float32)
        with torch.inference_mode():
            f = torch.from_numpy((features - self.feature_mean) / self.feature_std)
            logits = self.net(torch.from_numpy(crops), f).masked_fill(~torch.from_numpy(allowed), float("-inf"))
            return torch.log_softmax(logits, 1).numpy()


def vote(seg: Segments, probs: np.ndarray, model: SegmentModel, rgb: np.ndarray, depth: np.ndarray,
         height: np.ndarray, hfov_deg: float, allowed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each segment's (class id, confidence): (n,) int64 and (n,) float32. ``probs`` (N, C, H, W)
    the U-Net's softmax; ``allowed`` (N, C) bool each image's vocabulary."""
    ids = model.object_ids
    if seg.count == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.float32)
    # Only the segments' pixels and the objects' columns: the env calls this every step, and a
    # copy of the whole (N, C, H, W) softmax cost more than the vote.
    b, v, u = np.nonzero(seg.label)
    i = seg.label[b, v, u] - 1
    p_obj = np.asarray(probs)[b, :, v, u][:, ids]
    mean = np.zeros((seg.count, len(ids)), np.float64)
    np.add.at(mean, i, p_obj)
    mean /= seg.pixels[:, None]
    ok = np.asarray(allowed, bool)[seg.view][:, ids]
    crop_lp = model.log_probs(segment_crops(seg, rgb, depth, height),
                              segment_features(seg, rgb, depth, height, hfov_deg), ok)
    score = np.where(ok, np.log(mean + 1e-6) + model.weight * crop_lp, -np.inf)
    score -= score.max(1, keepdims=True)
    post = np.exp(score)
    post /= post.sum(1, keepdims=True)
    best = post.argmax(1)
    return ids[best].astype(np.int64), post[np.arange(seg.count), best].astype(np.float32)


def relabel(probs: np.ndarray, rgb: np.ndarray, depth: np.ndarray, pitch: np.ndarray, hfov_deg: float,
            allowed: np.ndarray, model: SegmentModel, is_object: np.ndarray):
    """The argmax of ``probs`` (N, C, H, W) and its softmax confidence, with every object segment's
    pixels given the vote's class and confidence: (N, H, W) int64 labels, (N, H, W) float32
    confidences and (N, H, W) bool, True inside a segment. ``is_object`` (C,) bool marks the
    classes a segment is made of; ``allowed`` (N, C) bool is each image's vocabulary."""
    import torch

    from vilabot_warp.perception.unet import height_above_floor

    depth = np.asarray(depth, np.float32)
    # torch's max over the classes: numpy's max and argmax over axis 1 took ~6x as long.
    confidence, label = (t.numpy() for t in torch.as_tensor(probs).max(1))
    seg = find_segments(is_object[label] & (depth > 0), depth)
    inside = seg.label > 0
    if seg.count:
        height = height_above_floor(torch.from_numpy(depth), torch.as_tensor(np.asarray(pitch, np.float32)),
                                    hfov_deg).numpy()
        cls, score = vote(seg, probs, model, rgb, depth, height, hfov_deg, allowed)
        k = seg.label[inside] - 1
        label[inside], confidence[inside] = cls[k], score[k]
    return label, confidence, inside


def load_segment_model(folder: Path, config: dict) -> SegmentModel | None:
    """The folder's segment classifier, or None where its config names none (a UserError where
    the file is missing or does not fit)."""
    import torch

    spec = config.get("segments")
    if not spec:
        return None
    path = Path(folder) / SEGMENT_WEIGHTS
    names = list(config["class_names"])
    try:
        ids = np.array([names.index(n) for n in spec["objects"]], np.int64)
        net = _classifier_module(len(FEATURES), len(ids))
        state = torch.load(path, map_location="cpu", weights_only=True)
        net.load_state_dict(state)
        weight = float(spec["weight"])
    except (OSError, RuntimeError, ValueError, KeyError, TypeError, EOFError) as error:
        raise UserError(f"--seg pred: {path} is not the segment classifier {folder / 'config.json'} names "
                        f"({str(error).splitlines()[0][:120]})") from error
    return SegmentModel(net=net.eval(), object_ids=ids, feature_mean=np.asarray(spec["feature_mean"], np.float32),
                        feature_std=np.asarray(spec["feature_std"], np.float32), weight=weight)


def true_segments(data, idx: np.ndarray, object_ids: np.ndarray, hfov_deg: float):
    """Crops, features and class positions (0..K-1) of the true object segments of views ``idx``
    of ``data`` (a ``SegmentationSet``), and each one's home."""
    import torch

    from vilabot_warp.perception.unet import height_above_floor

    pos = np.full(256, -1, np.int64)
    pos[object_ids] = np.arange(len(object_ids))
    crops, feats, cls, home = [], [], [], []
    for a in range(0, len(idx), 256):
        part = np.asarray(idx[a:a + 256])
        rgb, depth = data.rgb[part], data.depth[part].astype(np.float32)
        height = height_above_floor(torch.from_numpy(depth), torch.from_numpy(np.asarray(data.pitch[part], np.float32)),
                                    hfov_deg).numpy()
        label = np.asarray(data.label[part])
        seg = find_segments(pos[label] >= 0, depth, classes=label)
        if seg.count == 0:
            continue
        first = np.zeros(seg.count + 1, np.int64)
        first[seg.label.ravel()] = label.ravel()
        crops.append(segment_crops(seg, rgb, depth, height))
        feats.append(segment_features(seg, rgb, depth, height, hfov_deg))
        cls.append(pos[first[1:]])
        home.append(np.asarray(data.scene[part], np.int64)[seg.view])
    if not crops:
        raise UserError("the training views hold no object segment to train the segment classifier on")
    return np.concatenate(crops), np.concatenate(feats), np.concatenate(cls), np.concatenate(home)


def fit_segment_classifier(data, train_idx: np.ndarray, class_names: tuple[str, ...], object_names: tuple[str, ...],
                           vocabulary: np.ndarray, steps: int = 2000, batch: int = 128, lr: float = 3e-3,
                           seed: int = 0, max_wall_s: float | None = None, progress: bool = True,
                           hfov_deg: float = 42.0):
    """Train a ``SegmentClassifier`` on the true object segments of views ``train_idx`` of
    ``data``, each with its home's vocabulary (``vocabulary`` (homes, C) bool); returns the
    module, the features' mean and std, the steps done and the training wall time (s, the
    segments' extraction not counted, as the U-Net's renders are not)."""
    import torch
    from torch.nn import functional as F
    from tqdm import tqdm

    object_ids = np.array([class_names.index(n) for n in object_names], np.int64)
    crops, feats, cls, home = true_segments(data, train_idx, object_ids, hfov_deg)
    mean, std = feats.mean(0), feats.std(0) + 1e-6
    allowed = np.asarray(vocabulary, bool)[home][:, object_ids]
    torch.manual_seed(seed)
    net = _classifier_module(len(FEATURES), len(object_ids))
    opt = torch.optim.AdamW(net.parameters(), lr=lr, weight_decay=1e-4)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=lr, total_steps=steps)
    x_c, x_f = torch.from_numpy(crops), torch.from_numpy((feats - mean) / std)
    y, ok = torch.from_numpy(cls), torch.from_numpy(allowed)
    gen = torch.Generator().manual_seed(seed)
    net.train()
    t0 = time.time()
    done = 0
    for step in tqdm(range(steps), desc="training segment classifier", unit="step", file=sys.stderr,
                     disable=not progress):
        if max_wall_s and time.time() - t0 >= max_wall_s:
            break
        b = torch.randint(0, len(y), (batch,), generator=gen)
        x = x_c[b]
        flip = torch.rand(len(b), generator=gen) < 0.5  # left-right mirror
        x = torch.where(flip[:, None, None, None], x.flip(3), x).clone()
        x[:, :3] *= 1.0 + 0.1 * torch.randn(len(b), 1, 1, 1, generator=gen)  # exposure
        logits = net(x, x_f[b]).masked_fill(~ok[b], float("-inf"))
        loss = F.cross_entropy(logits, y[b])
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        sched.step()
        done = step + 1
    return net.eval(), mean.astype(np.float32), std.astype(np.float32), done, round(time.time() - t0, 1), len(y)


#: Segment thresholds the held-out table sweeps.
SEGMENT_THRESHOLDS = (0.5, 0.7, 0.8, 0.9, 0.95, 0.97, 0.99)
#: A view's object class counts as found with this many of its pixels labelled right, and as
#: present when it has at least ``PRESENT_PX`` true pixels; a class labelled on ``FALSE_PX`` or
#: more pixels of a view without it is a false one (``perception.confidence``'s blob size).
FOUND_PX, PRESENT_PX, FALSE_PX = 7, 20, 10


def object_scores(pred: np.ndarray, label: np.ndarray, object_ids: np.ndarray) -> dict:
    """Pixel recall, precision and F1 of the objects, the share of the views' present object
    classes found and the false object classes per view (see ``FOUND_PX``)."""
    is_obj = np.zeros(256, bool)
    is_obj[object_ids] = True
    truth, said = is_obj[label], is_obj[pred]
    right = int(((pred == label) & truth).sum())
    found = present = false = 0
    for k in range(len(label)):
        values, counts = np.unique(label[k], return_counts=True)
        there = set(values.tolist())
        for v, c in zip(values, counts):
            if is_obj[v] and c >= PRESENT_PX:
                present += 1
                found += int(((pred[k] == v) & (label[k] == v)).sum() >= FOUND_PX)
        pv, pc = np.unique(pred[k], return_counts=True)
        false += sum(1 for v, c in zip(pv, pc) if is_obj[v] and v not in there and c >= FALSE_PX)
    return {"object_recall": round(right / max(int(truth.sum()), 1), 3),
            "object_precision": round(right / max(int(said.sum()), 1), 3),
            "object_f1": round(2 * right / max(int(truth.sum() + said.sum()), 1), 3),
            "object_classes_found": round(found / max(present, 1), 3),
            "false_object_classes_per_view": round(false / max(len(label), 1), 3)}


def held_out_table(segmenter, model: SegmentModel, data, vocabulary: np.ndarray | None,
                   pixel_thresholds=(0.7, 0.8, 0.9), thresholds=SEGMENT_THRESHOLDS, batch: int = 32) -> list[dict]:
    """Rows of ``object_scores`` on ``data`` (views the training held out): the objects at each
    per-pixel threshold of ``pixel_thresholds`` without the segment vote, then at each segment
    threshold of ``thresholds`` with it (``segmenter`` a ``NetSegmenter``; ``vocabulary`` (homes,
    C) bool or None)."""
    import torch

    from vilabot_warp.perception.unet import to_input
    from vilabot_warp.perception.vocabulary import restrict_logits

    object_ids = model.object_ids
    is_obj = np.zeros(len(segmenter.class_names), bool)
    is_obj[object_ids] = True
    label = np.asarray(data.label)
    pix_conf, pix_arg, seg_conf, seg_arg = [], [], [], []
    for a in range(0, len(data), batch):
        rgb = data.rgb[a:a + batch]
        depth = np.asarray(data.depth[a:a + batch], np.float32)
        pitch = np.asarray(data.pitch[a:a + batch], np.float32)
        allowed = (np.ones((len(rgb), len(segmenter.class_names)), bool) if vocabulary is None
                   else np.asarray(vocabulary, bool)[np.asarray(data.scene[a:a + batch], np.int64)])
        with torch.inference_mode():
            x = to_input(torch.from_numpy(rgb), torch.from_numpy(depth), torch.from_numpy(pitch),
                         segmenter.use_depth, segmenter.hfov_deg)
            probs = restrict_logits(segmenter.net(x), torch.from_numpy(allowed)).softmax(1).numpy()
        pix_conf.append(probs.max(1))
        pix_arg.append(np.where(depth > 0, probs.argmax(1), 0))
        voted, confidence, inside = relabel(probs, rgb, depth, pitch, segmenter.hfov_deg, allowed, model, is_obj)
        # An object pixel of no segment (at a depth jump) is left out of the vote's rows.
        seg_arg.append(np.where(inside, voted, np.where(is_obj[voted], 0, voted)))
        seg_conf.append(np.where(inside, confidence, 0.0))
    pix_conf, pix_arg = np.concatenate(pix_conf), np.concatenate(pix_arg)
    seg_conf, seg_arg = np.concatenate(seg_conf), np.concatenate(seg_arg)
    rows = []
    for tau in pixel_thresholds:
        pred = np.where(is_obj[pix_arg] & (pix_conf >= tau), pix_arg, 0)
        rows.append({"vote": "pixel", "threshold": tau, **object_scores(pred, label, object_ids)})
    for tau in thresholds:
        pred = np.where(is_obj[seg_arg] & (seg_conf >= tau), seg_arg, 0)
        rows.append({"vote": "segment", "threshold": tau, **object_scores(pred, label, object_ids)})
    return rows


def choose_segment_threshold(rows: list[dict], pixel_threshold: float) -> float:
    """The lowest segment threshold whose false object classes per view are no more than the
    per-pixel rule's at ``pixel_threshold`` (the highest swept where none is)."""
    bar = next(r["false_object_classes_per_view"] for r in rows
               if r["vote"] == "pixel" and r["threshold"] == pixel_threshold)
    seg = [r for r in rows if r["vote"] == "segment"]
    ok = [r["threshold"] for r in seg if r["false_object_classes_per_view"] <= bar]
    return min(ok) if ok else max(r["threshold"] for r in seg)
