"""The segmenter protocol, and the learned one that ships in ``checkpoints/perception/``.

Protocol: rgb (N, H, W, 3) uint8 and depth (N, H, W) m -> class ids (N, H, W) int; a segmenter
whose ``uses_pitch`` is True is also given ``pitch=`` (N,) rad, the camera's tilt (the robot knows
its head joint); one whose ``uses_vocabulary`` is True is also given ``vocabulary=`` (N, C)
bool, the classes each image's home may be answered with (``perception.vocabulary``); one whose
``uses_sought`` is True is also given ``sought=`` (N, K) int, the class ids each image's episode
looks for (its semantic channels' classes, -1 none), as DETIC is prompted with a goal's name. The ids index
the ray caster's ``class_names`` (the catalogue's ``CLASS_NAMES`` for generated homes). The env
calls it once per step on the whole batch, so a model batches over the envs.

A checkpoint folder holds ``segmenter.pt`` (the network's state dict) and ``config.json`` (the
class vocabulary, the network's width and inputs, the image size it was trained at), and may hold
``segments.pt``, the classifier that votes on each object segment again (``perception.segments``;
named by the config's ``segments``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Protocol

import numpy as np

from vilabot_warp.errors import UserError
from vilabot_warp.scene.catalog import OBJECT_BY_NAME, RECEPTACLE_BY_NAME

#: Where ``--seg pred`` finds its model when nothing else is said (the repository's own folder).
DEFAULT_CHECKPOINT = Path(__file__).resolve().parents[2] / "checkpoints" / "perception"
WEIGHTS, CONFIG = "segmenter.pt", "config.json"


class Segmenter(Protocol):
    def __call__(self, rgb: np.ndarray, depth: np.ndarray) -> np.ndarray:
        """(N, H, W) int class ids of the N images."""
        ...


def segment(segmenter, rgb: np.ndarray, depth: np.ndarray, pitch: np.ndarray,
            vocabulary: np.ndarray | None = None, sought: np.ndarray | None = None) -> np.ndarray:
    """Call ``segmenter`` with the pitch, the home vocabulary ((N, C) bool or None: every class)
    and the classes each image's episode looks for ((N, K) int class ids, -1 for none) where it
    reads them."""
    kw = {}
    if getattr(segmenter, "uses_pitch", False):
        kw["pitch"] = pitch
    if vocabulary is not None and getattr(segmenter, "uses_vocabulary", False):
        kw["vocabulary"] = vocabulary
    if sought is not None and getattr(segmenter, "uses_sought", False):
        kw["sought"] = sought
    return segmenter(rgb, depth, **kw)


class NetSegmenter:
    """A trained ``CompactUNet`` behind the protocol (CPU or CUDA, inference mode, one batch a call)."""

    def __init__(self, net, config: dict, device: str = "cpu", min_confidence: float = 0.0,
                 vocabulary: str | None = None, min_confidence_person: float | None = None,
                 min_confidence_receptacle: float | None = None, segments=None,
                 min_confidence_segment: float | None = None, min_confidence_sought: float | None = None):
        self.net = net.to(device).eval()
        self.config = config
        self.device = device
        self.class_names = tuple(config["class_names"])
        # A pixel whose most likely class has a softmax probability below this is returned as
        # "unlabeled" (DETIC's score threshold, per pixel): the skills remember every labelled
        # pixel in their maps, so one frame's false person or goal object is a wrong stop, and
        # low-confidence pixels are most of those (``perception.confidence`` has the sweep).
        self.min_confidence = float(min_confidence)
        # The person may have a threshold of its own: what a false person costs (FindPer walks
        # to it) is not what a false object costs, and one bar for both traded one for the other.
        self.min_confidence_person = self.min_confidence if min_confidence_person is None \
            else float(min_confidence_person)
        # So may the receptacles: a false receptacle costs the search one look from close by,
        # a missed one hides every object on it (FindObj looks for objects on its receptacle).
        self.min_confidence_receptacle = self.min_confidence if min_confidence_receptacle is None \
            else float(min_confidence_receptacle)
        thresholds = np.full(len(self.class_names), self.min_confidence, np.float32)
        if "person" in self.class_names:
            thresholds[self.class_names.index("person")] = self.min_confidence_person
        for k, name in enumerate(self.class_names):
            if name in RECEPTACLE_BY_NAME:
                thresholds[k] = self.min_confidence_receptacle
        self._thresholds = thresholds
        # A ``segments.SegmentModel``, or None: each object segment of the argmax is classified
        # again as a whole, and its pixels take the vote's class and confidence, held to
        # ``min_confidence_segment`` (the vote's confidence is not a pixel's softmax).
        self.segments = segments
        self.min_confidence_segment = self.min_confidence if min_confidence_segment is None \
            else float(min_confidence_segment)
        self._is_object = np.array([name in OBJECT_BY_NAME for name in self.class_names])
        # The object an episode looks for may be labelled at a lower bar than the others, as
        # DETIC is prompted with the goal's name: it still has to win the argmax (or the
        # segment vote) against every class of the home, only its confidence bar is lower. At
        # the shared bar the goal flickered in and out of the label from frame to frame (a book
        # seen whole, 400-1,500 pixels, labelled in one frame and "unlabeled" in the next), and
        # a stop's second look then struck the true goal off (README, "Perception"). None: off.
        self.min_confidence_sought = None if min_confidence_sought is None else float(min_confidence_sought)
        self.uses_sought = self.min_confidence_sought is not None
        self.unlabeled_id = self.class_names.index("unlabeled") if "unlabeled" in self.class_names else 0
        self.use_depth = bool(config.get("use_depth", True))
        self.uses_pitch = self.use_depth  # depth comes with the height above the floor
        # "home": a pixel is answered only with the classes its home's object and receptacle
        # lists allow (``perception.vocabulary``), as DETIC is prompted with a home's names;
        # "all" (the default): with any class the network knows.
        self.vocabulary = str(vocabulary or config.get("vocabulary", "all"))
        self.uses_vocabulary = self.vocabulary == "home"
        self.hfov_deg = float(config.get("hfov_deg", 42.0))

    def __call__(self, rgb: np.ndarray, depth: np.ndarray, pitch: np.ndarray | None = None,
                 vocabulary: np.ndarray | None = None, sought: np.ndarray | None = None) -> np.ndarray:
        """(N, H, W) int32 class ids; ``vocabulary`` (N, C) bool, where given, leaves each image
        only its True classes (a class its home lacks gets no pixel, and no softmax share);
        ``sought`` (N, K) int, where given, the classes each image's episode looks for (-1: none),
        whose pickable objects are held to ``min_confidence_sought`` instead."""
        import torch

        from vilabot_warp.perception.unet import to_input
        from vilabot_warp.perception.vocabulary import restricted_logits

        with torch.inference_mode():
            x = to_input(torch.from_numpy(np.ascontiguousarray(rgb)).to(self.device),
                         torch.from_numpy(np.ascontiguousarray(depth, np.float32)).to(self.device),
                         None if pitch is None else torch.as_tensor(np.asarray(pitch, np.float32)).to(self.device),
                         self.use_depth, self.hfov_deg)
            if vocabulary is not None:
                allowed = torch.as_tensor(np.asarray(vocabulary, bool), device=x.device)
                if allowed.shape != (len(x), len(self.class_names)):
                    raise UserError(f"segmenter vocabulary has shape {tuple(allowed.shape)}, "
                                    f"expected {(len(x), len(self.class_names))}")
                logits = restricted_logits(self.net, x, allowed)
            else:
                logits = self.net(x)
            if self.segments is not None:
                return self._with_segments(logits.softmax(1).cpu().numpy(), rgb, depth, pitch, vocabulary, sought)
            if self._thresholds.max() > 0.0:
                confidence, pred = logits.softmax(1).max(1)
                label = pred.cpu().numpy()
                bar = self._sought_bar(label, self._thresholds[label], sought)
                pred = torch.where(confidence >= torch.from_numpy(bar).to(logits.device), pred,
                                   self.unlabeled_id).to(torch.int32)
            else:
                pred = logits.argmax(1).to(torch.int32)
        pred = pred.cpu().numpy()
        return np.where(np.asarray(depth) > 0, pred, 0)  # no return is class 0, as the caster says

    def _wanted(self, sought: np.ndarray, n: int) -> np.ndarray:
        """(N, C) bool: image n's ``sought`` (N, K) classes that are pickable objects (the person
        and the receptacles are not prompted)."""
        sought = np.asarray(sought, np.int64).reshape(n, -1)
        wanted = np.zeros((n, len(self.class_names)), bool)
        rows = np.repeat(np.arange(n), sought.shape[1])
        ids = sought.ravel()
        ok = (ids >= 0) & (ids < len(self.class_names))  # -1: none; -2: any receptacle
        wanted[rows[ok], ids[ok]] = True
        return wanted & self._is_object

    def _sought_bar(self, label: np.ndarray, bar: np.ndarray, sought: np.ndarray | None) -> np.ndarray:
        """``bar`` (N, H, W), lowered to ``min_confidence_sought`` where ``label`` (N, H, W) is a
        pickable object of its image's ``sought`` (N, K) classes."""
        if sought is None or self.min_confidence_sought is None:
            return bar
        wanted = self._wanted(sought, len(label))
        hit = np.take_along_axis(wanted, label.reshape(len(label), -1), axis=1).reshape(label.shape)
        return np.where(hit, np.minimum(bar, self.min_confidence_sought), bar).astype(np.float32)

    def _with_segments(self, probs: np.ndarray, rgb, depth, pitch, vocabulary, sought=None) -> np.ndarray:
        """The labels with every object segment's pixels voted on as one (``perception.segments``)."""
        from vilabot_warp.perception.segments import relabel

        allowed = np.ones(probs.shape[:2], bool) if vocabulary is None else np.asarray(vocabulary, bool)
        label, confidence, inside = relabel(probs, rgb, depth, pitch, self.hfov_deg, allowed, self.segments,
                                            self._is_object)
        # Outside the segments the labels are the argmax's, so each keeps its class's threshold.
        bar = self._sought_bar(label, np.where(inside, self.min_confidence_segment, self._thresholds[label]), sought)
        label = np.where(confidence >= bar, label, self.unlabeled_id).astype(np.int32)
        return np.where(np.asarray(depth) > 0, label, 0)


def check_checkpoint(path: str | Path | None = None) -> Path:
    """The checkpoint folder (``DEFAULT_CHECKPOINT`` when None), or UserError when it lacks a model."""
    folder = Path(path) if path is not None else DEFAULT_CHECKPOINT
    if folder.is_file():
        folder = folder.parent
    for name in (WEIGHTS, CONFIG):
        if not (folder / name).is_file():
            raise UserError(f"--seg pred: no segmenter checkpoint at {folder} (missing {name}); "
                            "train one with `vilabot perception train`")
    try:
        config = json.loads((folder / CONFIG).read_text())
        tuple(config["class_names"]), int(config["width"])
        for key in ("min_confidence", "min_confidence_person", "min_confidence_receptacle",
                    "min_confidence_segment", "min_confidence_sought"):
            if not 0.0 <= float(config.get(key, 0.0)) < 1.0:
                raise ValueError(f"{key} must be in [0, 1), got {config[key]}")
        if config.get("vocabulary", "all") not in ("all", "home"):
            raise ValueError(f"vocabulary must be 'all' or 'home', got {config['vocabulary']!r}")
    except (ValueError, KeyError, TypeError) as error:
        raise UserError(f"--seg pred: {folder / CONFIG} is not a segmenter config ({error})") from error
    return folder


def load_segmenter(path: str | Path | None = None, class_names: tuple[str, ...] | None = None,
                   device: str = "cpu", min_confidence: float | None = None,
                   vocabulary: str | None = None, segments: bool | None = None) -> NetSegmenter:
    """The segmenter of checkpoint folder ``path``; ``class_names`` given, it must be the one the
    model was trained on, or begin with it (a mismatch is a UserError, not a silent relabelling). ``min_confidence``
    None takes the config's ``min_confidence``, ``min_confidence_person``,
    ``min_confidence_receptacle``, ``min_confidence_segment`` and ``min_confidence_sought`` (what the env's
    ``--seg pred`` uses; 0 when the config has none); a number is every class's threshold, and 0
    is the network's plain argmax (what ``perception eval`` scores).
    ``vocabulary`` ("all" or "home") None takes the config's (default "all"). ``segments`` None or
    True applies the folder's segment classifier where its config names one
    (``perception.segments``), False never."""
    import torch

    from vilabot_warp.perception.unet import CompactUNet

    folder = check_checkpoint(path)
    config = json.loads((folder / CONFIG).read_text())
    names = tuple(config["class_names"])
    # A home from outside adds its own labels after the catalogue's classes (``scene.roles``
    # gives its faces catalogue classes where it can): the segmenter's ids are then the homes'
    # first ids, the same classes, and it answers none of the added ones, as DETIC answers only
    # its vocabulary. Any other difference is a mismatch, never a silent relabelling.
    if class_names is not None and tuple(class_names)[:len(names)] != names:
        raise UserError(f"--seg pred: the segmenter at {folder} was trained on {len(names)} classes that are not "
                        f"these homes' {len(class_names)}; retrain it with `vilabot perception train`")
    net = CompactUNet(len(names), int(config["width"]), 5 if config.get("use_depth", True) else 3,
                      stem_stride=int(config.get("stem_stride", 2)))
    try:
        state = torch.load(folder / WEIGHTS, map_location="cpu", weights_only=True)
        net.load_state_dict({k: v.float() for k, v in state.items()})
    except (RuntimeError, ValueError, KeyError, EOFError, OSError) as error:
        raise UserError(f"--seg pred: {folder / WEIGHTS} does not fit the network its config describes "
                        f"({str(error).splitlines()[0][:120]})") from error
    person = receptacle = segment = sought = None  # a threshold given here is every class's, the person's too
    if min_confidence is None:
        min_confidence = float(config.get("min_confidence", 0.0))
        person = config.get("min_confidence_person")
        receptacle = config.get("min_confidence_receptacle")
        segment = config.get("min_confidence_segment")
        sought = config.get("min_confidence_sought")
    if vocabulary not in (None, "all", "home"):
        raise UserError(f"segmenter vocabulary must be 'all' or 'home', got {vocabulary!r}")
    from vilabot_warp.perception.segments import load_segment_model

    segment_model = load_segment_model(folder, config) if segments is not False else None
    return NetSegmenter(net, config, device, min_confidence, vocabulary,
                        None if person is None else float(person),
                        None if receptacle is None else float(receptacle),
                        segment_model, None if segment is None else float(segment),
                        None if sought is None else float(sought))
