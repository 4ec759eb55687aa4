"""What each catalogue object is for: short functional descriptions, the world knowledge a
language model brings ("a remote changes the TV channel"), for the offline planner's
implicit-need scorer (a request that names no object is matched to what objects are *used for*,
beside their catalogue tags and the need wordings of the examples).

One entry per catalogue object, written once for the whole catalogue from general knowledge of
the things (what it is, what it is used for, which needs it meets), not from the dataset's
queries. Each phrase is embedded on its own; an object scores its best phrase.
"""

from __future__ import annotations

OBJECT_USES: dict[str, tuple[str, ...]] = {
    # Food and drink.
    "apple": ("an apple", "a piece of fruit to eat", "a healthy snack"),
    "banana": ("a banana", "a piece of fruit to eat", "a quick snack for energy"),
    "orange": ("an orange", "a juicy citrus fruit", "vitamin C for a healthy diet"),
    "pear": ("a pear", "a piece of fruit to eat", "a healthy snack"),
    "cookie": ("a cookie", "a sweet biscuit", "a snack with tea or milk"),
    "candy": ("candy", "sugary sweets", "a treat when craving sugar"),
    "chocolate": ("a chocolate bar", "a sweet treat", "something for a sweet tooth"),
    "cake": ("a cake", "a sweet dessert", "something to celebrate a birthday"),
    "donut": ("a donut", "a sweet fried pastry", "a sugary snack"),
    "chips": ("a bag of crisps", "a salty crunchy snack", "something to munch while watching tv"),
    "crackers": ("crackers", "a salty savoury snack", "crunchy biscuits to eat with cheese"),
    "bread": ("a loaf of bread", "bread for toast", "bread to make a sandwich", "food that fills you up"),
    "sandwich": ("a sandwich", "a quick lunch", "a filling meal when hungry"),
    "cereal_box": ("a box of cereal", "a breakfast to eat with milk", "food for the morning"),
    "soda_can": ("a can of soda", "a fizzy sweet drink", "a cold drink to quench thirst"),
    "water_bottle": ("a bottle of water", "water to drink", "a drink when thirsty"),
    "juice_box": ("a juice box", "fruit juice to drink", "a sweet cold drink"),
    "milk_carton": ("a carton of milk", "milk to drink", "milk for cereal or coffee"),
    # Tableware and kitchen tools.
    "cup": ("a cup", "a glass to drink from", "something to pour a drink into"),
    "mug": ("a mug", "a mug of hot tea or coffee", "a warm drink"),
    "wine_glass": ("a wine glass", "a glass for wine", "a toast at dinner"),
    "bowl": ("a bowl", "a bowl for soup or cereal", "a dish to serve salad in"),
    "plate": ("a plate", "a plate to eat from", "a dish to serve food on"),
    "knife": ("a kitchen knife", "cut or slice food", "chop vegetables"),
    "spoon": ("a spoon", "eat soup or cereal", "stir a drink"),
    "fork": ("a fork", "eat a meal", "cutlery for dinner"),
    "bottle_opener": ("a bottle opener", "open a bottle", "take off a bottle cap"),
    "spatula": ("a spatula", "flip food in a frying pan", "a cooking utensil"),
    "pan": ("a frying pan", "fry or cook food on the stove", "cook a meal"),
    "sponge": ("a sponge", "wipe up a spill", "scrub dirty dishes", "clean a surface"),
    # Reading, work and electronics.
    "book": ("a book", "a novel to read", "a story to relax with"),
    "magazine": ("a magazine", "something light to read", "pictures and articles to browse"),
    "newspaper": ("a newspaper", "read the news", "find out what happened today"),
    "laptop": ("a laptop computer", "work on a computer", "write a document or send emails",
               "join a video call"),
    "phone": ("a mobile phone", "call someone", "text someone", "check messages"),
    "remote": ("a tv remote control", "change the tv channel", "turn the volume up or down",
               "switch the tv on or off"),
    "headphones": ("a pair of headphones", "listen to music", "listen without disturbing others"),
    "pen": ("a pen", "write something", "sign a paper"),
    "notebook": ("a notebook", "write notes", "make a list on paper"),
    "glasses": ("reading glasses", "see small print", "help with poor eyesight"),
    # Toys.
    "toy_plane": ("a toy plane", "a toy to play with", "something to keep a child busy"),
    "toy_car": ("a toy car", "a toy to play with", "something to keep a child busy"),
    "teddy_bear": ("a teddy bear", "a soft toy to cuddle", "comfort for an upset child"),
    "ball": ("a ball", "play a game", "play sport outside"),
    # Going out.
    "backpack": ("a backpack", "carry books to school", "pack things for a trip"),
    "handbag": ("a handbag", "carry your things", "going out"),
    "keys": ("a bunch of keys", "lock the door", "going out"),
    "wallet": ("a wallet", "money and cards to pay for things", "going out"),
    "umbrella": ("an umbrella", "stay dry in the rain", "going out in bad weather"),
    # Comfort, bath and health.
    "blanket": ("a blanket", "keep warm", "wrap up when cold"),
    "pillow": ("a pillow", "rest your head", "sleep comfortably", "lie down"),
    "towel": ("a towel", "dry yourself", "after a shower or a bath"),
    "toothbrush": ("a toothbrush", "brush your teeth", "keep your teeth clean"),
    "soap": ("a bar of soap", "wash your hands", "get clean"),
    "medicine_bottle": ("a bottle of medicine", "painkillers for pain or aches", "treat an illness"),
    "tissue_box": ("a box of tissues", "a runny nose", "sneezing or a cold"),
    # Decoration and light.
    "vase": ("a vase", "hold flowers", "decorate a room"),
    "candle": ("a candle", "some light", "a cosy mood"),
    "lamp": ("a lamp", "light up a room", "light to read by"),
}


#: What colour a thing usually is, where it has a usual colour (a request may name it: "the
#: yellow fruit"). General knowledge of the things, not the catalogue's render colours.
OBJECT_COLOURS: dict[str, tuple[str, ...]] = {
    "apple": ("red", "green"), "banana": ("yellow",), "orange": ("orange",), "pear": ("green",),
    "cookie": ("brown",), "chocolate": ("brown",), "bread": ("brown",), "milk_carton": ("white",),
    "water_bottle": ("clear",), "soda_can": ("red",), "plate": ("white",), "knife": ("silver",),
    "spoon": ("silver",), "fork": ("silver",), "sponge": ("yellow",), "newspaper": ("grey",),
    "remote": ("black",), "phone": ("black",), "laptop": ("grey",), "teddy_bear": ("brown",),
    "keys": ("silver",), "wallet": ("brown",), "umbrella": ("black",), "pillow": ("white",),
    "tissue_box": ("white",), "candle": ("white",), "pan": ("black",),
}


def use_phrases() -> tuple[tuple[str, str], ...]:
    """(object name, phrase) for every phrase, in catalogue order: its uses, then its usual
    colours ("a yellow banana")."""
    from vilabot_warp.scene.catalog import OBJECTS

    return tuple((o.name, phrase) for o in OBJECTS
                 for phrase in OBJECT_USES[o.name] + tuple(f"a {c} {o.name.replace('_', ' ')}"
                                                           for c in OBJECT_COLOURS.get(o.name, ())))
