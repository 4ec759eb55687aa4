"""World: the homes of a batch, their free-space grids, and the one ray caster over all of them."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from vilabot_warp.env.config import EnvConfig
from vilabot_warp.errors import UserError
from vilabot_warp.robot.base import BASE_RADIUS_M
from vilabot_warp.sensors.types import CameraIntrinsics


@dataclass(frozen=True)
class World:
    """Attributes:
        scenes: the homes (``SceneGeometry``), env ``i`` in ``scenes[i % len(scenes)]``.
        grids: one ``FreeSpaceGrid`` per home, for the robot centre (eroded by the base radius).
        caster: a ``RayCaster`` built over ``scenes`` (anything with its ``render``), or None for a
            world that is only read (episode drawing, pictures), never rendered.
    """

    scenes: tuple
    grids: tuple
    caster: object


def intrinsics_of(cfg: EnvConfig) -> CameraIntrinsics:
    return CameraIntrinsics(width=cfg.image_width, height=cfg.image_height, hfov_deg=cfg.hfov_deg,
                            max_range_m=cfg.max_range_m)


def load_scene(name: str, scenes_dir: str, home_seed: int = 0):
    """A home by name: ``scenes_dir/<name>.usda`` if it exists, the built-in analytic
    ``box_home`` (``box_home`` or ``box_home_<k>``), else generated from (name, home_seed), the
    same home ``vilabot`` scene authoring writes for that name and split seed."""
    if name == "box_home" or name.startswith("box_home_"):
        from vilabot_warp.env.box_home import box_home
        return box_home(name)
    path = Path(scenes_dir) / f"{name}.usda"
    if path.exists():
        from vilabot_warp.scene.usd_loader import load_stage
        return load_stage(str(path))
    try:
        from vilabot_warp.scene.generator import generate_home
    except ImportError as error:  # pragma: no cover - until the generator lands
        raise UserError(f"no home {path} and no scene generator to make {name!r}") from error
    return generate_home(name, home_seed)


def build_world(cfg: EnvConfig, scenes=None, with_caster: bool = True) -> World:
    """Load (or take) the homes, build their free-space grids and (``with_caster``) the ray caster.

    The caster's BVH build is most of the cost of a world (seconds a home on the CPU), so a
    process that only draws episodes from the homes leaves it out."""
    from vilabot_warp.scene.free_space import build_free_space
    from vilabot_warp.sensors.caster import RayCaster

    if scenes is None:
        scenes = tuple(load_scene(n, cfg.scenes_dir, cfg.home_seed) for n in cfg.scenes)
    grids = tuple(build_free_space(s, robot_radius_m=BASE_RADIUS_M) for s in scenes)
    caster = (RayCaster(scenes, intrinsics_of(cfg), backend=cfg.caster_backend, device=cfg.device, max_dynamic=4)
              if with_caster else None)
    return World(scenes=tuple(scenes), grids=grids, caster=caster)
