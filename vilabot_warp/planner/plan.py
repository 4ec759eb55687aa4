"""The plan: what the planner hands the composed runner, one skill step a string.

Two shapes only, the paper's (Fig. 2b), with the home's names in snake_case::

    relocate:  Find <object> / Pick it / Find <receptacle> / Place it / Done
    deliver:   Find <object> / Pick it / Bring it to person / Done

``parse_plan`` reads a plan from text or a list of steps (numbering such as "1.", case and a
name written in words, "Find Candy Bar" for ``candy_bar``, are forgiven; the vocabulary is not);
``validate_plan`` checks it against the objects O and receptacles R of one home, whatever the
home calls them (compared as ``vocabulary.canonical_name``). A plan that fails either is never
returned to be executed: both raise ``InvalidPlan`` with the reason.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from vilabot_warp.errors import UserError
from vilabot_warp.planner.vocabulary import canonical_name

RELOCATE = "relocate"
DELIVER = "deliver"
VARIANTS = (RELOCATE, DELIVER)

#: The action vocabulary A: step templates, ``<...>`` filled with a name the home lists.
ACTIONS: tuple[str, ...] = (
    "Find <object>",
    "Pick it",
    "Find <receptacle>",
    "Place it",
    "Bring it to person",
    "Done",
)

_NAME = re.compile(r"^[a-z0-9]+(_[a-z0-9]+)*$")
_NUMBERING = re.compile(r"^\s*(?:step\s*)?\d+\s*[.):-]\s*", re.IGNORECASE)


class InvalidPlan(UserError):
    """A plan that breaks the grammar or names things the home does not have."""


class PlanRefusal(UserError):
    """The planner declines a request, and says why, instead of making a plan up.

    ``reason`` is one of ``REFUSAL_REASONS``: "empty" (no words), "not_a_task" (no request for
    an object at all), "absent" (the thing asked for is not in this home), "no_target" (the
    place to put it is not in this home), "backend" (the language model gave no valid plan), "declined" (the language model refused),
    "not_english" (the request is in another language: only English is understood).
    """

    def __init__(self, reason: str, message: str):
        super().__init__(message)
        self.reason = reason


REFUSAL_REASONS = ("empty", "not_a_task", "absent", "no_target", "backend", "declined", "not_english")


@dataclass(frozen=True)
class Plan:
    """A validated-shape plan.

    Attributes:
        variant: "relocate" (to a receptacle) or "deliver" (to the person).
        object: the goal object's name as the home lists it (canonical snake_case).
        receptacle: the target receptacle's name for "relocate", None for "deliver".
    """

    variant: str
    object: str
    receptacle: str | None = None

    def __post_init__(self):
        if self.variant not in VARIANTS:
            raise InvalidPlan(f"unknown task variant {self.variant!r} (expected relocate or deliver)")
        if not _NAME.match(self.object or ""):
            raise InvalidPlan(f"object {self.object!r} is not a snake_case name")
        if self.variant == RELOCATE:
            if not self.receptacle or not _NAME.match(self.receptacle):
                raise InvalidPlan(f"a relocate plan needs a snake_case receptacle, got {self.receptacle!r}")
        elif self.receptacle is not None:
            raise InvalidPlan("a deliver plan has no target receptacle")

    @property
    def steps(self) -> tuple[str, ...]:
        """The plan as the paper prints it, one step a string."""
        if self.variant == RELOCATE:
            return (f"Find {self.object}", "Pick it", f"Find {self.receptacle}", "Place it", "Done")
        return (f"Find {self.object}", "Pick it", "Bring it to person", "Done")

    def to_dict(self, query: str | None = None) -> dict:
        out = {"query": query} if query is not None else {}
        out["steps"] = list(self.steps)
        return out


def format_plan(plan: Plan) -> str:
    """Numbered lines, the form examples take in the LLM prompt: "1. Find cookie\\n2. Pick it..."."""
    return "\n".join(f"{i}. {step}" for i, step in enumerate(plan.steps, start=1))


def _clean_step(step: str) -> str:
    step = _NUMBERING.sub("", step.strip())
    return re.sub(r"\s+", " ", step.strip().strip(".,;")).strip()


def _split_steps(text: str) -> list[str]:
    # One step a line, or "1. Find x 2. Pick it" on one line, or "Find x / Pick it".
    text = text.replace("/", "\n").replace(";", "\n")
    text = re.sub(r"\s+(?=(?:step\s*)?\d+\s*[.):]\s)", "\n", text, flags=re.IGNORECASE)
    return [s for s in (_clean_step(line) for line in text.splitlines()) if s]


def parse_plan(plan_text: str | list[str] | tuple[str, ...]) -> Plan:
    """A ``Plan`` from text (one step a line) or a list of steps; ``InvalidPlan`` if it is not
    one of the two shapes."""
    steps = _split_steps(plan_text) if isinstance(plan_text, str) else [_clean_step(s) for s in plan_text]
    steps = [s for s in steps if s]
    if not steps:
        raise InvalidPlan("the plan is empty")
    lowered = [s.lower() for s in steps]
    for step, low in zip(steps, lowered):
        if not (low.startswith("find ") or low in ("pick it", "place it", "bring it to person", "done")):
            raise InvalidPlan(f"unknown action {step!r} (known: {', '.join(ACTIONS)})")

    def find_arg(i: int) -> str:
        if not lowered[i].startswith("find "):
            raise InvalidPlan(f"step {i + 1} should be 'Find <name>', got {steps[i]!r}")
        written = steps[i][5:].strip()
        name = canonical_name(written)
        if not _NAME.match(name):
            raise InvalidPlan(f"step {i + 1}: {written!r} is not a name")
        return name

    if len(steps) == 4 and lowered[1:] == ["pick it", "bring it to person", "done"]:
        return Plan(DELIVER, find_arg(0))
    if len(steps) == 5 and lowered[1] == "pick it" and lowered[3:] == ["place it", "done"]:
        return Plan(RELOCATE, find_arg(0), find_arg(2))
    raise InvalidPlan(
        "the steps are not a plan shape: expected 'Find <object>, Pick it, Bring it to person, Done' "
        f"or 'Find <object>, Pick it, Find <receptacle>, Place it, Done', got {steps}"
    )


def validate_plan(plan: Plan, objects, receptacles) -> Plan:
    """``plan`` if every thing it names is present in this home, else ``InvalidPlan`` saying what
    is missing. ``objects`` / ``receptacles``: names present (O and R), as listed or canonical."""
    objects, receptacles = {canonical_name(n) for n in objects}, {canonical_name(n) for n in receptacles}
    if plan.object not in objects:
        if plan.object in receptacles:
            raise InvalidPlan(f"{plan.object!r} is a receptacle, not an object that can be picked")
        raise InvalidPlan(f"this home has no {plan.object!r} (objects present: {', '.join(sorted(objects))})")
    if plan.variant == RELOCATE and plan.receptacle not in receptacles:
        raise InvalidPlan(
            f"this home has no receptacle {plan.receptacle!r} (receptacles present: {', '.join(sorted(receptacles))})"
        )
    return plan


def parse_and_validate(plan_text, objects, receptacles) -> Plan:
    return validate_plan(parse_plan(plan_text), objects, receptacles)
