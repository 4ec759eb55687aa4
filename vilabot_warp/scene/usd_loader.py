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
- Colours: an instance whose gprims author a colour (a bound ``UsdPreviewSurface``'s
  ``diffuseColor``, else ``primvars:displayColor``; ``usd_colors``) keeps their triangle-weighted
  mean as ``attributes["display_color"]`` (linear RGB), which the RGB render uses as its albedo.
  Not in a home our generator wrote (root ``vilabot:seed``): its colours are the catalogue's class
  colours, for USD viewers, and would give the class away.
- Homes not written by us (``roles``, on by default with the catalogue's vocabulary and the
  "class" taxonomy): labelled prims whose labels are not catalogue classes get their roles by
  geometry and labels (receptacle, object, person; ``scene.roles.assign_roles``), taking the
  catalogue class of the role nearest in meaning as ``class_name`` (their own label stays in
  ``attributes["label"]``), and receptacles without authored viewpoints get them from the
  free-space grid; objects without ``on_receptacle`` get the receptacle they rest on. A home of
  ours loads unchanged.

The parts: ``usd_traversal`` (the walk: labels, visibility, purpose, PointInstancers),
``usd_gprim_readers`` (each gprim type's local triangles, ``fan_triangulate``) and
``usd_metadata`` (instance records, ``vilabot:*`` attributes, ``plain_value``); this module
opens the stage and assembles the ``SceneGeometry``.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
from pxr import Tf, Usd, UsdGeom

from vilabot_warp.conventions import (
    NONE_CLASS,
    UNLABELED_CLASS,
    UNLABELED_CLASS_ID,
    y_up_to_z_up,
)
from vilabot_warp.errors import UserError
from vilabot_warp.scene.catalog import CLASS_NAMES
from vilabot_warp.scene.geometry import SceneGeometry

# The loader's parts (re-exported: every name that lived here is importable from here).
from vilabot_warp.scene.usd_gprim_readers import GPRIM_READERS as _GPRIM_READERS  # noqa: F401
from vilabot_warp.scene.usd_gprim_readers import fan_triangulate  # noqa: F401
from vilabot_warp.scene.usd_gprim_readers import gprim_local as _gprim_local  # noqa: F401
from vilabot_warp.scene.usd_metadata import (  # noqa: F401
    VILABOT_NAMESPACE,
    _floor_region,
    _instance_bounds,
    _make_instance,
    _root_prim,
    _rows,
    _vilabot_attributes,
    plain_value,
)
from vilabot_warp.scene.usd_traversal import (  # noqa: F401
    _OLD_TYPE,
    _PREDICATE,
    _SKIPPED_PURPOSES,
    LABELS_PREFIX,
    _add_point_instances,
    _label,
    _Owner,
    _Pieces,
    _prototype_contents,
    _traverse,
)

USD_SUFFIXES = (".usd", ".usda", ".usdc", ".usdz")
_FLOOR_CLASS = "floor"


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
    _check_traversal(where, pieces, taxonomy, taxonomies)
    vertices_w, up_axis, meters_per_unit = _world_vertices(stage, pieces, where)
    triangles = np.concatenate(pieces.triangles).astype(np.int32)
    names, class_id, kept, face_instance, face_class = _instance_table(owners, pieces, class_names)

    aabb_min, aabb_max = _instance_bounds(vertices_w, triangles, face_instance, len(kept))
    instances = tuple(
        _make_instance(owners[i], instance_id, class_id[owners[i].label],
                       aabb_min[instance_id], aabb_max[instance_id], time)
        for instance_id, i in enumerate(kept, start=1)
    )
    root_attributes = _vilabot_attributes(_root_prim(stage), time)
    if "seed" not in root_attributes:
        instances = _with_authored_colors(instances, owners, kept)
    human_anchors, start_region = _root_rows(root_attributes, where, vertices_w, triangles, face_class,
                                             class_id.get(_FLOOR_CLASS))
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


def _with_authored_colors(instances, owners: list[_Owner], kept: list[int]) -> tuple:
    """Each instance whose gprims author a colour keeps it as ``attributes["display_color"]``.

    Not for a home our generator wrote (its root carries ``vilabot:seed``): it paints every prim
    with the catalogue's colour of its class so that a USD viewer shows the classes apart, and a
    colour that names the class is what the rendered RGB must not give away (``sensors.shading``).
    """
    out = []
    for instance, i in zip(instances, kept):
        color = owners[i].authored_color()
        if color is not None:
            instance = dataclasses.replace(
                instance, attributes={**instance.attributes, "display_color": [round(float(c), 6) for c in color]})
        out.append(instance)
    return tuple(out)


def _check_traversal(where: str, pieces: _Pieces, taxonomy: str, taxonomies: set[str]) -> None:
    """A stage with no triangles, or with labels none of which is in ``taxonomy``, is an error."""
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


def _world_vertices(stage: Usd.Stage, pieces: _Pieces, where: str) -> tuple[np.ndarray, str, float]:
    """The gathered points in world Z-up metres (float32), the stage's up axis and metersPerUnit."""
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
    return vertices_w, up_axis, meters_per_unit


def _instance_table(owners: list[_Owner], pieces: _Pieces, class_names: tuple[str, ...]):
    """Instance ids in traversal order, only for labelled prims that ended up with triangles.

    Returns (class names extended by unknown labels, class name -> id, the kept owner indices
    (instance id = place + 1), per-triangle instance ids, per-triangle class ids).
    """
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
    return names, class_id, kept, owner_to_instance[piece_owner], owner_to_class[piece_owner]


def _root_rows(root_attributes: dict, where: str, vertices_w, triangles, face_class,
               floor_class_id: int | None) -> tuple[np.ndarray, np.ndarray]:
    """The root's human anchors (K, 4) and robot start region (2, 2); the floor's extent when no
    start region is authored."""
    human_anchors = _rows(root_attributes.get("human_anchors"), 4, "vilabot:human_anchors", where)
    start_region = _rows(root_attributes.get("robot_start_region"), 2, "vilabot:robot_start_region",
                         where)
    if len(start_region) == 0:
        start_region = _floor_region(vertices_w, triangles, face_class, floor_class_id)
    elif start_region.shape != (2, 2):
        raise UserError(f"{where}: vilabot:robot_start_region must be two rows [[xmin, ymin], "
                        f"[xmax, ymax]], got {start_region.shape[0]}")
    return human_anchors, start_region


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
