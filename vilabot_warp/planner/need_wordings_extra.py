"""Extra TRAIN wordings for the implicit needs, and extra TRAIN non-task utterances.

Blind augmentation: written by one engineer from the list of needs, their tags, the objects
that fit them and their original train wordings only, without seeing any test query, test need
wording, test template or test non-task. Each wording says a need the way a person might
(directly, indirectly, as a complaint or a situation) and names no catalogue object or
synonym; the builder checks both (no object mention, and no wording shared with the test
split). ``dataset_builder`` merges these into the train split only.
"""

from __future__ import annotations

EXTRA_TRAIN_WORDINGS: dict[str, tuple[str, ...]] = {
    "hungry_sweet": (
        "I could really go for something sugary", "my blood sugar is low, I need something sweet",
        "I fancy a sweet snack", "I'm hungry and want something with sugar in it", "I need a little sugar rush",
        "I deserve a treat after this long day", "I'm in the mood for something sugary to nibble on",
        "the kids are asking for a sweet snack", "I'm a bit peckish and crave something sweet",
        "I want to satisfy my sugar cravings",
    ),
    "hungry_salty": (
        "I fancy something crunchy and salty", "I want a savoury snack while I watch the game",
        "I'm craving something salty to munch on", "I need something salty, not sugary",
        "I'm peckish, something salty would be great", "I'd like a crunchy snack with some salt on it",
        "I want something to munch with a cold beer", "I have a craving for something salty",
        "I'd love a savoury bite", "I want a snack to crunch on during the film",
    ),
    "healthy": (
        "I'm on a diet and want a healthy snack", "I need some vitamins", "I want something fresh and natural to eat",
        "I'd like a snack that won't ruin my diet", "the doctor told me to eat more fruit",
        "I want something light and nutritious", "I'm trying to eat better today", "I need a low-calorie snack",
        "I want one of my five a day", "I'm hungry but I want to stay healthy",
    ),
    "meal": (
        "I need something filling to eat", "I'm so hungry I could eat a horse",
        "my stomach is growling, I need real food", "I want something substantial for lunch", "I'm ravenous",
        "I need to eat something proper before work", "I missed dinner and need food",
        "I'm hungry and a snack won't be enough", "I'd like something that fills me up",
    ),
    "breakfast": (
        "I want to eat something this morning", "it's early and I haven't had breakfast yet",
        "I need something for my morning meal", "I want to start the day with a proper breakfast",
        "I'm getting the kids' breakfast ready", "I want to make toast this morning",
        "I skipped breakfast and I'm hungry", "I never skip the most important meal of the day",
        "help me set up breakfast", "I'm hungry, it's the start of the day",
    ),
    "thirsty": (
        "my mouth is so dry", "I could use a cold drink", "I need to wet my whistle",
        "I've been running and I'm thirsty", "it's so hot, I need a drink",
        "I'm dying of thirst", "I want a refreshing drink", "I haven't had anything to drink all day",
        "I need to stay hydrated", "I'd like something cold to sip",
    ),
    "cold": (
        "it's chilly in the living room", "my feet are cold", "I need something to keep me warm",
        "the heating is broken and I'm cold", "I'm getting goosebumps", "I want to snuggle up and get cosy",
        "brr, it's cold tonight", "I need something to wrap myself in", "I can't stop shaking from the cold",
        "the room is really draughty",
    ),
    "read": (
        "I need something to read on the train", "I'm looking for a good read", "I want to lose myself in a story",
        "I'd like to catch up on my reading", "I want something to flip through", "I want to relax with some reading",
        "I'd like some reading material", "I'm tired of screens, I want to read",
        "I want to finish the chapter I started", "I feel like reading this afternoon",
        "I want to read about fashion and celebrities",
    ),
    "bored": (
        "the children have nothing to do", "my son is bored", "the kids need entertaining",
        "I want something fun for the kids", "my nephew wants to play", "the little ones are restless",
        "let's play a game in the garden", "my grandson needs something to keep him busy",
        "I want to keep the children occupied", "the kids want to play outside",
    ),
    "headache": (
        "my head is killing me", "I have a terrible migraine", "I've got a fever", "I feel sick",
        "my knee is sore", "I twisted my ankle and it hurts", "I'm running a temperature",
        "I need something to ease the pain", "my muscles ache after the gym", "I have to take my prescription",
    ),
    "sneeze": (
        "my nose is running", "I've got the sniffles", "my allergies are acting up", 
        "hay fever is killing me", "I'm sneezing all the time", "I have a stuffy nose",
        "I think I'm catching a cold, my nose keeps dripping", "I need to wipe my tears",
        "the pollen is making me sneeze",
    ),
    "going_out": (
        "I'm going out for a while", "I need to drive to the office", "I'm running late, I need to go",
        "I'm about to go grocery shopping", "I need to pay at the store", "I'm stepping out for a bit",
        "I'm going to the bank", "I need to unlock the car", "I'm meeting friends in town",
        "time to head to the office",
    ),
    "rain": (
        "it's pouring outside", "the forecast says rain and I'm going out", "I'll get soaked out there",
        "it's drizzling and I have to walk to work", "look at those dark clouds, I'm heading out",
        "I need to stay dry on my walk", "it's bucketing down", "I don't want my hair to get wet in the rain",
        "I must run an errand in the rain", "it's raining cats and dogs", "I'm walking the dog in the rain",
    ),
    "work": (
        "I have a deadline tonight", "I need to finish my report", "I'm working from home today",
        "I have to check my inbox", "I need to make a presentation", "I have a video conference with my team",
        "I want to browse the internet", "I need to type up a document", "I have to write some code",
        "I need to look something up online", "I have to send a file to my colleague",
    ),
    "write": (
        "I need to jot down an address", "I want to write a letter", "I have to fill in a form",
        "I need to scribble a note", "let me write this down before I forget", "I want to draw a quick sketch",
        "I have to sign the delivery slip", "I want to write in my diary", "I need to make a to-do list",
        "I need to write a thank-you card", "I have to take down a message",
    ),
    "music": (
        "I want some tunes", "I'd like to enjoy my playlist in peace", "I want to hear my favourite album",
        "the neighbours are noisy, I want to block them out", "I want to listen to an audiobook",
        "I'd like to listen quietly so I don't wake the baby", "I want to focus with some background music",
        "I'm going for a jog and want some music", "I want to hear the radio without bothering anyone",
        "I need to block out the noise", "I'd like to listen to my favourite band",
    ),
    "call": (
        "I have to call the plumber", "I want to ring my grandmother", "I need to text my husband",
        "I have to order a taxi", "I want to check my messages", "I need to call for a pizza",
        "I must let my boss know I'm late", "I need to dial my brother's number",
        "I want to chat with my best friend", "I have to make an appointment with the hairdresser",
        "I need to call for help",
    ),
    "watch_tv": (
        "I can't hear the show", "this channel is boring", "I want to watch a film", "the match is on soon",
        "I want to put on a movie", "I want to flick through the channels", "it's too loud, I need to lower the volume",
        "I'd like to watch cartoons with the kids", "I want to pause the programme", "I want to turn off the tv",
        "the sound is too quiet",
    ),
    "see": (
        "I can't make out the letters", "I can't read the menu without help", "the text on the screen is too small",
        "my eyes are tired and everything is fuzzy", "I'm short-sighted and can't see far",
        "I need help seeing clearly", "I can't read the label", "the letters are all blurry",
        "I can't thread the needle, my eyes are bad", "I need to read the fine print on this contract",
        "my vision is poor today",
    ),
    "dark": (
        "I can't see a thing in here", "the lights went out", "it's pitch black", "we had a blackout",
        "the room is too dim", "the bulb in the ceiling blew", "I want to set a cosy mood with soft light",
        "night has fallen and the room is dark", "I need more light", "there's a power cut",
        "I can't find my way in the dark",
    ),
    "sleepy": (
        "I want to take a nap", "I'm exhausted and want to lie down", "I can barely keep my eyes open",
        "my neck is stiff from sleeping badly", "I need something soft under my head", "I'd like to doze off for a bit",
        "I'm tired and want to rest", "I want to have a siesta", "I'm yawning all the time",
        "the guest needs somewhere soft to rest their head tonight",
    ),
    "dry": (
        "I'm dripping wet", "I just came out of the pool", "my hair is soaking wet", "I'm about to take a bath",
        "I need to dry my hands", "I'm going for a swim", "I just had a bath and I'm wet",
        "I'm sweaty after the gym", "I need to wipe my face", "I'm soaked",
        "the kids just got out of the paddling pool",
    ),
    "teeth": (
        "I just ate garlic", "I want to clean my teeth", "it's time for my dental routine",
        "my mouth tastes bad after lunch", "the dentist says I should brush more", "I have bad breath",
        "I want to do my teeth before sleeping", "there's food stuck in my teeth", "I want a fresh, clean mouth",
        "I need to brush before the meeting", "the kids need to brush their teeth",
    ),
    "wash": (
        "my hands are sticky", "I've been gardening and I'm filthy", "I need to wash up before we eat",
        "my hands are greasy from fixing the bike", "I touched something gross", "I need to get this dirt off my hands",
        "my hands smell of fish", "I want to freshen up", "the kids came in covered in mud", "I need to wash my face",
    ),
    "open_bottle": (
        "I can't open this beer", "the lid won't come off", "this drink has a metal cap",
        "I need to get this cork out", "I can't twist the cap off", "help me uncap this",
        "the beer is sealed and I can't open it", "I want to open a cold one", "I need to crack open a beer",
        "this top is too tight",
    ),
    "warm_drink": (
        "I need my morning coffee", "I want to brew some tea", "I need a caffeine fix", "I'd love a warm cuppa",
        "I'm making coffee", "I fancy a hot cocoa", "I want to make an espresso",
        "I'd like a herbal tea before sleeping", "I need something to put my coffee in", "the kettle has boiled",
        "I want to sip something hot",
    ),
    "cut": (
        "I want to dice some tomatoes", "I need to carve the roast", "I want to peel and chop the potatoes",
        "I have to trim the meat", "I need to cut this string", "I want to halve a lemon",
        "I need to mince some garlic", "I'm preparing a salad and need to chop things", "I want to cut the steak",
        "I need to fillet the fish",
    ),
    "cook": (
        "I want to make pancakes", "I'm going to flip some burgers", "I want to sauté some mushrooms",
        "I need to heat up the leftovers on the stove", "I'm frying bacon", "I want to make a stir fry",
        "I'm about to cook some sausages", "I need to scramble some eggs", "I'm preparing dinner on the hob",
        "I want to brown some onions",
    ),
    "clean": (
        "there's a sticky mess on the floor", "the kitchen is a mess", "I need to wipe down the surfaces",
        "the dog made a mess", "I knocked my drink over and it's everywhere", "I need to do the washing up",
        "there's a stain on the worktop", "I need to scrub the pots", "the stove is greasy and needs cleaning",
        "the baby threw food everywhere", "the windows are filthy",
    ),
    "comfort": (
        "my son had a nightmare", "the baby won't stop crying", "the toddler is upset",
        "the child is sad and needs comforting", "my little boy fell over and is in tears",
        "my daughter misses her mum and needs a hug", "the baby wants something fluffy",
        "my son is homesick and needs cheering up", "the kid is frightened by the thunder",
        "my little one wants something soft to sleep with",
    ),
    "dessert": (
        "let's celebrate", "it's a special occasion today", "we're having a party",
        "I want something to finish off dinner", "it's our anniversary", "I'd like a slice of something sweet after dinner",
        "the guests want something sweet after the meal", "I want a pudding", "we need something for the birthday party",
        "I'd like a sweet course after the main", "my son just graduated, let's celebrate",
    ),
}

#: Extra TRAIN non-task utterances (chit-chat, questions, statements that ask for no object).
EXTRA_TRAIN_NON_TASKS: tuple[str, ...] = (
    "I had a great weekend.", "My favourite colour is blue.", "Tell me a story.",
    "Can you speak French?", "My brother lives in Canada.",
    "That was a great match yesterday.", "You're very clever.", "I don't know.", "Maybe later.",
    "No, thank you.", "Let's talk about something else.", "What are you doing?", "How does a rainbow form?",
    "Spell the word elephant.", "I'm from Spain.", "Our neighbours are very friendly.",
    "It was nice chatting with you.", "Do you have any hobbies?", "Tell me about yourself.",
    "The garden looks beautiful this year.", "Recite a poem.", "Who wrote Hamlet?",
    "Repeat after me.", "I'm just looking around.", "Well done.", "How tall is Mount Everest?",
    "I think it's going to be a good day.", "Translate hello into German.", "Are you listening?",
    "Just kidding.", "Calculate seven times eight.", "The train was late this morning.",
    "Remind me what we talked about.",
)
