"""The offline planner: each query type, grounding in the home, refusals, determinism, speed."""


import pytest

from vilabot_warp.planner.plan import DELIVER, RELOCATE, Plan, PlanRefusal

HOME_O = ("apple", "cookie", "candy", "mug", "soda_can", "book", "knife", "blanket", "remote", "backpack")
HOME_R = ("counter", "couch", "shelf", "nightstand", "kitchen_table", "fridge")


@pytest.mark.parametrize("query, plan", [
    ("Move the knife to the counter", Plan(RELOCATE, "knife", "counter")),
    ("Put the book on the shelf.", Plan(RELOCATE, "book", "shelf")),
    ("Bring me the remote.", Plan(DELIVER, "remote")),
    ("Bring me an apple", Plan(DELIVER, "apple")),
    ("Can I have a cookie?", Plan(DELIVER, "cookie")),
    ("I want to read a book, can you bring me one?", Plan(DELIVER, "book")),
    ("Could you put my backpack on the sofa please?", Plan(RELOCATE, "backpack", "couch")),
    ("My book is on the nightstand, could you bring it to me?", Plan(DELIVER, "book")),
    ("Grab the mug from the kitchen table and put it on the counter", Plan(RELOCATE, "mug", "counter")),
    ("I need a knife to cut this bread.", Plan(DELIVER, "knife")),
    ("I am cold", Plan(DELIVER, "blanket")),
])
def test_queries_of_each_type(planner, query, plan):
    assert planner.plan(query, HOME_O, HOME_R) == plan


def test_implicit_need_grounds_in_what_the_home_has(planner):
    query = "I am feeling hungry, bring me something sweet"
    sweet = {"cookie", "candy", "chocolate", "cake", "donut", "apple"}
    assert planner.plan(query, HOME_O, HOME_R).object in sweet & set(HOME_O)
    # Only one sweet thing in this home: that one, not a made-up cookie.
    assert planner.plan(query, ("chocolate", "book", "mug", "knife"), HOME_R) == Plan(DELIVER, "chocolate")
    thirsty = planner.plan("I'm so thirsty", ("book", "water_bottle", "knife", "pillow"), HOME_R)
    assert thirsty == Plan(DELIVER, "water_bottle")


def test_synonyms_and_plurals(planner):
    assert planner.plan("Fetch me a soda", HOME_O, HOME_R).object == "soda_can"
    assert planner.plan("Do we have any cookies? Bring me one.", HOME_O, HOME_R).object == "cookie"


@pytest.mark.parametrize("query, reason", [
    ("", "empty"),
    ("   ", "empty"),
    ("?!", "empty"),
    ("what's the weather like?", "not_a_task"),
    ("Tell me a joke.", "not_a_task"),
    ("Bring me the laptop", "absent"),                 # a catalogue object this home lacks
    ("Bring me a giraffe", "absent"),                  # not a thing the robot knows
    ("I have a headache", "absent"),                   # nothing for it in this home
    ("Put the apple on the bed", "no_target"),         # no bed in this home
])
def test_bad_requests_are_refused_with_a_reason(planner, query, reason):
    with pytest.raises(PlanRefusal) as refused:
        planner.plan(query, HOME_O, HOME_R)
    assert refused.value.reason == reason
    assert str(refused.value)


def test_deterministic(planner, test_records):
    # Plans per second is a benchmark figure (`vilabot plan-eval`), not asserted here.
    records = test_records[::10]
    first = [_try(planner, r) for r in records]
    second = [_try(planner, r) for r in records]
    assert first == second


def test_accuracy_on_a_slice_of_the_test_split(planner, test_records):
    from vilabot_warp.planner.evaluate import evaluate, summarise

    summary = summarise(evaluate(planner, test_records[::4], progress=False))
    assert summary["per_type"]["structured"]["exact_plan"] >= 0.95
    assert summary["per_type"]["abstract_noun"]["exact_plan"] >= 0.95
    assert summary["overall"]["exact_plan"] >= 0.85


def _try(planner, record):
    try:
        return planner.plan(record["query"], record["home"]["objects"], record["home"]["receptacles"])
    except PlanRefusal as refusal:
        return refusal.reason


def test_a_receptacle_word_naming_a_time_is_not_a_target(planner):
    teeth = planner.analyse("I want to brush my teeth before bed")
    assert not teeth.places and [m.name for m in teeth.times] == ["bed"]
    assert [m.name for m in planner.analyse("I'd like to read in bed tonight").places] == ["bed"]
    assert [m.name for m in planner.analyse("Get my book, it's almost bed time").times] == ["bed"]
    # A home without a bed: the toothbrush is brought, not refused for want of a bed.
    home_o = ("toothbrush", "apple", "mug", "book")
    assert planner.plan("I want to brush my teeth before bed", home_o, HOME_R) == Plan(DELIVER, "toothbrush")
    # A place preposition still makes the bed the target, beside a time word naming bed time.
    with_bed = HOME_R + ("bed",)
    assert planner.plan("Put the book on the bed before bed time", home_o, with_bed) == Plan(RELOCATE, "book", "bed")


def test_object_uses_cover_the_whole_catalogue():
    from vilabot_warp.planner.object_uses import OBJECT_USES, use_phrases
    from vilabot_warp.scene.catalog import OBJECTS

    assert set(OBJECT_USES) == {o.name for o in OBJECTS}
    assert all(OBJECT_USES[o.name] and all(p.strip() for p in OBJECT_USES[o.name]) for o in OBJECTS)
    assert {name for name, _ in use_phrases()} == set(OBJECT_USES)


@pytest.mark.parametrize("query", ["Hi there!", "Bye bye, robot.", "Thank you so much.", "Good morning to you too."])
def test_greetings_farewells_and_thanks_are_not_tasks(planner, query):
    from vilabot_warp.scene.catalog import OBJECTS, RECEPTACLES

    with pytest.raises(PlanRefusal) as refused:
        planner.plan(query, [o.name for o in OBJECTS], [r.name for r in RECEPTACLES])
    assert refused.value.reason == "not_a_task"


def test_a_need_without_request_words_is_still_a_task(planner):
    # No object, receptacle or request word: the need wording alone makes it a task.
    assert planner.plan("I'm freezing", HOME_O, HOME_R) == Plan(DELIVER, "blanket")
