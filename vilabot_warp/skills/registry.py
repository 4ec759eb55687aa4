"""The skills by name: ``SKILLS[name]`` is the task class, ``make_skill(name)`` an instance."""

from __future__ import annotations

from vilabot_warp.errors import UserError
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
