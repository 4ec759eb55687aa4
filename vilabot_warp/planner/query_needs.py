"""The implicit needs ("I am thirsty": no object named) and the non-task utterances of the query
dataset, each wording in one split only; ``train_wordings`` / ``train_non_tasks`` add the blind
extra train ones of ``need_wordings_extra``.
"""

from __future__ import annotations

from dataclasses import dataclass

from vilabot_warp.planner.need_wordings_extra import EXTRA_TRAIN_NON_TASKS, EXTRA_TRAIN_WORDINGS
from vilabot_warp.scene.catalog import OBJECTS


@dataclass(frozen=True)
class Need:
    """An implicit need: the objects carrying every tag of ``all_of`` and none of ``none_of``
    fit it; ``phrases`` say it without naming an object, split between train and test."""

    name: str
    all_of: tuple[str, ...]
    none_of: tuple[str, ...]
    train: tuple[str, ...]
    test: tuple[str, ...]

    def fitting(self) -> tuple[str, ...]:
        return tuple(o.name for o in OBJECTS
                     if all(t in o.tags for t in self.all_of) and not any(t in o.tags for t in self.none_of))


NEEDS: tuple[Need, ...] = (
    Need("hungry_sweet", ("food", "sweet"), (),
         ("I am feeling hungry, bring me something sweet", "I have a sweet tooth right now",
          "I'm craving something sugary",
          "I want a little treat", "I need some dessert-like snack"),
         ("I could go for a sugary treat", "my blood sugar is low, I want something sweet to eat")),
    Need("hungry_salty", ("food", "salty"), (),
         ("I want a salty snack", "I'm peckish for something savoury and crunchy",
          "I'd like something savoury to nibble"),
         ("I fancy something salty to munch on",)),
    Need("healthy", ("fruit",), (),
         ("I want something healthy to eat", "bring me some fruit",
          "I need a snack that is good for me"),
         ("I'm trying to eat better, get me a piece of fruit",)),
    Need("meal", ("food",), ("sweet", "snack", "fruit", "drink"),
         ("I'm starving, I need a proper meal", "I skipped lunch and I'm really hungry",
          "I want some lunch", "dinner is late and I am famished"),
         ("I haven't eaten all day",)),
    Need("breakfast", ("breakfast",), (),
         ("I want to make breakfast", "it's breakfast time, bring me something for it",
          "I just woke up and want to eat something"),
         ("I'd like something for my morning meal",)),
    Need("thirsty", ("drink",), ("warm",),
         ("I am thirsty", "I need something to drink", "bring me a drink",
          "I want something to quench my thirst", "I'm dehydrated"),
         ("I'm parched", "my throat is dry")),
    Need("cold", ("cold_weather",), (),
         ("I am cold", "it's freezing in here",
          "I'm freezing on the sofa", "I need to warm up"),
         ("I'm shivering", "I feel chilly")),
    Need("read", ("reading", "leisure"), (),
         ("I want something to read", "I'd like to read for a while", "I want to read in bed tonight",
          "I'd like a good story"),
         ("I'm bored and want a story to get lost in",)),
    Need("bored", ("toy",), (),
         ("the kids are bored, bring them something to play with", "I want to play",
          "the children want to have some fun", "I'd like a game to pass the time"),
         ("my son needs something to entertain himself",)),
    Need("headache", ("medicine",), (),
         ("I have a headache", "I'm not feeling well, I need something for the pain",
          "I'm in pain", "my back aches badly"),
         ("my head is pounding", "I think I'm coming down with a fever")),
    Need("sneeze", ("sneeze",), (),
         ("I keep sneezing", "I have a runny nose",
          "I have a cold and keep coughing"),
         ("I need to blow my nose",)),
    Need("going_out", ("leaving",), ("rain",),
         ("I'm about to leave the house", "I'm heading out now",
          "I'm leaving for work", "I need to lock up on my way out"),
         ("I'm off to the shops",)),
    Need("rain", ("rain",), (),
         ("it's raining outside and I have to go out", "I don't want to get wet outside",
          "there's a storm outside and I'm going out"),
         ("it's pouring out there",)),
    Need("work", ("work", "electronics"), (),
         ("I need to get some work done", "I have to answer my emails",
          "I need to join an online meeting", "I have to do my homework online"),
         ("I've got a report to finish",)),
    Need("write", ("writing",), (),
         ("I need to write something down", "I want to take some notes",
          "I need to sign something", "I want to make a shopping list"),
         ("I have to jot down a number",)),
    Need("music", ("music",), (),
         ("I want to listen to music", "I'd like to hear some songs",
          "I'd like to listen to a podcast without disturbing anyone"),
         ("I want to enjoy my playlist quietly",)),
    Need("call", ("calling",), (),
         ("I need to call my mother", "I have to ring the doctor",
          "I need to make a call", "I have to get in touch with my sister"),
         ("I want to text my friend",)),
    Need("watch_tv", ("tv",), (),
         ("I want to change the channel", "I'd like to watch the news on tv",
          "I want to switch on the tv", "my show is about to start"),
         ("the volume is too loud",)),
    Need("see", ("vision",), (),
         ("I can't read the small print", "everything looks blurry to me",
          "I can't see the words on this page clearly", "my eyesight is bad without help"),
         ("my eyes are struggling with this tiny text",)),
    Need("dark", ("light",), (),
         ("it's too dark in here", "the power is out and it's dark",
          "I need some light in here", "it's getting dark and I want to light up the room"),
         ("I can barely see anything, it's so dim",)),
    Need("sleepy", ("sleep",), (),
         ("I'm sleepy and my neck hurts", "I want to lie down and rest my head",
          "I'm going to sleep on the couch tonight",
          "I want to be comfortable while I sleep"),
         ("I'd like to take a nap",)),
    Need("dry", ("drying",), (),
         ("I just got out of the shower", "my hands are wet",
          "I need to dry off"),
         ("I'm dripping wet after my bath",)),
    Need("teeth", ("teeth",), (),
         ("I want to brush my teeth", "my breath smells",
          "I want fresh breath before my date"),
         ("I have to clean my teeth before bed",)),
    Need("wash", ("washing",), (),
         ("my hands are dirty", "I need to wash my hands",
          "I need to clean my hands before dinner"),
         ("my fingers are sticky",)),
    Need("open_bottle", ("opening",), (),
         ("I can't get the cap off this drink", "I need to open a bottle",
          "this cap is stuck"),
         ("this beer won't open",)),
    Need("warm_drink", ("warm", "drink"), (),
         ("I want to make some hot tea", "I'd like a hot coffee",
          "I want something hot to drink"),
         ("I fancy some hot cocoa",)),
    Need("cut", ("cutting",), (),
         ("I need to slice some vegetables", "I want to chop an onion",
          "I need to cut some cheese"),
         ("I have to dice these carrots",)),
    Need("cook", ("cooking",), (),
         ("I'm going to fry some eggs", "I want to cook dinner",
          "I'm making an omelette", "I want to stir-fry some vegetables"),
         ("I'd like to make pancakes",)),
    Need("clean", ("cleaning",), (),
         ("I spilled something on the floor", "I need to scrub a mess",
          "the table is dirty and needs wiping"),
         ("there's a sticky stain I have to wipe",)),
    Need("comfort", ("comfort", "toy"), (),
         ("my daughter is scared and wants something to cuddle", "the baby needs something soft to hug",
          "my little one is crying and needs a soft friend"),
         ("I feel lonely and want something cuddly",)),
    Need("dessert", ("dessert",), (),
         ("it's my birthday and I want dessert", "I'd like something to celebrate with after dinner",
          "I want something sweet after my meal"),
         ("we are having a party and need a treat to share",)),
)

#: Things people say to a robot that are not fetch-or-move tasks: the planner must refuse them.
#: Written to ``non_tasks.jsonl`` (split like the rest), not counted among the four query types.
NON_TASKS: dict[str, tuple[str, ...]] = {
    "train": (
        "What time is it?", "Tell me a joke.", "How are you today?", "What is your name?",
        "Good morning!", "Thank you, that's all.", "Who won the football game last night?",
        "What colour is the sky?", "Can you sing a song?", "How old are you?", "Never mind.",
        "What day is it today?", "Do you like music?", "Where were you born?", "Goodnight robot.",
        "What is the capital of France?", "How many legs does a spider have?", "I love you.",
        "Are you a robot?", "What is two plus two?", "Is the apple red?", "How big is the couch?",
        "Which room is the kitchen?", "Stop talking.", "Hello there.", "Explain quantum physics.",
        "What should I name my cat?", "Who is the president?", "Say something funny.",
        "What did you have for breakfast?",
        # Greetings, farewells, thanks and other pleasantries (a class of their own: they name
        # no object and no need, yet are short and friendly like many requests).
        "Hello!", "Hey robot.", "Good evening.", "Good afternoon, robot.", "Welcome back.",
        "Lovely to see you again.", "Goodbye.", "Bye for now.", "Take care.", "Have a nice day.",
        "Talk to you tomorrow.", "Thanks a lot.", "Cheers.", "You're welcome.", "Sorry about that.",
        "Good job, robot.", "Congratulations!",
        # Other talk that is no fetch-or-move task: replies, statements, commands of other kinds.
        "Okay, sounds good.", "Let me think for a moment.", "I'm fine, thank you.", "That's interesting.",
        "We had a lovely day at the beach.", "My sister is visiting next week.", "Wake me up at seven.",
        "Dance for me.", "Count to ten.", "Be quiet.",
    ),
    "test": (
        "What's the weather like?", "Hi, how's it going?", "Can you tell me a story?",
        "What year is it?", "Who made you?", "Do you dream?", "What is the meaning of life?",
        "Nice to meet you.", "How tall is the fridge?", "What does a cookie taste like?",
        "See you later.", "Is it going to snow tomorrow?", "What's your favourite colour?",
        "Play some jazz.", "How far away is the moon?",
    ),
}


def train_wordings(need: Need) -> tuple[str, ...]:
    """The train wordings of ``need``: its own and the blind extra ones."""
    return need.train + EXTRA_TRAIN_WORDINGS.get(need.name, ())


def train_non_tasks() -> tuple[str, ...]:
    return NON_TASKS["train"] + EXTRA_TRAIN_NON_TASKS
