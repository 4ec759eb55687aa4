"""Vocabularies of homes that are not ours, for the open-vocabulary splits of the dataset.

Every name here is what another home might list: snake_case or free text, singular or plural,
and none of them is a catalogue name. Some are other words for catalogue things ("candy_bar",
"remote_control", "Coffee Mug"), most are things the catalogue has never heard of ("scissors",
"lemonade", "stapler"). Each thing carries what a person would know about it, written once from
general knowledge, for the *answers* of the dataset only (the planners never read this file):

- ``say``: the words a request uses for it;
- ``colour``, ``traits`` (taste, temperature): attributes a request may name;
- ``needs``: the implicit needs of ``dataset_builder.NEEDS`` it meets;
- ``purpose``: one thing it is for, as "I need something to <purpose>" completes.

The TEST vocabulary was written first, before any of the open-vocabulary planner code, and was
not changed after; the DEV vocabulary (disjoint names, the one the planner is tuned on) after it.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Thing:
    """A pickable thing of another home's vocabulary (see the module docstring)."""

    name: str
    say: str
    colour: str | None = None
    traits: tuple[str, ...] = ()
    needs: tuple[str, ...] = ()
    purpose: str | None = None


def _t(name, say, colour=None, traits=(), needs=(), purpose=None) -> Thing:
    return Thing(name, say, colour, tuple(traits), tuple(needs), purpose)


TEST_THINGS: tuple[Thing, ...] = (
    _t("candy_bar", "candy bar", "brown", ("sweet",), ("hungry_sweet",), "satisfy my sweet tooth"),
    _t("remote_control", "remote control", "black", (), ("watch_tv",), "change the channel on the tv"),
    _t("scissors", "scissors", "grey", (), (), "cut this ribbon"),
    _t("lemonade", "lemonade", "yellow", ("cold", "sweet"), ("thirsty",), None),
    _t("Coffee Mug", "coffee mug", "white", ("hot",), ("warm_drink",), "drink my coffee"),
    _t("paperback", "paperback", None, (), ("read",), "read on the train"),
    _t("strawberries", "strawberries", "red", ("sweet",), ("healthy",), None),
    _t("lime", "lime", "green", ("sour",), ("healthy",), None),
    _t("stapler", "stapler", "black", (), (), "staple these pages together"),
    _t("earbuds", "earbuds", "white", (), ("music",), "listen to a podcast"),
    _t("flashlight", "flashlight", None, (), ("dark",), "see in the dark"),
    _t("hand_towel", "hand towel", "blue", (), ("dry",), "dry my hands"),
    _t("cough syrup", "cough syrup", "red", (), ("headache",), "soothe my cough"),
    _t("wool_scarf", "wool scarf", None, ("warm",), ("cold",), "keep my neck warm"),
    _t("packet_of_crisps", "packet of crisps", None, ("salty",), ("hungry_salty",), None),
    _t("cell_phone", "cell phone", "black", (), ("call",), "call my brother"),
    _t("toy_robot", "toy robot", "silver", (), ("bored",), None),
    _t("rubber_duck", "rubber duck", "yellow", (), ("bored",), "play with in the bath"),
    _t("hot_water_bottle", "hot water bottle", None, ("warm",), ("cold",), None),
    _t("sparkling_water", "sparkling water", None, ("cold",), ("thirsty",), None),
    _t("tea_kettle", "tea kettle", None, (), (), "boil some water"),
    _t("corkscrew", "corkscrew", None, (), ("open_bottle",), "open this wine"),
    _t("skillet", "skillet", "black", (), ("cook",), None),
    _t("dish_brush", "dish brush", None, (), ("clean",), "scrub the pots"),
    _t("mouthwash", "mouthwash", "green", (), ("teeth",), "freshen my breath"),
    _t("hand_sanitizer", "hand sanitizer", None, (), ("wash",), None),
    _t("stuffed_rabbit", "stuffed rabbit", "white", (), ("comfort",), None),
    _t("cupcakes", "cupcakes", "pink", ("sweet",), ("dessert", "hungry_sweet"), None),
    _t("bagel", "bagel", None, (), ("breakfast",), None),
    _t("pizza_slice", "pizza slice", None, ("hot",), ("meal",), None),
    _t("raincoat", "raincoat", "yellow", (), ("rain",), "stay dry in the rain"),
    _t("car_keys", "car keys", None, (), ("going_out",), "drive to work"),
    _t("tablet_computer", "tablet computer", None, (), ("work",), None),
    _t("marker_pen", "marker pen", None, (), ("write",), "label these boxes"),
    _t("magnifying_glass", "magnifying glass", None, (), ("see",), "read this tiny print"),
    _t("nasal_spray", "nasal spray", None, (), ("sneeze",), "clear my blocked nose"),
    _t("sticky notes", "sticky notes", "yellow", (), ("write",), None),
    _t("bluetooth_speaker", "bluetooth speaker", None, (), ("music",), None),
    _t("deck_of_cards", "deck of cards", None, (), ("bored",), None),
    _t("watering_can", "watering can", "green", (), (), "water the plants"),
)

TEST_RECEPTACLES: tuple[str, ...] = (
    "sideboard", "ottoman", "window_sill", "bookcase", "console_table", "vanity_unit", "hall_table",
    "side table", "footstool", "breakfast_bar", "TV cabinet", "chest_of_drawers",
)

DEV_THINGS: tuple[Thing, ...] = (
    _t("jelly_beans", "jelly beans", None, ("sweet",), ("hungry_sweet",), None),
    _t("orange_juice", "orange juice", "orange", ("cold", "sweet"), ("thirsty",), None),
    _t("iced_tea", "iced tea", None, ("cold",), ("thirsty",), None),
    _t("espresso_cup", "espresso cup", "white", ("hot",), ("warm_drink",), None),
    _t("hardcover_book", "hardcover book", None, (), ("read",), None),
    _t("comic_books", "comic books", None, (), ("read",), None),
    _t("blueberries", "blueberries", "blue", ("sweet",), ("healthy",), None),
    _t("lemon", "lemon", "yellow", ("sour",), ("healthy",), None),
    _t("kiwi", "kiwi", "green", (), ("healthy",), None),
    _t("hole_punch", "hole punch", None, (), (), "punch holes in this paper"),
    _t("headset", "headset", "black", (), ("music",), None),
    _t("torch", "torch", None, (), ("dark",), "light the way to the garden"),
    _t("bath_towel", "bath towel", "white", (), ("dry",), None),
    _t("throat_lozenges", "throat lozenges", None, (), ("headache",), "soothe my sore throat"),
    _t("fleece_blanket", "fleece blanket", "grey", ("warm",), ("cold",), None),
    _t("pretzels", "pretzels", "brown", ("salty",), ("hungry_salty",), None),
    _t("cordless_phone", "cordless phone", None, (), ("call",), None),
    _t("toy_train", "toy train", "red", (), ("bored",), None),
    _t("plush_dog", "plush dog", "brown", (), ("comfort",), None),
    _t("can_opener", "can opener", None, (), ("open_bottle",), "open this tin of beans"),
    _t("bread_knife", "bread knife", None, (), ("cut",), "slice the loaf"),
    _t("wok", "wok", "black", (), ("cook",), None),
    _t("microfiber_cloth", "microfiber cloth", "blue", (), ("clean",), "polish the mirror"),
    _t("dental_floss", "dental floss", None, (), ("teeth",), None),
    _t("nail brush", "nail brush", None, (), ("wash",), None),
    _t("night_light", "night light", None, (), ("dark",), None),
    _t("croissant", "croissant", None, (), ("breakfast",), None),
    _t("lasagna", "lasagna", None, ("hot",), ("meal",), None),
    _t("ice_cream", "ice cream", None, ("cold", "sweet"), ("dessert",), None),
    _t("rain_boots", "rain boots", "green", (), ("rain",), None),
    _t("desktop_computer", "desktop computer", None, (), ("work",), None),
    _t("highlighter", "highlighter", "yellow", (), ("write",), "mark the important lines"),
    _t("jigsaw puzzle", "jigsaw puzzle", None, (), ("bored",), None),
    _t("portable_radio", "portable radio", None, (), ("music",), "hear the news on the radio"),
    _t("neck_pillow", "neck pillow", None, (), ("sleepy",), None),
    _t("muffins", "muffins", None, ("sweet",), ("breakfast", "hungry_sweet"), None),
    _t("tape_measure", "tape measure", "yellow", (), (), "measure the window"),
    _t("dustpan", "dustpan", "red", (), ("clean",), "sweep up the crumbs"),
    _t("Tomato Soup", "tomato soup", "red", ("hot",), ("meal",), None),
    _t("sunscreen", "sunscreen", None, (), (), "protect my skin from the sun"),
)

DEV_RECEPTACLES: tuple[str, ...] = (
    "credenza", "pouf", "mantelpiece", "book_rack", "buffet_table", "dressing_table", "entryway table",
    "night_table", "foot_rest", "bar_counter", "Media Console", "wardrobe_shelf",
)
