"""The loader: any USD stage to ``SceneGeometry`` (world Z-up metres, labelled triangles).

What it reads, and how:

- Geometry: ``Mesh`` (polygons of any size, fan-triangulated; ``orientation = "leftHanded"``
  flips the winding) and the implicit gprims ``Cube``, ``Sphere``, ``Cylinder``/``Cylinder_1``,
  ``Cone``, ``Capsule``/``Capsule_1``, ``Plane`` (tessellated by ``usd_gprims``, honouring size,
  radius, height and axis), and ``PointInstancer`` points (each point's prototype placed by
  positions / orientations / scales; a label inside the prototype makes every point its own
  instance, named ``<labelled prim>[<point index>]``).
- Transforms: every xformOp kind, through one ``UsdGeom.XformCache`` (world matrices cached
  along the hierarchy). A mirroring transform (negative determinant) flips the winding so
  triangles stay counter-clockwise seen from outside.
- Composition: references, payloads (all loaded) and instanceable prims: the traversal walks
  instance proxies, so each instance of a prototype is its own geometry under its own path.
- Frames: a Y-up stage converts as (x, y, z) -> (x, -z, y), then everything scales by the stage's
  metersPerUnit (``vilabot_warp.conventions``). Unauthored upAxis / metersPerUnit take USD's
  fallbacks (Y and 0.01), as every USD tool reads them.
- Time: attributes are read at ``Usd.TimeCode.EarliestTime()``: the default value, or the first
  time sample of an animated attribute.
- What is not geometry: prims whose computed visibility is ``invisible`` (inherited down the
  tree), and gprims whose computed purpose is ``guide`` or ``proxy`` (a child's own authored
  purpose overrides an inherited one, as ``UsdGeomImageable.ComputePurposeInfo`` says).
- Labels, in the chosen taxonomy: UsdSemantics ``LabelsAPI`` (the ``semantics:labels:<taxonomy>``
  token[] attribute; the first label counts) and the older Isaac pairs
  ``semantic:<name>:params:semanticType`` == taxonomy with ``semantic:<name>:params:semanticData``.
  An instance is the nearest prim, itself or an ancestor, carrying such a label; every triangle
  under it belongs to it. Geometry with no label above it is class ``unlabeled``, instance 0.
  Instance ids follow the traversal order, counting only labelled prims that have triangles.
  A stage that carries no semantic labels at all loads with everything unlabeled; a stage with
  labels, none of them in the chosen taxonomy, is an error that names the taxonomies it has.
- Metadata (``vilabot:*`` custom attributes, the schema in the team brief): on an instance prim,
  into ``Instance.attributes`` (namespace stripped, plain Python values), ``vilabot:viewpoints``
  also into ``Instance.viewpoints_w``; on the root prim (the default prim, else ``/World``),
  ``vilabot:human_anchors`` and ``vilabot:robot_start_region`` into ``SceneGeometry``, and all of
  them (``rooms``, ``room_bounds``, ...) into ``SceneGeometry.attributes``. These are
  world Z-up metres as authored (our writer's convention) and are not converted.
- Homes not written by us (``roles``, on by default with the catalogue's vocabulary and the
  "class" taxonomy): labelled prims whose labels are not catalogue classes get their roles by
  geometry and labels (receptacle, object, person; ``scene.roles.assign_roles``), taking the
  catalogue class of the role nearest in meaning as ``class_name`` (their own label stays in
  ``attributes["label"]``), and receptacles without authored viewpoints get them from the
  free-space grid; objects without ``on_receptacle`` get the receptacle they rest on. A home of
  ours loads unchanged.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pxr import Gf, Sdf, Tf, Usd, UsdGeom

from vilabot_warp.conventions import (
    NONE_CLASS,
    UNLABELED_CLASS,
    UNLABELED_CLASS_ID,
    y_up_to_z_up,
)
from vilabot_warp.errors import UserError
from vilabot_warp.scene import usd_gprims
from vilabot_warp.scene.catalog import CLASS_NAMES
from vilabot_warp.scene.geometry import Instance, SceneGeometry

USD_SUFFIXES = (".usd", ".usda", ".usdc", ".usdz")
VILABOT_NAMESPACE = "vilabot:"
LABELS_PREFIX = "semantics:labels:"
_OLD_TYPE = re.compile(r"^semantic:(?P<name>.+):params:semanticType$")
_SKIPPED_PURPOSES = (UsdGeom.Tokens.guide, UsdGeom.Tokens.proxy)
#: Walk instanceable prims' prototypes through their instance proxies: each instance in place.
_PREDICATE = Usd.TraverseInstanceProxies(Usd.PrimDefaultPredicate)
_FLOOR_CLASS = "floor"


@dataclass
class _Owner:
    """A labelled prim; becomes an Instance if any triangles end up under it."""

    prim: Usd.Prim
    label: str
    num_triangles: int = 0
    #: The Instance's ``prim`` text when it is not the prim's path (one point of a PointInstancer:
    #: ``<labelled prototype prim>[<point index>]``).
    path: str | None = None


@dataclass
class _Pieces:
    """Per-gprim world triangles gathered during the traversal, concatenated once at the end."""

    points: list[np.ndarray] = field(default_factory=list)
    triangles: list[np.ndarray] = field(default_factory=list)
    owners: list[int] = field(default_factory=list)  # index into the owner list, -1 = unlabeled
    num_points: int = 0

    def add(self, points: np.ndarray, triangles: np.ndarray, matrix: Gf.Matrix4d, owner: int,
            owner_list: list[_Owner]) -> None:
        """Add a gprim's local triangles placed by ``matrix`` (Gf, row vectors: p @ M)."""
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


def load_stage(
    path: str | Path,
    taxonomy: str = "class",
    class_names: tuple[str, ...] = CLASS_NAMES,
    roles: bool = True,
) -> SceneGeometry:
    """Read the USD file at ``path`` into a ``SceneGeometry`` (see the module docstring).

    Args:
        path: a ``.usd``, ``.usda``, ``.usdc`` or ``.usdz`` file.
        taxonomy: the label taxonomy that names classes ("class" for our homes).
        class_names: the class vocabulary to take ids from (index = id; must start with
            ``none``, ``unlabeled``). Labels not in it are appended in first-seen order and the
            extended tuple is the result's ``class_names``.
        roles: give a home not written by us its roles, viewpoints and supports (module
            docstring); only with the catalogue's ``class_names`` and the "class" taxonomy.

    Raises:
        UserError: a missing or unreadable file, no geometry, non-finite points, a malformed
            mesh, or a taxonomy that no prim carries.
    """
    stage = open_stage(path)
    return stage_to_geometry(stage, name=Path(path).stem, taxonomy=taxonomy, class_names=class_names, roles=roles)


def open_stage(path: str | Path) -> Usd.Stage:
    """Open a USD file with all payloads loaded, turning USD's errors into one-line UserErrors."""
    file = Path(path)
    if not file.exists():
        raise UserError(f"no such file: {file}")
    if file.is_dir():
        raise UserError(f"{file} is a directory, not a USD file")
    if file.suffix.lower() not in USD_SUFFIXES:
        raise UserError(f"{file} is not a USD file (expected one of {', '.join(USD_SUFFIXES)})")
    try:
        stage = Usd.Stage.Open(str(file), Usd.Stage.LoadAll)
    except Tf.ErrorException as error:
        raise UserError(f"cannot read {file} as USD: {_first_usd_message(error)}") from None
    if stage is None:
        raise UserError(f"cannot read {file} as USD")
    return stage


def stage_to_geometry(
    stage: Usd.Stage,
    name: str = "stage",
    taxonomy: str = "class",
    class_names: tuple[str, ...] = CLASS_NAMES,
    roles: bool = True,
) -> SceneGeometry:
    """Convert an open stage (a file or one built in memory) into a ``SceneGeometry``."""
    if tuple(class_names[:2]) != (NONE_CLASS, UNLABELED_CLASS):
        raise ValueError(f"class_names must start with {NONE_CLASS!r}, {UNLABELED_CLASS!r}")
    layer = stage.GetRootLayer()
    where = name if layer.anonymous else layer.identifier  # error messages name the file
    time = Usd.TimeCode.EarliestTime()
    owners, pieces, taxonomies = _traverse(stage, taxonomy, time)
    if not pieces.triangles:
        raise UserError(
            f"{where}: no geometry (no visible Mesh, Cube, Sphere, Cylinder, Cone, Capsule or Plane "
            "with triangles)"
        )
    if taxonomies and taxonomy not in taxonomies:
        raise UserError(
            f"{where}: no prim carries a label in taxonomy {taxonomy!r}; taxonomies present: "
            + ", ".join(sorted(taxonomies))
        )

    up_axis = str(UsdGeom.GetStageUpAxis(stage))
    meters_per_unit = float(UsdGeom.GetStageMetersPerUnit(stage))
    if not np.isfinite(meters_per_unit) or meters_per_unit <= 0:
        raise UserError(f"{where}: metersPerUnit must be a positive number, got {meters_per_unit}")
    vertices = np.concatenate(pieces.points)
    if up_axis == "Y":
        vertices = y_up_to_z_up(vertices)
    vertices_w = (vertices * meters_per_unit).astype(np.float32)
    if not np.isfinite(vertices_w).all():
        raise UserError(f"{where}: world transforms give non-finite vertex positions")
    triangles = np.concatenate(pieces.triangles).astype(np.int32)

    # Instance ids in traversal order, only for labelled prims that ended up with triangles.
    names = list(class_names)
    class_id = {n: i for i, n in enumerate(names)}
    owner_to_instance = np.zeros(len(owners) + 1, dtype=np.int32)  # slot -1 = unlabeled -> 0
    owner_to_class = np.full(len(owners) + 1, UNLABELED_CLASS_ID, dtype=np.int32)
    kept = [i for i, owner in enumerate(owners) if owner.num_triangles > 0]
    for instance_id, i in enumerate(kept, start=1):
        label = owners[i].label
        if label not in class_id:
            class_id[label] = len(names)
            names.append(label)
        owner_to_instance[i] = instance_id
        owner_to_class[i] = class_id[label]
    piece_owner = np.repeat(
        np.asarray(pieces.owners, dtype=np.int64),
        [len(t) for t in pieces.triangles],
    )
    face_instance = owner_to_instance[piece_owner]
    face_class = owner_to_class[piece_owner]

    aabb_min, aabb_max = _instance_bounds(vertices_w, triangles, face_instance, len(kept))
    instances = tuple(
        _make_instance(owners[i], instance_id, class_id[owners[i].label],
                       aabb_min[instance_id], aabb_max[instance_id], time)
        for instance_id, i in enumerate(kept, start=1)
    )
    root_attributes = _vilabot_attributes(_root_prim(stage), time)
    human_anchors = _rows(root_attributes.get("human_anchors"), 4, "vilabot:human_anchors", where)
    start_region = _rows(root_attributes.get("robot_start_region"), 2, "vilabot:robot_start_region",
                         where)
    if len(start_region) == 0:
        start_region = _floor_region(vertices_w, triangles, face_class, class_id.get(_FLOOR_CLASS))
    elif start_region.shape != (2, 2):
        raise UserError(f"{where}: vilabot:robot_start_region must be two rows [[xmin, ymin], "
                        f"[xmax, ymax]], got {start_region.shape[0]}")
    geometry = SceneGeometry(
        name=name,
        vertices_w=vertices_w,
        triangles=triangles,
        face_class=face_class.astype(np.int32),
        face_instance=face_instance.astype(np.int32),
        class_names=tuple(names),
        instances=instances,
        human_anchors_w=human_anchors,
        robot_start_region_w=start_region.astype(np.float32),
        up_axis=up_axis,
        meters_per_unit=meters_per_unit,
        attributes=root_attributes,
    )
    if roles and taxonomy == "class" and tuple(class_names) == CLASS_NAMES:
        from vilabot_warp.scene.roles import assign_roles

        geometry = assign_roles(geometry)
    return geometry


# ---------------------------------------------------------------------------------- traversal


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
            pieces.add(*local, xform_cache.GetLocalToWorldTransform(prim), owner, owners)
    return owners, pieces, taxonomies


def _gprim_local(prim: Usd.Prim, time: Usd.TimeCode) -> tuple[np.ndarray, np.ndarray] | None:
    """A gprim's triangles in its own frame, counter-clockwise seen from outside; None if empty."""
    points, triangles = _GPRIM_READERS[prim.GetTypeName()](prim, time)
    if len(triangles) == 0:
        return None
    if not np.isfinite(points).all():
        raise UserError(f"prim {prim.GetPath()} has non-finite (NaN or inf) points")
    if UsdGeom.Gprim(prim).GetOrientationAttr().Get(time) == UsdGeom.Tokens.leftHanded:
        triangles = triangles[:, [0, 2, 1]]
    return points, triangles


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


# ------------------------------------------------------------------------------ gprim readers


def _read_mesh(prim: Usd.Prim, time: Usd.TimeCode) -> tuple[np.ndarray, np.ndarray]:
    mesh = UsdGeom.Mesh(prim)
    points = mesh.GetPointsAttr().Get(time)
    counts = mesh.GetFaceVertexCountsAttr().Get(time)
    indices = mesh.GetFaceVertexIndicesAttr().Get(time)
    if points is None or counts is None or indices is None or len(points) == 0:
        return np.zeros((0, 3)), np.zeros((0, 3), np.int64)
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    triangles = fan_triangulate(np.asarray(counts, np.int64), np.asarray(indices, np.int64))
    if len(triangles) and (triangles.min() < 0 or triangles.max() >= len(points)):
        raise UserError(f"mesh {prim.GetPath()} has faceVertexIndices outside its {len(points)} points")
    return points, triangles


def fan_triangulate(counts: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """Split polygons into triangles (v0, vk, vk+1), vectorised.

    Args:
        counts: (F,) vertices per face (faces with fewer than 3 give no triangles).
        indices: (sum(counts),) vertex index per face corner, face after face.

    Returns:
        (sum(max(counts - 2, 0)), 3) int64 vertex indices, same winding as the polygons.
    """
    if counts.sum() != len(indices):
        raise UserError(
            f"mesh faceVertexCounts sum to {int(counts.sum())} but there are {len(indices)} "
            "faceVertexIndices"
        )
    if len(counts) and (counts == counts[0]).all() and counts[0] in (3, 4):
        # The common cases, without the general gather: all triangles, or all quads.
        if counts[0] == 3:
            return indices.reshape(-1, 3)
        quads = indices.reshape(-1, 4)
        return np.stack([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]], axis=1).reshape(-1, 3)
    starts = np.cumsum(counts) - counts
    per_face = np.maximum(counts - 2, 0)
    face = np.repeat(np.arange(len(counts)), per_face)
    k = np.arange(int(per_face.sum())) - np.repeat(np.cumsum(per_face) - per_face, per_face)
    first = starts[face]
    return np.stack([indices[first], indices[first + k + 1], indices[first + k + 2]], axis=1)


def _attr(prim: Usd.Prim, name: str, time: Usd.TimeCode):
    return prim.GetAttribute(name).Get(time)


def _axis(prim: Usd.Prim, time: Usd.TimeCode) -> str:
    return str(_attr(prim, "axis", time) or "Z")


def _read_cube(prim, time):
    return usd_gprims.cube(float(_attr(prim, "size", time)))


def _read_sphere(prim, time):
    return usd_gprims.sphere(float(_attr(prim, "radius", time)))


def _read_cylinder(prim, time):
    r = float(_attr(prim, "radius", time))
    points, triangles = usd_gprims.cylinder(r, r, float(_attr(prim, "height", time)))
    return usd_gprims.along_axis(points, _axis(prim, time)), triangles


def _read_cylinder_1(prim, time):
    points, triangles = usd_gprims.cylinder(
        float(_attr(prim, "radiusBottom", time)), float(_attr(prim, "radiusTop", time)),
        float(_attr(prim, "height", time)))
    return usd_gprims.along_axis(points, _axis(prim, time)), triangles


def _read_cone(prim, time):
    points, triangles = usd_gprims.cone(float(_attr(prim, "radius", time)),
                                        float(_attr(prim, "height", time)))
    return usd_gprims.along_axis(points, _axis(prim, time)), triangles


def _read_capsule(prim, time):
    r = float(_attr(prim, "radius", time))
    points, triangles = usd_gprims.capsule(r, r, float(_attr(prim, "height", time)))
    return usd_gprims.along_axis(points, _axis(prim, time)), triangles


def _read_capsule_1(prim, time):
    points, triangles = usd_gprims.capsule(
        float(_attr(prim, "radiusBottom", time)), float(_attr(prim, "radiusTop", time)),
        float(_attr(prim, "height", time)))
    return usd_gprims.along_axis(points, _axis(prim, time)), triangles


def _read_plane(prim, time):
    return usd_gprims.plane(float(_attr(prim, "width", time)), float(_attr(prim, "length", time)),
                            _axis(prim, time))


_GPRIM_READERS = {
    "Mesh": _read_mesh,
    "Cube": _read_cube,
    "Sphere": _read_sphere,
    "Cylinder": _read_cylinder,
    "Cylinder_1": _read_cylinder_1,
    "Cone": _read_cone,
    "Capsule": _read_capsule,
    "Capsule_1": _read_capsule_1,
    "Plane": _read_plane,
}


# ---------------------------------------------------------------------- instances and metadata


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


def _first_usd_message(error: Exception) -> str:
    """The first message of a Tf error ("Error in 'F' at line N in file P : 'message'"), on one line.

    The first error is the cause (a parse error with its line and column); later ones repeat it
    ("Failed to open layer").
    """
    text = str(error)
    match = re.search(r"Error in '.*?' at line \d+ in file .*? : '(.*?)'\s*(?=\n\s*Error in|\Z)",
                      text, re.DOTALL)
    message = match.group(1) if match else text
    message = " ".join(message.split())
    return message[:300] if message else type(error).__name__
