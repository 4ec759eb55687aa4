"""The colour a USD stage authors for a gprim: its bound material's, else its ``displayColor``.

The loader keeps, per labelled instance, the mean of its gprims' authored colours (weighted by
triangles), so that a home written elsewhere renders in its own colours
(``Instance.attributes["display_color"]``, linear RGB in [0, 1]); ``sensors.shading`` uses it as
that instance's albedo instead of a drawn material. Read, in order:

1. The material bound for the full (or default) purpose, when its surface is a
   ``UsdPreviewSurface`` whose ``diffuseColor`` has a value (a texture connected to it has no
   single colour and is not followed).
2. ``primvars:displayColor``, constant or per element: the mean of its values.

Both are linear RGB, as USD specifies them.
"""

from __future__ import annotations

import numpy as np
from pxr import Usd, UsdGeom, UsdShade


def authored_color(prim: Usd.Prim, time: Usd.TimeCode) -> np.ndarray | None:
    """(3,) float64 linear RGB in [0, 1] the stage gives ``prim``, or None when it gives none."""
    color = _material_color(prim, time)
    if color is None:
        color = _display_color(prim, time)
    if color is None or color.shape != (3,) or not np.isfinite(color).all():
        return None
    return np.clip(color, 0.0, 1.0)


def _material_color(prim: Usd.Prim, time: Usd.TimeCode) -> np.ndarray | None:
    material, _ = UsdShade.MaterialBindingAPI(prim).ComputeBoundMaterial()
    if not material:
        return None
    shader, _, _ = material.ComputeSurfaceSource()
    if not shader or shader.GetIdAttr().Get() != "UsdPreviewSurface":
        return None
    diffuse = shader.GetInput("diffuseColor")
    if not diffuse or diffuse.HasConnectedSource():
        return None
    value = diffuse.Get(time)
    return None if value is None else np.array(value, np.float64)


def _display_color(prim: Usd.Prim, time: Usd.TimeCode) -> np.ndarray | None:
    gprim = UsdGeom.Gprim(prim)
    if not gprim:
        return None
    primvar = gprim.GetDisplayColorPrimvar()
    if not primvar or not primvar.HasAuthoredValue():
        return None
    values = primvar.ComputeFlattened(time)
    if values is None or len(values) == 0:
        return None
    return np.asarray(values, np.float64).reshape(-1, 3).mean(axis=0)
