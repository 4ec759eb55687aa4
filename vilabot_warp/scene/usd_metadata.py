"""The USD loader's instance table and metadata: instance bounds, ``Instance`` records, the
``vilabot:*`` attributes as plain Python values, root rows (anchors, start region)."""

from __future__ import annotations

import numpy as np
from pxr import Sdf, Usd

from vilabot_warp.errors import UserError
from vilabot_warp.scene.geometry import Instance
from vilabot_warp.scene.usd_traversal import _Owner

VILABOT_NAMESPACE = "vilabot:"


def _instance_bounds(vertices_w, triangles, face_instance, num_instances):
    """(num_instances + 1, 3) min and max corners of each instance's triangles; row 0 unused."""
    lo = np.full((num_instances + 1, 3), np.inf)
    hi = np.full((num_instances + 1, 3), -np.inf)
    corners = vertices_w[triangles].astype(np.float64)  # (T, 3 corners, 3)
    np.minimum.at(lo, face_instance, corners.min(axis=1))
    np.maximum.at(hi, face_instance, corners.max(axis=1))
    return lo, hi


def _make_instance(owner: _Owner, instance_id: int, class_id: int, lo, hi, time) -> Instance:
    attributes = _vilabot_attributes(owner.prim, time)
    viewpoints = _rows(attributes.get("viewpoints"), 3, "vilabot:viewpoints", str(owner.prim.GetPath()))
    return Instance(
        id=instance_id,
        prim=owner.path or str(owner.prim.GetPath()),
        class_name=owner.label,
        class_id=class_id,
        aabb_min=lo.copy(),
        aabb_max=hi.copy(),
        viewpoints_w=viewpoints.astype(np.float32),
        attributes=attributes,
    )


def _root_prim(stage: Usd.Stage) -> Usd.Prim | None:
    prim = stage.GetDefaultPrim()
    if prim and prim.IsValid():
        return prim
    prim = stage.GetPrimAtPath("/World")
    return prim if prim and prim.IsValid() else None


def _vilabot_attributes(prim: Usd.Prim | None, time: Usd.TimeCode) -> dict:
    """Every ``vilabot:*`` attribute of ``prim``, namespace stripped, as plain Python values."""
    if prim is None:
        return {}
    out = {}
    for prop in prim.GetAuthoredPropertiesInNamespace(VILABOT_NAMESPACE.rstrip(":")):
        if isinstance(prop, Usd.Attribute) and prop.HasAuthoredValue():
            out[prop.GetName()[len(VILABOT_NAMESPACE):]] = plain_value(prop.Get(time))
    return out


def plain_value(value):
    """A USD attribute value as plain Python: str, bool, int, float, or (nested) lists of them."""
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, Sdf.AssetPath):
        return value.path
    array = np.asarray(value)
    if array.dtype.kind in "biuf":
        return array.tolist()
    return [plain_value(v) for v in value]


def _rows(value, width: int, what: str, where: str) -> np.ndarray:
    """A list of rows as a (K, width) float32 array; (0, width) when the attribute is absent."""
    if value is None:
        return np.zeros((0, width), np.float32)
    array = np.asarray(value, dtype=np.float64)
    if array.size == 0:
        return np.zeros((0, width), np.float32)
    if array.ndim != 2 or array.shape[1] != width:
        raise UserError(f"{where}: {what} must be rows of {width} numbers, got shape {array.shape}")
    if not np.isfinite(array).all():
        raise UserError(f"{where}: {what} has non-finite values")
    return array.astype(np.float32)


def _floor_region(vertices_w, triangles, face_class, floor_class_id) -> np.ndarray:
    """[[xmin, ymin], [xmax, ymax]] of the floor's triangles (of everything if there is no floor)."""
    if floor_class_id is not None and (face_class == floor_class_id).any():
        used = vertices_w[triangles[face_class == floor_class_id].ravel()]
    else:
        used = vertices_w[triangles.ravel()]
    return np.stack([used[:, :2].min(axis=0), used[:, :2].max(axis=0)]).astype(np.float32)
