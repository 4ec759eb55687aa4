"""Issue 14, second round: attribute requests, places inside a purpose, the k-nearest task check
and catalogue hubness in the anchors."""

import numpy as np
import pytest

from vilabot_warp.planner.analysis import _target_phrase, analyse
from vilabot_warp.planner.attributes import asked_attributes, catalogue_has
from vilabot_warp.planner.grounding import CatalogueSurfaces, anchor_similarities, thing_hubness
from vilabot_warp.planner.lexicon import object_surfaces, receptacle_surfaces, words
from vilabot_warp.planner.offline import _asks_by_attribute, _top_mean
from vilabot_warp.planner.plan import DELIVER, PlanRefusal
from vilabot_warp.scene.catalog import OBJECTS


def _analyse(query):
    return analyse(query, object_surfaces(), receptacle_surfaces({}))


def _tokens(query):
    tokens, clause_of = [], []
    for c, part in enumerate(query.split(",")):
        ws = words(part)
        tokens += ws
        clause_of += [c] * len(ws)
    return tokens, clause_of


def test_a_receptacle_inside_a_purpose_is_acted_on_not_a_place():
    a = _analyse("I need something to wipe the counter")
    assert [m.name for m in a.acted_on] == ["counter"] and not a.places
    # A new instruction after "and" is no longer the purpose.
    b = _analyse("Bring me something to eat and put it on the counter")
    assert [m.name for m in b.places] == ["counter"] and not b.acted_on


def test_the_target_phrase_skips_a_purpose():
    tokens, clause_of = _tokens("get me something to light the way to the shed")
    assert _target_phrase(tokens) == "shed"  # without clauses: the old reading
    assert _target_phrase(tokens, clause_of) is None
    tokens, clause_of = _tokens("get me something to eat and set it on the settee")
    assert _target_phrase(tokens, clause_of) == "settee"


def test_a_purpose_naming_a_missing_receptacle_is_delivered(planner):
    plan = planner.plan("I need something to wipe the counter", ["dish_cloth", "teddy"], ["couch"])
    assert plan.variant == DELIVER and plan.receptacle is None


@pytest.mark.parametrize("query, asks", [
    ("Get me something blue.", True), ("I'd like the cold one, please.", True),
    ("Fetch anything nice and salty.", True), ("I'm cold.", False),
    ("Put the red mug on the table.", False),  # names its object: an explicit request
])
def test_attribute_requests_are_recognised(query, asks):
    assert _asks_by_attribute(_analyse(query)) is asks


def test_attribute_words_and_catalogue_knowledge():
    by_name = {o.name: o for o in OBJECTS}
    assert asked_attributes(["something", "cold", "and", "sweet", "cold"]) == ("cold", "sweet")
    assert catalogue_has("yellow", by_name["banana"]) and not catalogue_has("blue", by_name["banana"])
    assert catalogue_has("chilled", by_name["soda_can"])  # the catalogue's "cold" tag
    assert catalogue_has("hot", by_name["mug"]) and catalogue_has("savoury", by_name["chips"])
    assert not catalogue_has("hot", by_name["book"])


def test_an_attribute_request_is_a_task_in_any_home(planner):
    try:
        planner.plan("Get me something blue.", ["blueberries", "stapler", "wok"], ["credenza"])
    except PlanRefusal as refusal:
        assert refusal.reason != "not_a_task", str(refusal)


def test_something_cold_is_a_cold_thing_not_a_remedy_for_the_cold(planner):
    # The need "I'm cold" calls for the blanket; a cold *thing* is the drink.
    plan = planner.plan("Get me something cold.", ["blanket", "soda_can", "book"], ["counter"])
    assert plan.object == "soda_can"


def test_top_mean_is_the_mean_of_the_k_largest_per_column():
    rng = np.random.default_rng(0)
    sims = rng.normal(size=(30, 4))
    for k in (1, 3, 8, 30, 50):
        brute = [np.mean(sorted(sims[:, c])[-min(k, 30):]) for c in range(4)]
        np.testing.assert_allclose(_top_mean(sims, k), brute)
    np.testing.assert_array_equal(_top_mean(np.zeros((0, 2)), 3), [-1.0, -1.0])


def _toy_catalogue():
    # Three things on a circle of unit vectors: "b" sits between "a" and "c", nearest both.
    angles = np.array([0.0, 0.5, 1.0])
    vectors = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    table = {("a",): "a", ("b",): "b", ("c",): "c"}
    return CatalogueSurfaces(("a", "b", "c"), table, ("a", "b", "c"), np.arange(3), vectors)


def test_thing_hubness_against_brute_force():
    cat = _toy_catalogue()
    hub = thing_hubness(cat, k=2)
    sims = cat.vectors @ cat.vectors.T
    brute = [np.mean([sims[i, j] for j in range(3) if j != i]) for i in range(3)]
    np.testing.assert_allclose(hub, brute)
    assert hub[1] > hub[0] and hub[1] > hub[2]


def test_hubness_reranks_anchors_but_keeps_the_cosine():
    cat = _toy_catalogue()
    name = np.array([np.cos(0.3), np.sin(0.3)])  # nearest "b" (the hub), then "a"
    plain = anchor_similarities("zzz", name, cat, 0.9, -1.0, 1)
    assert plain.argmax() == 1
    hub = thing_hubness(cat, k=2)
    reranked = anchor_similarities("zzz", name, cat, 0.9, -1.0, 1, hub, 10.0)
    assert reranked.argmax() == 0
    np.testing.assert_allclose(reranked[0], cat.vectors[0] @ name)


def test_a_name_that_says_its_attribute():
    from vilabot_warp.planner.attributes import names_attribute

    assert names_attribute("black_umbrella", ("black",)) == 1.0
    assert names_attribute("Black Umbrella", ("yellow",)) == -1.0
    assert names_attribute("iced_tea", ("cold",)) == 1.0  # the same temperature, another word
    assert names_attribute("iced_tea", ("yellow",)) == 0.0  # says nothing of its colour
    assert names_attribute("stapler", ("yellow",)) == 0.0


def test_something_yellow_is_not_the_black_thing(planner):
    plan = planner.plan("Could you get me something yellow?", ["black_umbrella", "Yellow Raincoat", "stapler"],
                        ["couch"])
    assert plan.object == "yellow_raincoat"
