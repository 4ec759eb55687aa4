"""Issue 14, sixth round: what kind of thing a longer name is, from its last word's made-thing
sense; a made thing is no food whatever its hypernyms' words; a cup is for drinking; a
medicated candy is a medicine."""

import pytest

from vilabot_warp.planner import glosses
from vilabot_warp.planner.categories import name_tags
from vilabot_warp.planner.plan import DELIVER, Plan, PlanRefusal


def test_a_longer_name_by_its_last_words_made_thing_sense():
    # "book" is first the written work, "radio" the medium: their kept senses are made things.
    assert glosses.lookup("hardcover_book")[0] == "book" and glosses.made_thing("hardcover_book")
    assert glosses.lookup("portable radio")[0] == "radio" and glosses.made_thing("portable radio")
    # ... but not a food sense that is not the word's first ("hole punch" is no drink, "plush
    # dog" no sausage).
    assert glosses.lookup("hole_punch") is None
    # ... nor a made thing of no kind the planner knows ("cutter" is first a person, then a boat).
    assert glosses.lookup("pizza_cutter") is None
    assert glosses.lookup("plush_dog") is None


def test_a_made_thing_has_no_taste_so_nothing_sour_is_refused(planner):
    home = ("hardcover_book", "stapler", "portable_radio")
    with pytest.raises(PlanRefusal) as refused:
        planner.plan("Get me something sour.", home, ("counter",))
    assert refused.value.reason == "absent"
    assert planner.plan("Get me something sour.", home + ("lemon",), ("counter",)) == Plan(DELIVER, "lemon")


def test_kinds_of_books_radios_and_cups():
    assert name_tags("hardcover_book") == {"reading", "leisure"}
    assert name_tags("portable_radio") == {"electronics", "music"}
    assert name_tags("teacup") == {"drink", "vessel"}     # WordNet's cup is crockery


def test_a_bowl_is_no_dish_to_eat(planner):
    # WordNet's crockery "dish" shares its lemma with the food "dish" (served hot, a meal).
    assert "food" not in name_tags("soup_bowl") and "food" not in name_tags("butter_dish")
    assert name_tags("lasagna") >= {"food", "meal"}
    assert planner.plan("I want some lunch.", ("soup_bowl", "stew", "stapler"), ("counter",)) == Plan(DELIVER, "stew")


def test_a_medicated_candy_is_a_medicine(planner):
    assert name_tags("cough_drops") == {"health", "medicine"}
    # ... but not a cabinet "to hold medications" nor a plant "with medicinal bark".
    assert "medicine" not in name_tags("medicine_chest") and "medicine" not in name_tags("eucalyptus")
    assert name_tags("jelly_beans") >= {"food", "sweet"}
    query = "I'm hungry, bring me something sweet."
    assert planner.plan(query, ("cough_drops", "jelly_beans", "kite"), ("counter",)) == Plan(DELIVER, "jelly_beans")
    assert planner.plan("I've got a headache.", ("cough_drops", "jelly_beans", "stapler"),
                        ("counter",)) == Plan(DELIVER, "cough_drops")


def test_kinds_whose_words_the_catalogue_tags_share():
    """Rows of general English for kinds the catalogue has a thing of (its toothbrush, tissue
    box, umbrella, remote, sponge, magazine, cookie), reached through WordNet's senses."""
    assert name_tags("toothpaste") == {"hygiene", "teeth"}        # a dentifrice, not soap
    assert name_tags("electric_toothbrush") == {"hygiene", "teeth"}
    assert name_tags("facial_tissues") == {"health", "sneeze"}    # WordNet's tissue is a paper
    assert name_tags("golf_umbrella") == {"rain", "leaving"}
    assert name_tags("tv_remote") == {"electronics", "tv"}
    assert name_tags("sponge") == {"cleaning"}
    assert name_tags("raincoat") == {"rain"} and name_tags("galoshes") == {"rain"}
    assert name_tags("earplugs") == {"sleep"}                     # no earphone for music
    assert name_tags("brownies") == {"food", "sweet", "snack"}     # a cookie
    assert name_tags("cupcakes") == {"food", "sweet", "dessert"}   # a cake, so a dessert (round 7)


def test_a_cup_named_by_a_hot_drink_holds_one(planner):
    assert name_tags("coffee_mug") >= {"drink", "warm"} and name_tags("tea cup") >= {"drink", "warm"}
    assert "warm" not in name_tags("beer_mug") and "warm" not in name_tags("iced_tea")
    # A cappuccino is a coffee: its cup is hot (refused before: a cup has no temperature of its own).
    home = ("cappuccino_cup", "stapler", "kite", "lemon")
    assert planner.plan("Get me something hot.", home, ("counter",)) == Plan(DELIVER, "cappuccino_cup")
