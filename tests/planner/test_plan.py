"""The plan grammar: parse/format round trips and the validator."""

import pytest

from vilabot_warp.planner.plan import (
    DELIVER,
    RELOCATE,
    InvalidPlan,
    Plan,
    format_plan,
    parse_and_validate,
    parse_plan,
    validate_plan,
)
from vilabot_warp.scene.catalog import OBJECTS, RECEPTACLES


def test_paper_plans_parse_to_their_shape():
    deliver = parse_plan(["Find bottle_opener", "Pick it", "Bring it to person", "Done"])
    assert deliver == Plan(DELIVER, "bottle_opener")
    relocate = parse_plan("Find backpack / Pick it / Find couch / Place it / Done")
    assert relocate == Plan(RELOCATE, "backpack", "couch")
    assert relocate.steps == ("Find backpack", "Pick it", "Find couch", "Place it", "Done")


@pytest.mark.parametrize("obj", [o.name for o in OBJECTS[::5]])
@pytest.mark.parametrize("rec", [None] + [r.name for r in RECEPTACLES[::6]])
def test_format_parse_round_trip(obj, rec):
    plan = Plan(RELOCATE if rec else DELIVER, obj, rec)
    assert parse_plan(format_plan(plan)) == plan
    assert parse_plan(list(plan.steps)) == plan
    assert parse_plan(" ".join(f"{i}) {s}." for i, s in enumerate(plan.steps, 1))) == plan


def test_numbering_and_case_of_actions_are_forgiven():
    text = "Action steps:\n1. find cookie\n2. PICK IT\n3. bring it to person\n4. done."
    with pytest.raises(InvalidPlan):  # a header line is not a step
        parse_plan(text)
    assert parse_plan(text.split("\n", 1)[1]) == Plan(DELIVER, "cookie")


@pytest.mark.parametrize("bad", [
    "",
    "Find cookie\nEat it\nDone",                                    # unknown action
    "Find cookie\nPick it\nThrow it\nDone",
    "Find ?!\nPick it\nBring it to person\nDone",                   # not a name at all
    "Find cookie\nPick it\nDone",                                   # no delivery, no placing
    "Find cookie\nPick it\nFind counter\nDone",                     # Place it missing
    "Pick it\nFind cookie\nBring it to person\nDone",               # wrong order
    "Find cookie\nPick it\nBring it to person\nDone\nDone",
])
def test_malformed_plans_are_rejected(bad):
    with pytest.raises(InvalidPlan):
        parse_plan(bad)


def test_plan_fields_are_checked():
    with pytest.raises(InvalidPlan):
        Plan("teleport", "cookie")
    with pytest.raises(InvalidPlan):
        Plan(RELOCATE, "cookie")            # relocate without target
    with pytest.raises(InvalidPlan):
        Plan(DELIVER, "cookie", "counter")  # deliver with target


def test_validator_requires_things_present():
    objects, receptacles = ("cookie", "mug"), ("counter", "couch")
    plan = Plan(RELOCATE, "mug", "couch")
    assert validate_plan(plan, objects, receptacles) is plan
    with pytest.raises(InvalidPlan, match="no 'apple'"):
        validate_plan(Plan(DELIVER, "apple"), objects, receptacles)
    with pytest.raises(InvalidPlan, match="no receptacle 'bed'"):
        validate_plan(Plan(RELOCATE, "mug", "bed"), objects, receptacles)
    with pytest.raises(InvalidPlan, match="receptacle, not an object"):
        validate_plan(Plan(DELIVER, "counter"), objects, receptacles)
    with pytest.raises(InvalidPlan):
        parse_and_validate("Find toaster\nPick it\nBring it to person\nDone", objects, receptacles)


def test_names_in_words_are_the_home_s_names():
    # "Find Cookie Jar" means the home's cookie_jar, however the home spelled it; a name the
    # home does not list stays invalid.
    plan = parse_plan("Find Cookie Jar\nPick it\nFind TV cabinet\nPlace it\nDone")
    assert plan == Plan(RELOCATE, "cookie_jar", "tv_cabinet")
    assert validate_plan(plan, ("Cookie Jar", "mug"), ("TV Cabinet",)) is plan
    with pytest.raises(InvalidPlan, match="no 'cookie_jar'"):
        validate_plan(plan, ("cookie", "jar"), ("tv_cabinet",))
