"""The skills by name: ``SKILLS[name]`` is the task class, ``make_skill(name)`` an instance, and
``make_env(cfg)`` the batched env running ``cfg.skill`` (or several skills, for composed episodes)."""

from __future__ import annotations

from collections.abc import Sequence

from vilabot_warp.env.batched_env import HomeEnv
from vilabot_warp.env.config import EnvConfig
from vilabot_warp.errors import UserError
from vilabot_warp.perception.segmenter import Segmenter
from vilabot_warp.skills.base import SkillTask
from vilabot_warp.skills.find_obj import FindObj
from vilabot_warp.skills.find_per import FindPer
from vilabot_warp.skills.find_tar import FindTar
from vilabot_warp.skills.gaze_at_obj import GazeAtObj
from vilabot_warp.skills.pick_obj import PickObj
from vilabot_warp.skills.place_obj import PlaceObj

SKILLS: dict[str, type[SkillTask]] = {
    cls.name: cls for cls in (FindPer, FindObj, GazeAtObj, PickObj, FindTar, PlaceObj)
}


def make_skill(name: str) -> SkillTask:
    if name not in SKILLS:
        raise UserError(f"unknown skill {name!r}; choose one of {', '.join(SKILLS)}")
    return SKILLS[name]()


def make_env(cfg: EnvConfig, world=None, segmenter: Segmenter | None = None,
             skills: Sequence[str] | None = None) -> HomeEnv:
    """The batched env for ``cfg.skill`` (or for ``skills``, the first one first, for composed runs)."""
    names = tuple(skills) if skills else (cfg.skill,)
    return HomeEnv(cfg, tasks=[make_skill(n) for n in names], world=world, segmenter=segmenter)
