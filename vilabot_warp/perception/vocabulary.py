"""The home's vocabulary: which classes the segmenter may answer in a given home.

The planner is given the home's object list O and receptacle list R (the paper's inputs, and
what HomeRobot prompts DETIC with); the segmenter can be told the same. Then a pickable object
or a receptacle class the home does not have is never an answer there, so its pixels go to the
classes the home does have: a spatula cannot take an apple's pixels in a home without one.
Every other class (structure, furniture that holds nothing, people, "unlabeled") stays open,
since the lists do not name them.

A mask row is (C,) bool over the segmenter's ``class_names``: True where the class may be
answered.
"""

from __future__ import annotations

import numpy as np


def closed_classes() -> frozenset[str]:
    """The classes a home's lists decide: the catalogue's pickable objects and receptacles."""
    from vilabot_warp.scene.catalog import OBJECTS, RECEPTACLES

    return frozenset(o.name for o in OBJECTS) | frozenset(r.name for r in RECEPTACLES)


def home_vocabulary_mask(class_names: tuple[str, ...], home_classes) -> np.ndarray:
    """(C,) bool: every class outside ``closed_classes``, and the closed ones in ``home_classes``
    (the class names of the home's labelled objects and receptacles, O and R)."""
    closed = closed_classes()
    home = set(home_classes)
    unknown = home - set(class_names)
    if unknown:
        raise ValueError(f"home vocabulary names classes the segmenter does not know: {sorted(unknown)[:5]}")
    return np.array([name not in closed or name in home for name in class_names], bool)


def scene_vocabulary_masks(scenes, class_names: tuple[str, ...]) -> np.ndarray:
    """(S, C) bool, one ``home_vocabulary_mask`` per ``SceneGeometry`` of ``scenes``, from the
    classes of its labelled instances (restricted to ``class_names``: a foreign label the
    segmenter was not trained on is not one of its answers anyway)."""
    known = set(class_names)
    return np.stack([home_vocabulary_mask(class_names, {i.class_name for i in s.instances} & known)
                     for s in scenes])


def restrict_logits(logits, allowed):
    """(N, C, H, W) torch logits with every class ``allowed`` ((N, C) bool tensor) leaves out of
    image n at -inf: it gets no pixel of the argmax and no share of the softmax."""
    return logits.masked_fill(~allowed[:, :, None, None], float("-inf"))


#: What a class the vocabulary leaves out scores in ``restricted_logits``: finite, since the
#: bilinear upsampling would make NaN of -inf where a weight is 0 (at the image's edge), and so
#: low that its softmax share underflows to exactly 0, as -inf's does.
LEFT_OUT_LOGIT = -1e30


def restricted_logits(net, x, allowed):
    """``restrict_logits(net(x), allowed)`` for a ``CompactUNet``, with the mask laid on the
    network's logits before their upsampling (a quarter of the pixels; with it the segmenter's
    call on 16 views took about a sixth less, README "Perception"): every class's
    upsampled logits are the same, a left-out class's are ``LEFT_OUT_LOGIT``, so the softmax and
    the argmax are the same bit for bit (``tests/perception/test_vocabulary.py``)."""
    if not hasattr(net, "low_logits"):  # any other network: masked at full size
        return restrict_logits(net(x), allowed)
    low = net.low_logits(x).masked_fill(~allowed[:, :, None, None], LEFT_OUT_LOGIT)
    return net._up(low, x)
