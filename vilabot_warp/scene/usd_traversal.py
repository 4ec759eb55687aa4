"""The USD loader's one walk over a stage: labels (the owner of every triangle), visibility,
purpose, and each gprim's world triangles, PointInstancer points included."""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np
from pxr import Gf, Sdf, Usd, UsdGeom

from vilabot_warp.errors import UserError
from vilabot_warp.scene.usd_colors import authored_color
from vilabot_warp.scene.usd_gprim_readers import GPRIM_READERS as _GPRIM_READERS
from vilabot_warp.scene.usd_gprim_readers import gprim_local as _gprim_local

LABELS_PREFIX = "semantics:labels:"
_OLD_TYPE = re.compile(r"^semantic:(?P<name>.+):params:semanticType$")
_SKIPPED_PURPOSES = (UsdGeom.Tokens.guide, UsdGeom.Tokens.proxy)
#: Walk instanceable prims' prototypes through their instance proxies: each instance in place.
_PREDICATE = Usd.TraverseInstanceProxies(Usd.PrimDefaultPredicate)


@dataclass
class _Owner:
    """A labelled prim; becomes an Instance if any triangles end up under it."""

    prim: Usd.Prim
    label: str
    num_triangles: int = 0
    #: The Instance's ``prim`` text when it is not the prim's path (one point of a PointInstancer:
    #: ``<labelled prototype prim>[<point index>]``).
    path: str | None = None
    #: Sum of authored colours (``usd_colors``) times triangles, and the triangles that had one.
    color_sum: np.ndarray = field(default_factory=lambda: np.zeros(3))
    color_triangles: int = 0

    def authored_color(self) -> np.ndarray | None:
        """The triangle-weighted mean authored colour of the geometry under it, or None."""
        return self.color_sum / self.color_triangles if self.color_triangles else None


@dataclass
class _Pieces:
    """Per-gprim world triangles gathered during the traversal, concatenated once at the end."""

    points: list[np.ndarray] = field(default_factory=list)
    triangles: list[np.ndarray] = field(default_factory=list)
    owners: list[int] = field(default_factory=list)  # index into the owner list, -1 = unlabeled
    num_points: int = 0

    def add(self, points: np.ndarray, triangles: np.ndarray, matrix: Gf.Matrix4d, owner: int,
            owner_list: list[_Owner], color: np.ndarray | None = None) -> None:
        """Add a gprim's local triangles placed by ``matrix`` (Gf, row vectors: p @ M), and its
        authored colour (None: none) to its owner's."""
        m = np.array(matrix, dtype=np.float64)
        world = points @ m[:3, :3] + m[3, :3]
        if matrix.GetDeterminant3() < 0.0:  # a mirroring transform turns the winding inside out
            triangles = triangles[:, [0, 2, 1]]
        self.points.append(world)
        self.triangles.append(triangles + self.num_points)
        self.owners.append(owner)
        self.num_points += len(world)
        if owner >= 0:
            owner_list[owner].num_triangles += len(triangles)
            if color is not None:
                owner_list[owner].color_sum += len(triangles) * color
                owner_list[owner].color_triangles += len(triangles)


def _traverse(stage: Usd.Stage, taxonomy: str, time: Usd.TimeCode):
    """Walk the stage once: labels, visibility, purpose, world triangles of every gprim."""
    xform_cache = UsdGeom.XformCache(time)
    owners: list[_Owner] = []
    pieces = _Pieces()
    taxonomies: set[str] = set()
    # Per visited prim path: (owner index or -1, computed PurposeInfo or None).
    state: dict[Sdf.Path, tuple[int, object]] = {}
    iterator = iter(Usd.PrimRange.Stage(stage, _PREDICATE))
    for prim in iterator:
        parent_owner, parent_purpose = state.get(prim.GetPath().GetParentPath(), (-1, None))
        imageable = UsdGeom.Imageable(prim)
        purpose = parent_purpose
        if imageable:
            if imageable.GetVisibilityAttr().Get(time) == UsdGeom.Tokens.invisible:
                iterator.PruneChildren()  # invisibility is inherited; nothing below can be seen
                continue
            purpose = (imageable.ComputePurposeInfo(parent_purpose) if parent_purpose is not None
                       else imageable.ComputePurposeInfo())
        owner = parent_owner
        label = _label(prim, taxonomy, taxonomies)
        if label is not None:
            owners.append(_Owner(prim=prim, label=label))
            owner = len(owners) - 1
        state[prim.GetPath()] = (owner, purpose)
        skipped = purpose is not None and purpose.purpose in _SKIPPED_PURPOSES

        type_name = prim.GetTypeName()
        if type_name == "PointInstancer":
            iterator.PruneChildren()  # its prototypes are geometry only where it places them
            if not skipped:
                _add_point_instances(stage, prim, owner, time, xform_cache, taxonomy, taxonomies,
                                     owners, pieces)
            continue
        if type_name not in _GPRIM_READERS or skipped:
            continue
        local = _gprim_local(prim, time)
        if local is not None:
            pieces.add(*local, xform_cache.GetLocalToWorldTransform(prim), owner, owners,
                       authored_color(prim, time) if owner >= 0 else None)
    return owners, pieces, taxonomies


def _add_point_instances(stage, instancer: Usd.Prim, owner: int, time, xform_cache, taxonomy,
                         taxonomies, owners: list[_Owner], pieces: _Pieces) -> None:
    """Every point of a PointInstancer: its prototype's triangles, placed.

    A label inside the prototype makes each point its own instance (``<prim>[<point>]``);
    otherwise the points belong to the instancer's own owner (its label or an ancestor's).
    Points hidden by ``invisibleIds`` or ``inactiveIds`` are skipped.
    """
    schema = UsdGeom.PointInstancer(instancer)
    targets = schema.GetPrototypesRel().GetForwardedTargets()
    proto_indices = schema.GetProtoIndicesAttr().Get(time)
    if not targets or not proto_indices:
        return
    # Per point, in the instancer's frame, the prototype root's own transform included.
    transforms = schema.ComputeInstanceTransformsAtTime(
        time, time, UsdGeom.PointInstancer.IncludeProtoXform, UsdGeom.PointInstancer.IgnoreMask)
    if len(transforms) != len(proto_indices):
        raise UserError(f"point instancer {instancer.GetPath()} has {len(proto_indices)} "
                        f"protoIndices but its positions/orientations/scales give {len(transforms)}")
    mask = schema.ComputeMaskAtTime(time)
    instancer_world = xform_cache.GetLocalToWorldTransform(instancer)
    contents = [_prototype_contents(stage.GetPrimAtPath(t), time, xform_cache, taxonomy, taxonomies)
                for t in targets]
    for point, (k, transform) in enumerate(zip(proto_indices, transforms)):
        if mask and not mask[point]:
            continue
        if not 0 <= k < len(targets):
            raise UserError(f"point instancer {instancer.GetPath()}: protoIndices has {k}, but there "
                            f"are {len(targets)} prototypes")
        placed = transform * instancer_world
        point_owners: dict[Sdf.Path, int] = {}
        for label_prim, label, points, triangles, relative in contents[k]:
            piece_owner = owner
            if label_prim is not None:
                key = label_prim.GetPath()
                if key not in point_owners:
                    owners.append(_Owner(prim=label_prim, label=label, path=f"{key}[{point}]"))
                    point_owners[key] = len(owners) - 1
                piece_owner = point_owners[key]
            pieces.add(points, triangles, relative * placed, piece_owner, owners)


def _prototype_contents(root: Usd.Prim, time, xform_cache, taxonomy, taxonomies) -> list[tuple]:
    """(label prim or None, label, local points, triangles, transform below the prototype root)
    for each visible gprim of a PointInstancer prototype."""
    out = []
    nearest: dict[Sdf.Path, tuple] = {}
    iterator = iter(Usd.PrimRange(root, _PREDICATE))
    for prim in iterator:
        imageable = UsdGeom.Imageable(prim)
        if imageable and imageable.ComputeVisibility(time) == UsdGeom.Tokens.invisible:
            iterator.PruneChildren()
            continue
        label = _label(prim, taxonomy, taxonomies)
        here = (prim, label) if label is not None else nearest.get(prim.GetPath().GetParentPath(),
                                                                   (None, None))
        nearest[prim.GetPath()] = here
        if prim.GetTypeName() == "PointInstancer":
            iterator.PruneChildren()  # instancers inside prototypes: not read
            continue
        if prim.GetTypeName() not in _GPRIM_READERS or (
                imageable and imageable.ComputePurpose() in _SKIPPED_PURPOSES):
            continue
        local = _gprim_local(prim, time)
        if local is not None:
            relative, _ = xform_cache.ComputeRelativeTransform(prim, root)
            out.append((*here, *local, relative))
    return out


def _label(prim: Usd.Prim, taxonomy: str, taxonomies: set[str]) -> str | None:
    """The prim's own label in ``taxonomy`` (None if it has none); records every taxonomy seen."""
    found = None
    for prop in prim.GetAuthoredPropertyNames():
        if prop.startswith(LABELS_PREFIX):
            values = prim.GetAttribute(prop).Get()
            if not values or not str(values[0]):
                continue
            name = prop[len(LABELS_PREFIX):]
            taxonomies.add(name)
            if name == taxonomy and found is None:
                found = str(values[0])
        elif prop.startswith("semantic:"):
            match = _OLD_TYPE.match(prop)
            if match is None:
                continue
            semantic_type = prim.GetAttribute(prop).Get()
            data = prim.GetAttribute(f"semantic:{match['name']}:params:semanticData").Get()
            if not semantic_type or not data:
                continue
            taxonomies.add(str(semantic_type))
            if str(semantic_type) == taxonomy and found is None:
                found = str(data)
    return found
