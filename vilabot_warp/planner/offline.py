"""The offline planner: retrieval over example queries E plus grounding in the home's O and R.

No language model is needed: the packaged MiniLM sentence model embeds a few short texts a query.
The home's names may be anything (``vocabulary``): they are grounded by what they mean
(``grounding``), and the catalogue's knowledge (needs, uses, descriptions) helps where a name is,
or is like, a catalogue thing.

0. A request that is empty or not in English is refused saying so (``language``).
1. Find what the query names (``analysis``): the home's objects and receptacles by their own
   words (singular or plural), a catalogue thing by its name, synonym or plural, receptacles by
   an alias learnt from E's annotations ("sofa" -> couch). An object after "this"/"these" or in
   a purpose after "something" ("something to cut the bread") is a context, not the goal; a
   receptacle after "from"/"off"/"out of" is where the object is; a receptacle word governed by
   a time preposition ("before bed") names a time and is no place at all.
2. Delexicalise (goal -> "thing", receptacles -> "place") and embed the query, each clause of it,
   the words around each receptacle mention and the request's object phrase, in one batch.
3. Task check: a query that only asks questions ("what's the weather like?"), or no part of
   which is nearer the examples than the non-task examples (greetings, farewells, thanks and
   chat among them; each side by the mean of its ``task_neighbours`` nearest), is refused as
   not a task; a request for a thing by an attribute ("get me something blue") is a task; so is one with no intent at all (no object, no
   receptacle, no request word) whose best need wording fits it by less than
   ``need_chat_margin`` better than the non-task examples ("See you later").
4. Target: each receptacle mention is voted target-or-location by the nearest examples (half on
   the words around it, half on the whole query), so "my keys are on the bench, bring them
   here" delivers though it names a receptacle. A receptacle the home does not list, or an
   unknown phrase after "on the", is matched to the home's receptacles by meaning. No target:
   deliver to the person.
5. Object: a named object the home lists is the goal; a catalogue thing it does not list is
   matched to a listed name by meaning ("a chocolate bar" -> ``candy_bar``) or refused; so is
   the request's own object phrase ("grab me the torch" -> ``flashlight``). A query that names
   none is an implicit request (a need, an attribute, a purpose): every catalogue object scores
   the best need that lists it (a need scores the mean cosine of its two nearest wordings in E)
   plus ``use_weight`` x the cosine to the best of its functional and attribute descriptions
   (``object_uses``) plus ``description_weight`` x the cosine to its tag description; each
   listed name takes the best score of the catalogue things it anchors to, weighted by how much
   it is each (``grounding``), plus ``direct_weight`` x the cosine to the name itself. The best
   listed name is taken, unless it fits clearly worse than the best catalogue object (the
   request's things are not here: refused).
6. Build the plan and validate it against O and R. Anything that fails raises ``PlanRefusal``
   with the reason: the planner never makes a plan up.

Deterministic: the same query, home and examples give the same plan.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vilabot_warp.planner.analysis import (
    _INDEFINITE,
    _REQUEST_WORDS,
    QueryAnalysis,
    _target_phrase,
    analyse,
    as_context,
    asked_for,
    purpose_objects,
)
from vilabot_warp.planner.attributes import (
    FAMILY,
    asked_attributes,
    catalogue_has,
    ingredient_colour,
    kind_attribute,
    names_attribute,
    usual_colour,
)
from vilabot_warp.planner.categories import (
    KIND_TASTES,
    PLAIN_KINDS,
    acted_kinds,
    holds_food,
    kind_chain,
    nearest_category,
)
from vilabot_warp.planner.grounding import (
    CatalogueSurfaces,
    HomeIndex,
    best_match,
    build_home_index,
    exact_thing,
    thing_hubness,
)
from vilabot_warp.planner.language import check_request
from vilabot_warp.planner.lexicon import object_surfaces, receptacle_surfaces
from vilabot_warp.planner.object_uses import OBJECT_COLOURS, use_phrases
from vilabot_warp.planner.plan import DELIVER, RELOCATE, Plan, PlanRefusal, validate_plan
from vilabot_warp.planner.vocabulary import home_vocabulary, name_words, singular_words
from vilabot_warp.scene.catalog import OBJECTS, RECEPTACLES
from vilabot_warp.text.embedding import EMBEDDING_DIM, embed_cached, embed_texts, torch_threads

#: Homes whose name index a planner keeps (the embeddings of their names are kept apart).
_HOMES_KEPT = 256


@dataclass(frozen=True)
class OfflineConfig:
    """Retrieval and grounding settings.

    Attributes:
        num_neighbours: examples retrieved for each vote (receptacle role, need).
        sharpness: vote weight exp(sharpness * (similarity - best similarity)).
        task_similarity: below this cosine to every example (and every need phrase) a query is
            not taken as a task.
        unknown_margin: a query that names no known object, but reads like an explicit request
            ("bring me a giraffe") by this much more than like any implicit need, asks for
            something the home does not have.
        absent_margin: an implicit need whose best object present fits this much worse than the
            best need overall is refused (the need's things are not in this home).
        receptacle_similarity: least cosine for an unknown place phrase ("the settee") to
            match a receptacle of the home.
        absent_target_vote: least target vote for a mentioned receptacle the home lacks to be
            refused as the target (below it, the mention is taken as a location).
        num_threads: CPU threads for embedding a query (None: leave torch's setting).
        description_weight: weight of the query's cosine to an object's tag description
            ("cookie: food, sweet, snack") beside the need wordings of E.
        use_weight: weight of the query's cosine to the best of an object's functional
            descriptions (``object_uses``).
        need_similarity, need_chat_margin: a query with no intent words (no object, receptacle
            or request word) is a task only if some part of it fits a need wording by at least
            ``need_similarity`` and by ``need_chat_margin`` more than any non-task example.
        same_similarity: least cosine for a thing the request names (a catalogue thing the home
            does not list, or the request's object phrase) to be a listed object.
        head_anchor, anchor_similarity, num_anchors, anchor_penalty, direct_weight: how a listed
            name takes its score from the catalogue things it is like (``grounding``).
        open_absent_margin: ``absent_margin`` for a listed name that is no catalogue thing.
        known_attribute_weight: for a request by attribute ("something cold"), weight of what
            the catalogue knows of a thing's colours, tastes and temperatures (``attributes``).
        task_neighbours: the task check compares the mean cosine of the ``task_neighbours``
            nearest examples and need wordings with that of the nearest non-task examples (1:
            the single nearest, which favours the larger set).
        anchor_hub_weight: a name's nearest catalogue things are ranked by cosine less this
            times the thing's hubness (``grounding.thing_hubness``).
        gloss_anchor, gloss_direct, gloss_attribute_weight: what the dictionary says a listed
            name that is no catalogue thing is (``glosses``): its definition's vector, times
            ``gloss_anchor``, joins the name's to find its anchors; the request's cosine to the
            definition, times ``gloss_direct``, may stand for the name's own direct cosine; the
            attributes the definition states ("yellow oval fruit") count ``gloss_attribute_weight``.
        open_colour: a request for a colour no listed thing is known to have may be answered
            with a made thing of unknown colour (``glosses.made_thing``) rather than refused.
        tag_weight, tag_penalty: a listed name that is no catalogue thing but whose kind gives
            it catalogue tags (``categories``: "iced tea" is a beverage, so a drink) meets the
            needs those tags meet: it scores the best such need (times ``tag_weight``; 0: not
            used) plus ``use_weight`` x the request's cosine to the name or its definition, less
            ``tag_penalty``.
        kind_attribute_weight: weight of what a name's kind says of an asked taste or
            temperature (``attributes.kind_attribute``: a jelly bean is a candy, so sweet; a
            dish is served hot; a made thing has no taste), where its words and definition say
            nothing.
        ingredient_colour: a food named by what it is made of has that food's colour
            (``attributes.ingredient_colour``: "tomato soup" is red, as a tomato is).
        min_lift, lift_neighbours: a purpose ("something to punch holes in this paper") is
            answered by a name that is no catalogue thing only where the name fits it by
            ``min_lift`` more than it fits requests in general (the mean of its
            ``lift_neighbours`` best cosines to E's implicit requests; None: no such check); a
            name near everything ("bath towel", "tomato soup") is no answer to a purpose that
            nothing here serves, and the request is refused. ``need_min_lift``: the same for
            any other request that names no object (a need, an attribute), where a name known
            to have the asked attribute is exempt. Both were chosen on DEV as the most refusals
            of nothing-fits requests without losing a DEV exact plan (``validation --dev``).
        usual_colour_weight, usual_colour_against: a made thing whose kind usually has an
            asked colour (``categories.CATEGORY_COLOURS``: a wok is a pan, mostly black) is
            known to have it, times the weight; with ``usual_colour_against``, a kind's usual
            colour would also rule out the others (measured worse on DEV: a made thing comes in
            any colour).
        anchor_colour_weight, anchor_colour_likeness: where nothing else says, a name at least
            that much like a catalogue thing of a usual colour (``OBJECT_COLOURS``: a plush dog
            is like the teddy bear, brown) is taken to have it, times the weight.
        made_lacks: the attribute families a made thing has none of (unless its words,
            definition or kind give one): a stapler has no taste, and, where the request asks
            for the thing that has it ("something cold"), no temperature, nor has a solid food
            but by its kind (a lemon is not cold; a dish is hot); a cup, bowl or bottle may be
            as hot or cold as what it holds (``categories.HOLDER_KINDS``).
        kind_answers: a request naming a thing the home does not list ("a good book to get lost
            in") is answered by a listed name that is a kind of it by the dictionary (thriller
            novel: novel, book, ...), the nearest in meaning where several are, before it is
            refused (round 8, from the fresh DEV probes' set D: a hyponym is what its
            hypernym asks for).
        acted_kind: a kind of what a purpose acts on does not serve it ("to slice the loaf":
            not the muffins, bread as the loaf is; ``categories.acted_kinds``).
        kind_agreement: where every catalogue thing a request calls for is a thing to eat or
            drink, a listed made thing is no answer, and where none is, a listed food is none
            (``_kind_clash``, ``categories.eaten``; round 7, from the fresh DEV probes).
        purpose_min_standing, stated_need_margin: a purpose is answered by a name that is no
            catalogue thing only where its cosine to the request stands out from its cosines
            to E's implicit requests by at least ``purpose_min_standing`` of their standard
            deviations (whatever route scored it; None: no such check), unless its kind meets
            a need within ``stated_need_margin`` of the request's best ("something to quench
            my thirst": orange juice is a drink), where that need fits the request by at least
            ``stated_need_least`` (round 7: a request's best need fits it by 0.27-0.5 where it
            states none, on the fresh DEV probes' purposes).
        These were chosen on DEV (``validation --dev``) and checked on train validation.
        fit_likeness_penalty: a name answers for the catalogue thing it is like (its anchor) by
            that thing's score less this times (1 - likeness) in the refusal's fit as well as in
            the choice (round 9: yarn, barely like a blanket, does not stand for it where "a
            splitting headache" calls for medicine); 0.25 is the middle of the values (0.15-0.35)
            that lost no DEV figure (0.4 lost a DEV exact plan).
        stated_eating: a request that says its thing is to be eaten or drunk ("something warm
            to drink", ``_EATING_VERBS``) is answered by no made thing that holds no food, even
            one known to have the asked attribute (round 9, from fresh set F's miss: dominoes,
            WordNet's hooded cloak, are warm).
        absent_target_needs_request: a receptacle the home lacks is refused as the target only
            where the request asks for something (a request word, or a thing it names): in a
            statement of a need ("my back aches from sitting at the desk") it says where the
            person is (round 11, from fresh set H).
        next_credible, credible_standing: where the best-scored name fails the checks that make
            a name a credible answer (``min_lift``, ``purpose_min_standing``, the absent
            margins), the best-scored name that passes them and whose cosine to the request
            stands out by at least ``credible_standing`` standard deviations answers before the
            request is refused (round 9: "something to fix this puncture": the chalk fails,
            the bicycle pump stands out). Without the standing it lost nothing-fits refusals
            on DEV (6 of them) for 3 exact plans; 1.75 is the middle of the values (1.6-1.9)
            that lost no DEV figure (1.5 lost one refusal).
        The gloss settings and open_colour were chosen on DEV (``validation --dev``: the
            plain split, its held-out implicit records and the DEV probes), never on a test split.
        task_neighbours and need_chat_margin (0.05 -> 0.075 with it) were chosen on train
        validation (``validation``: best implicit, then non-tasks refused); the other two on
        DEV (held-out implicit records, the nothing-fits variants and attribute requests
        made from the DEV vocabulary), never on a test split.
        The anchor and open-vocabulary settings were chosen on the DEV open-vocabulary split
        (``planner.validation --open-grid``), never on its test split.
        The weights and the margin were chosen on held-out validation from the train split
        (``planner.validation``: leave-one-wording-and-template-out; ``--grid``).
    """

    num_neighbours: int = 8
    sharpness: float = 20.0
    task_similarity: float = 0.35
    unknown_margin: float = 0.1
    absent_margin: float = 0.2
    receptacle_similarity: float = 0.6
    description_weight: float = 0.0
    absent_target_vote: float = 0.8
    use_weight: float = 0.5
    need_similarity: float = 0.35
    need_chat_margin: float = 0.075
    same_similarity: float = 0.7
    head_anchor: float = 0.9
    anchor_similarity: float = 0.3
    num_anchors: int = 3
    anchor_penalty: float = 0.5
    direct_weight: float = 2.0
    open_absent_margin: float = 0.3
    known_attribute_weight: float = 0.3
    task_neighbours: int = 8
    anchor_hub_weight: float = 0.5
    gloss_anchor: float = 0.5
    gloss_direct: float = 0.8
    gloss_attribute_weight: float = 1.0
    kind_anchor: float = 0.7
    least_fit: float = 0.0
    open_colour: bool = True
    tag_weight: float = 1.0
    kind_attribute_weight: float = 1.0
    ingredient_colour: bool = True
    tag_penalty: float = 0.0
    min_lift: float | None = -0.03
    lift_neighbours: int = 50
    need_min_lift: float | None = -0.07
    usual_colour_weight: float = 1.0
    anchor_colour_weight: float = 0.5
    anchor_colour_likeness: float = 0.7
    acted_kind: bool = True
    kind_answers: bool = True
    purpose_min_standing: float | None = 1.5
    stated_need_margin: float = 0.05
    stated_need_least: float = 0.5
    made_lacks: tuple[str, ...] = ("taste", "temperature")
    kind_agreement: bool = True
    usual_colour_against: bool = False
    next_credible: bool = True
    fit_likeness_penalty: float = 0.25
    stated_eating: bool = True
    credible_standing: float = 1.75
    absent_target_needs_request: bool = True
    num_threads: int | None = 1



def learn_receptacle_aliases(examples: list[dict]) -> dict[str, str]:
    """Phrase -> receptacle name, from the examples' annotated receptacle phrases."""
    aliases: dict[str, str] = {}
    for ex in examples:
        for phrase_key, name_key in (("receptacle_phrase", "receptacle"), ("source_phrase", "source_receptacle")):
            phrase, name = ex.get(phrase_key), ex.get(name_key)
            if phrase and name and phrase != name.replace("_", " "):
                aliases.setdefault(phrase, name)
    return aliases



class OfflinePlanner:
    """Plans from examples E (records of the train split) without any language model."""

    def __init__(self, examples: list[dict], config: OfflineConfig = OfflineConfig(),
                 non_tasks: list[dict] | tuple[str, ...] | None = None):
        """``examples``: train records; ``non_tasks``: things people say that are not tasks
        (records with a "query" or plain strings), the negatives of the task check; None: the
        train ones of the repository's dataset, where it has them."""
        if not examples:
            raise ValueError("the offline planner needs at least one example")
        self.config = config
        self.examples = list(examples)
        if non_tasks is None:
            from vilabot_warp.planner.dataset_builder import load_non_tasks

            non_tasks = load_non_tasks("train")
        self.non_tasks = [n["query"] if isinstance(n, dict) else str(n) for n in non_tasks]
        self.object_table = object_surfaces()
        self.receptacle_table = receptacle_surfaces(learn_receptacle_aliases(self.examples))
        analyses = [self.analyse(ex["query"]) for ex in self.examples]
        # Receptacle-mention windows labelled "target" or not, for the role vote.
        windows, is_target, self.window_example = [], [], []
        for j, (ex, a) in enumerate(zip(self.examples, analyses)):
            for m in a.places:
                windows.append(a.window(m))
                is_target.append(ex["variant"] == RELOCATE and m.name == ex["receptacle"])
                self.window_example.append(j)
        self.window_example = np.array(self.window_example, dtype=int)
        # Implicit needs: each distinct wording once, with the objects fitting its need.
        phrases: dict[str, tuple[str, tuple[str, ...]]] = {}
        for ex in self.examples:
            if ex["type"] == "implicit" and ex.get("need_phrase"):
                phrases.setdefault(ex["need_phrase"], (ex["need"], tuple(ex["objects"])))
        self.need_phrases = sorted(phrases)
        self.need_of = [phrases[p][0] for p in self.need_phrases]
        self.fitting_of = {phrases[p][0]: phrases[p][1] for p in self.need_phrases}
        self.receptacle_names = tuple(r.name for r in RECEPTACLES)
        self.object_names = tuple(o.name for o in OBJECTS)
        descriptions = [f"{o.name.replace('_', ' ')}: {', '.join(t.replace('_', ' ') for t in o.tags)}"
                        for o in OBJECTS]
        uses = use_phrases()
        # (num_objects, num_use_phrases) one-hot: which object each use phrase describes.
        self.use_owner = np.array([[name == o for name, _ in uses] for o in self.object_names])
        texts = ([a.text for a in analyses] + windows + self.need_phrases
                 + [n.replace("_", " ") for n in self.receptacle_names] + descriptions + [u for _, u in uses])
        vectors = embed_cached(texts)
        self.use_vectors = vectors[len(vectors) - len(uses):]
        vectors = vectors[:len(vectors) - len(uses)]
        self.non_task_vectors = embed_cached([self.analyse(q).text for q in self.non_tasks]) if self.non_tasks \
            else np.zeros((0, EMBEDDING_DIM), np.float32)
        n, w, p = len(analyses), len(windows), len(self.need_phrases)
        self.example_vectors = vectors[:n]
        self.window_vectors = vectors[n:n + w]
        self.window_is_target = np.array(is_target, dtype=bool)
        self.need_vectors = vectors[n + w:n + w + p]
        self.receptacle_vectors = vectors[n + w + p:n + w + p + len(self.receptacle_names)]
        self.description_vectors = vectors[n + w + p + len(self.receptacle_names):]
        self.example_implicit = np.array([ex["type"] == "implicit" for ex in self.examples])
        with torch_threads(config.num_threads):
            embed_texts(["load the model now, not in the first plan"])
        self.example_relocate = np.array([ex["variant"] == RELOCATE for ex in self.examples])
        self.example_has_place = np.array([bool(a.places) for a in analyses])
        self._all_kept: _Kept | None = None
        self.catalogue_objects = _catalogue(self.object_names, self.object_table, uses)
        self.catalogue_receptacles = _catalogue(self.receptacle_names, self.receptacle_table)
        self.thing_hubness = thing_hubness(self.catalogue_objects)
        # Catalogue things to eat or drink (a cup or mug holds a drink, and is none).
        # Each catalogue object's surface words ("chocolate bar" -> chocolate).
        self.object_words = {o: [k for k, name in self.object_table.items() if name == o] for o in self.object_names}
        self.catalogue_holds_drink = np.array([{"drink", "vessel"} <= set(o.tags) for o in OBJECTS])
        self.catalogue_edible = np.array([bool({"food", "drink"} & set(o.tags)) and "vessel" not in o.tags
                                          for o in OBJECTS])
        self._name_vectors: dict[str, np.ndarray] = {}
        self._homes: dict[tuple, HomeIndex] = {}

    def embed(self, texts: list[str]) -> np.ndarray:
        """The query-time embedding (validation swaps in a memo so a grid over settings embeds
        each text once)."""
        return embed_texts(texts)

    def analyse(self, query: str, home: HomeIndex | None = None) -> QueryAnalysis:
        """What the lexicon finds in ``query``: the catalogue's words, or a home's."""
        if home is None:
            return analyse(query, self.object_table, self.receptacle_table)
        return analyse(query, home.object_table, home.receptacle_table)

    def home(self, objects, receptacles) -> HomeIndex:
        """The name index of a home (kept for the next plan in it)."""
        vocabulary = home_vocabulary(objects, receptacles)
        key = (vocabulary.objects, vocabulary.receptacles)
        if key not in self._homes:
            if len(self._homes) >= _HOMES_KEPT:
                self._homes.pop(next(iter(self._homes)))
            self._homes[key] = build_home_index(
                vocabulary.objects, vocabulary.receptacles, self.catalogue_objects, self.catalogue_receptacles,
                self._vectors_for, self.config.head_anchor, self.config.anchor_similarity,
                self.config.num_anchors, self.thing_hubness, self.config.anchor_hub_weight,
                self.config.gloss_anchor, self.config.kind_anchor)
        return self._homes[key]

    def _vectors_for(self, texts: list[str]) -> np.ndarray:
        """Embeddings of name texts, each embedded once per planner."""
        missing = [t for t in dict.fromkeys(texts) if t not in self._name_vectors]
        if missing:
            self._name_vectors.update(zip(missing, embed_texts(missing)))
        return np.stack([self._name_vectors[t] for t in texts]) if texts else np.zeros((0, EMBEDDING_DIM))

    # -- retrieval -------------------------------------------------------------------------
    def neighbours(self, vector: np.ndarray, k: int) -> list[tuple[int, float]]:
        """The ``k`` nearest examples (index into ``examples``, cosine), best first, ties by index."""
        sims = self.example_vectors @ vector
        order = np.lexsort((np.arange(len(sims)), -sims))[:k]
        return [(int(j), float(sims[j])) for j in order]

    def retrieve(self, query: str, k: int = 8) -> list[dict]:
        """The ``k`` examples nearest to ``query`` (the LLM prompt's examples too)."""
        with torch_threads(self.config.num_threads):
            vector = embed_texts([self.analyse(query).text])[0]
        return [self.examples[i] for i, _ in self.neighbours(vector, k)]

    def _vote(self, sims: np.ndarray, labels: np.ndarray) -> float:
        """Weighted share of ``labels`` among the nearest ``num_neighbours`` by ``sims``."""
        order = np.lexsort((np.arange(len(sims)), -sims))[: self.config.num_neighbours]
        w = np.exp(self.config.sharpness * (sims[order] - sims[order[0]]))
        return float(w @ labels[order]) / float(w.sum())

    # -- planning ----------------------------------------------------------------------------
    def plan(self, query: str, objects, receptacles) -> Plan:
        """A validated plan for ``query`` in the home with ``objects`` O and ``receptacles`` R,
        or ``PlanRefusal`` saying why there is none."""
        with torch_threads(self.config.num_threads):
            return self._plan(query, objects, receptacles, self._keep(frozenset()))

    def plan_held_out(self, query: str, objects, receptacles, hidden) -> Plan:
        """``plan`` as if E lacked every example whose need wording, template or query is in
        ``hidden`` (and the need wordings and non-task examples in it): validation on the train
        split itself (``planner.validation``), without re-embedding E for each fold."""
        with torch_threads(self.config.num_threads):
            return self._plan(query, objects, receptacles, self._keep(frozenset(hidden)))

    def _keep(self, hidden: frozenset) -> _Kept:
        if not hidden:
            if self._all_kept is None:
                self._all_kept = _Kept(np.ones(len(self.examples), bool), np.ones(len(self.need_phrases), bool),
                                       np.ones(len(self.window_example), bool), np.ones(len(self.non_tasks), bool))
            return self._all_kept
        examples = np.array([not ({ex.get("need_phrase"), ex.get("template"), ex["query"]} & hidden)
                             for ex in self.examples], bool)
        return _Kept(examples, np.array([p not in hidden for p in self.need_phrases], bool),
                     examples[self.window_example] if len(self.window_example) else np.zeros(0, bool),
                     np.array([q not in hidden for q in self.non_tasks], bool))

    def _plan(self, query: str, objects, receptacles, kept: _Kept) -> Plan:
        check_request(query)
        home = self.home(objects, receptacles)
        a = self.analyse(query, home)
        while a.goals and not asked_for(a, a.goals[0]) and self._resolved_object(a, a.goals[0], home) is None:
            # Round 9: a named thing this home lacks that the request does not ask for ("a cup
            # of tea", "my glasses are all smudged", "to bake some bread") is what it is about,
            # not what it wants: the request is planned as an implicit one, not refused.
            a = as_context(a, a.goals[0])
        clauses = a.clauses() if not a.goals else []
        phrase = [a.object_phrase] if a.object_phrase and not a.goals else []
        texts = [a.text] + [a.window(m) for m in a.places] + clauses + phrase
        # Each distinct text once (a window is often the whole request): one batch, fewer rows.
        distinct = list(dict.fromkeys(texts))
        vectors = self.embed(distinct)[[distinct.index(t) for t in texts]]
        query_vector = vectors[0]
        window_vectors = vectors[1:1 + len(a.places)]
        # The whole query and each clause of it ("Robot, | I'm parched"), for the need vote.
        clause_vectors = np.concatenate([vectors[:1], vectors[1 + len(a.places):len(vectors) - len(phrase)]])
        phrase_vector = vectors[-1] if phrase else None

        example_sims = np.where(kept.examples, self.example_vectors @ query_vector, -2.0)
        need_sims = np.where(kept.needs, (self.need_vectors @ clause_vectors.T).max(axis=1), -2.0) \
            if clauses else np.full(len(self.need_phrases), -2.0)
        self._check_task(query, a, clause_vectors, kept)
        obj = self._ground_object(query, a, example_sims, need_sims, clause_vectors, phrase_vector, home, kept)
        placed = self.example_has_place & kept.examples
        query_vote = self._vote(np.where(placed, example_sims, -2.0), self.example_relocate) if placed.any() else 0.0
        target = self._ground_target(query, a, window_vectors, query_vote, home, kept)
        plan = Plan(RELOCATE, obj, target) if target else Plan(DELIVER, obj)
        return validate_plan(plan, home.objects, home.receptacles)

    def _check_task(self, query, a, clause_vectors, kept) -> None:
        """Refuse what is not a task: a query that only asks questions; one no part of which
        (the whole, or a clause: "Robot, | I'm parched") is nearer the examples and need
        wordings than the non-task examples; and one with no intent at all (names no object or
        receptacle, uses no request word, and fits no need wording clearly better than it fits
        the non-task examples: "Nice to meet you", "See you later")."""
        # Similarities of every example, need wording and non-task to each clause; the hidden
        # ones (held-out validation) at -2, below any cosine (no copies of the vectors: fast).
        need_sims = np.where(kept.needs[:, None], self.need_vectors @ clause_vectors.T, -2.0)
        task_sims = np.concatenate([np.where(kept.examples[:, None], self.example_vectors @ clause_vectors.T, -2.0),
                                    need_sims])
        chat_sims = np.where(kept.non_tasks[:, None], self.non_task_vectors @ clause_vectors.T, -2.0)
        k = self.config.task_neighbours
        task_like = _top_mean(task_sims, k)
        chat_like = _top_mean(chat_sims, k)
        # "Get me something yellow": a request for a thing by what it is like is a task, however
        # little its words resemble the examples.
        # So is one for a thing by what it is for ("I need something to check the tyre
        # pressure"), and the bare "Something red, please", a request whose verb is understood.
        if (_asks_by_attribute(a) or a.purpose) and _requests(a.tokens) or _bare_attribute_request(a):
            if a.is_question():
                raise PlanRefusal("not_a_task", f"{query.strip()!r} does not read as a request to fetch or move "
                                  "an object")
            return
        refused = a.is_question() or not np.any((task_like >= self.config.task_similarity) & (task_like >= chat_like))
        if not refused and not (a.goals or a.contexts or a.places or a.sources or a.acted_on or _requests(a.tokens)):
            need_like = _top_mean(need_sims, k)
            refused = not np.any((need_like >= self.config.need_similarity)
                                 & (need_like >= chat_like + self.config.need_chat_margin))
        if refused:
            raise PlanRefusal("not_a_task", f"{query.strip()!r} does not read as a request to fetch or move "
                              "an object")

    def _ground_object(self, query, a, example_sims, need_sims, clause_vectors, phrase_vector, home, kept) -> str:
        objects = home.objects
        if a.goals:
            return self._named_object(a, a.goals[0], home)
        # The request's own words for the thing ("grab me the torch"), when they mean a listed name.
        if phrase_vector is not None:
            name = best_match(phrase_vector, objects, home.object_vectors, self.config.same_similarity)
            if name is not None:
                return name
        best_explicit = float(example_sims[~self.example_implicit].max(initial=-1.0))
        best_implicit = max(float(example_sims[self.example_implicit].max(initial=-1.0)),
                            float(need_sims.max(initial=-1.0)))
        # "Something ..." never names a thing, so it is no request for an unknown one.
        indefinite = bool(_INDEFINITE & set(a.tokens)) or _asks_by_attribute(a)
        if (best_explicit > best_implicit + self.config.unknown_margin and not indefinite) or not kept.needs.any():
            raise PlanRefusal("absent", f"{query.strip()!r} asks for something that is not among this home's "
                              f"objects ({_listing(objects)})")
        catalogue = self.object_scores(need_sims, clause_vectors, kept.needs)
        if _asks_by_attribute(a):
            # "Something cold" is a cold thing, not the remedy for being cold: what the catalogue
            # knows of its things' colours, tastes and temperatures counts beside the needs.
            asked = asked_attributes(a.tokens)
            catalogue = catalogue + self.config.known_attribute_weight * np.array(
                [np.mean([catalogue_has(v, o) for v in asked]) for o in OBJECTS])
        tagged = self.tag_scores(need_sims, kept.needs, home)
        scores, fits, lift, standing = self.home_scores(catalogue, clause_vectors, home, tagged,
                                        self.example_vectors[self.example_implicit & kept.examples])
        says = np.zeros(len(objects))
        asked_colour = False
        if _asks_by_attribute(a):
            asked_colour = self.config.open_colour and all(FAMILY[v] == "colour" for v in asked_attributes(a.tokens))
            # A name that says its attribute ("black umbrella", "Iced Tea") is known to have it,
            # or, naming another value of the same family, not to.
            lacks = self.config.made_lacks if _attribute_after_head(a) else ("taste",)
            says = np.array([self._says_attribute(n, asked_attributes(a.tokens), g, t, m, lacks) for n, g, t, m in
                             zip(objects, home.object_glosses, home.object_tags, home.object_made)])
            if asked_colour and self.config.anchor_colour_weight:
                # A name much like a catalogue thing of a usual colour ("plush dog": a teddy bear,
                # brown) likely has it, where nothing else says.
                says = np.where(says == 0, self.config.anchor_colour_weight * self._anchor_colour(
                    home, asked_attributes(a.tokens)), says)
            scores = scores + says
            # A thing known not to have it does not fit ("something blue": not a lemon).
            fits = np.where(says > 0, np.maximum(fits, catalogue.max()), np.where(says < 0, -np.inf, fits))
        # What the purpose acts on ("something to cut the bread") is not what serves it: nor is a
        # listed thing whose head word the purpose names ("to open this tin of beans" is no
        # call for the jelly beans; "to cut the bread" still is for the bread knife).
        acted = purpose_objects(a.tokens, a.clause_of)
        held = [objects.index(m.name) for m in a.contexts if m.name in objects]
        held += [j for j, n in enumerate(objects) if {name_words(n).split()[-1], singular_words(n).split()[-1]} & acted]
        if self.config.acted_kind:
            # Nor is a kind of it ("to slice the loaf": the muffins are bread as the loaf is; "to
            # cut the cake": the cupcakes): ``categories.acted_kinds``.
            kinds = acted_kinds(acted)
            held += [j for j, n in enumerate(objects) if kinds & set(kind_chain(n))]
        if len(set(held)) < len(objects):
            scores[held] = -np.inf
        colour_asked = _asks_by_attribute(a) and any(FAMILY[v] == "colour" for v in asked_attributes(a.tokens))
        if self.config.stated_eating and _states_eating(a.tokens):
            # Round 9: "something warm to drink", "something salty to snack on" say the kind
            # outright: a made thing that holds no food is no answer, whatever its attribute (a
            # domino, WordNet's hooded cloak, is warm, and no drink).
            from vilabot_warp.planner.categories import eaten

            made = np.array([not exact and eaten(n) is False for n, exact in zip(objects, home.object_exact)])
            if not made.all():
                scores = np.where(made, -np.inf, scores)
            else:
                raise PlanRefusal("absent", f"nothing in this home is to eat or drink, as {query.strip()!r} asks "
                                  f"(objects here: {_listing(objects)})")
        if self.config.kind_agreement and not colour_asked:
            # What the request calls for is a thing to eat or drink, or not one (``eaten``); not
            # so for a colour, which things of every kind have (a red apple, a red dustpan).
            scores = np.where(self._kind_clash(catalogue, home, says, acted), -np.inf, scores)
            if not np.isfinite(scores).any():
                wanted = [n for n, sc in zip(self.object_names, catalogue) if sc >= catalogue.max() - self.config.absent_margin]
                raise PlanRefusal("absent", f"nothing in this home fits {query.strip()!r} (it calls for "
                                  f"{' or '.join(n.replace('_', ' ') for n in wanted)})")
        if asked_colour and not (says > 0).any():
            # A request for a colour that no listed thing is known to have presupposes one is
            # here: a made thing of unknown colour may be it (a dustpan comes in any colour, a
            # lemon is yellow), so the best such thing is taken rather than refusing.
            open_colour = np.array([s == 0 and m for s, m in zip(says, home.object_made)])
            if open_colour.any() and np.isfinite(scores[open_colour]).any():
                scores = np.where(open_colour, scores, -np.inf)
                fits = np.where(open_colour, np.maximum(fits, catalogue.max()), fits)
        least_lift = self.config.min_lift if a.purpose else self.config.need_min_lift
        # A name answering by its own words must fit this request more than most (not so for a
        # name known to have the asked attribute: it is the answer whatever its words).
        lifted = home.object_exact | (says > 0) | (lift >= least_lift if least_lift is not None else True)
        least_standing = self.config.purpose_min_standing if a.purpose else None
        # A purpose is served by a thing made for it, whose words or definition say so: by
        # whatever route a name that is no catalogue thing scored, its own words must stand out;
        # but a name whose kind meets the need the request states best ("something to quench my
        # thirst": orange juice is a drink) is known to serve it, however its words stand.
        stated = max(self.need_scores(need_sims, kept.needs).values(), default=-np.inf)
        # ... where the request does state a need: every request fits some need a little
        # ("something to put these flowers in" fits "I am cold" at 0.36), and a pullover is no
        # vase for that (``stated_need_least``).
        meets = np.isfinite(tagged) & (tagged >= self.config.tag_weight * stated - self.config.stated_need_margin) \
            & (stated >= self.config.stated_need_least)
        standing_out = home.object_exact | (says > 0) | meets | (
            standing >= least_standing if least_standing is not None else True)
        j = int(np.argmax(scores))
        if self.config.next_credible:
            # Round 9: the checks below say whether a name is a credible answer at all; where
            # the best-scored one is not, the best that is, and that clearly stands out for
            # this request (``credible_standing``), answers before the request is refused.
            margins = np.where(home.object_exact, self.config.absent_margin, self.config.open_absent_margin)
            credible = np.isfinite(scores) & lifted & standing_out & (
                fits >= np.maximum(catalogue.max() - margins, self.config.least_fit))
            if not credible[j]:
                credible &= standing >= self.config.credible_standing
            if not credible[j] and credible.any():
                j = int(np.argmax(np.where(credible, scores, -np.inf)))
        if not lifted[j]:
            asks = "is for what" if a.purpose else "clearly fits what"
            raise PlanRefusal("absent", f"nothing in this home {asks} {query.strip()!r} asks; "
                              f"{objects[j].replace('_', ' ')} fits it no better than it fits most requests "
                              f"(objects here: {_listing(objects)})")
        if not standing_out[j]:
            raise PlanRefusal("absent", f"nothing in this home is for what {query.strip()!r} asks; "
                              f"{objects[j].replace('_', ' ')} is no more for it than for most requests "
                              f"(objects here: {_listing(objects)})")
        margin = self.config.absent_margin if home.object_exact[j] else self.config.open_absent_margin
        # What a name is like (its colour, its taste) is the request's whole point: the needs the
        # catalogue knows say little of whether it fits.
        if fits[j] < max(catalogue.max() - margin, self.config.least_fit):
            wanted = [n for n, sc in zip(self.object_names, catalogue) if sc >= catalogue.max() - self.config.absent_margin]
            raise PlanRefusal("absent", f"nothing in this home fits {query.strip()!r} (it calls for "
                              f"{' or '.join(n.replace('_', ' ') for n in wanted)})")
        return objects[j]

    def _kind_clash(self, catalogue: np.ndarray, home: HomeIndex, says: np.ndarray,
                    acted: set[str] = frozenset()) -> np.ndarray:
        """(num_listed_objects,) True where a listed name is of the other kind than every
        catalogue thing the request calls for (those within ``absent_margin`` of the best):
        where they are all things to eat or drink ("I'm famished", "I'm thirsty"), a made thing
        that holds no food is no answer (an envelope, dice); where none is ("I'm going to
        listen to a podcast", "something to tighten this screw"), a food is none (jam, a
        tangerine), however near its words come to the request's. A catalogue name (its own
        needs decide), a name known to have an asked attribute, and one the dictionary does
        not know are never ruled out. What a purpose acts on (``acted``, its words: "to toast
        the bread") is not what it calls for, though the catalogue's bread scores high: the
        toaster serves it."""
        wanted = catalogue >= catalogue.max() - self.config.absent_margin
        if acted:
            named = np.array([any(set(key) <= acted for key in self.object_words[o]) for o in self.object_names])
            wanted &= ~named
        # Round 9: a catalogue cup or mug stands for the drink it holds as much as for itself
        # (the need "a hot drink" lists the mug): it says neither kind, and the others decide
        # ("I'd like a cup of tea" calls for the mug, and the teabags answer it).
        wanted &= ~self.catalogue_holds_drink
        from vilabot_warp.planner.categories import eaten

        if not wanted.any() or any(eaten(w) for w in acted):
            # Nor does a purpose that acts on a food or drink ("to stir my coffee": a spoon;
            # "to sweeten my tea": sugar): the catalogue's drinks it calls for are what it is
            # about, and a thing of either kind may serve it.
            return np.zeros(len(home.objects), bool)
        edible = self.catalogue_edible[wanted]
        if edible.all():
            kind = True
        elif not edible.any():
            kind = False
        else:
            return np.zeros(len(home.objects), bool)
        return np.array([not exact and said <= 0 and eaten(n) is not None and eaten(n) != kind
                         for n, exact, said in zip(home.objects, home.object_exact, says)])

    def _anchor_colour(self, home: HomeIndex, asked: tuple[str, ...]) -> np.ndarray:
        """(num_listed_objects,) 1 where a listed name's nearest catalogue thing, at likeness at
        least ``anchor_colour_likeness``, usually has an asked colour (``OBJECT_COLOURS``), else 0."""
        out = np.zeros(len(home.objects))
        for j in range(len(home.objects)):
            k = int(np.argmax(home.object_anchor[j]))
            if home.object_anchor[j, k] >= self.config.anchor_colour_likeness and not home.object_exact[j]:
                colours = OBJECT_COLOURS.get(self.object_names[k], ())
                out[j] = float(any(("grey" if v == "gray" else v) in colours for v in asked))
        return out

    def _says_attribute(self, name: str, asked: tuple[str, ...], gloss: str, tags: frozenset = frozenset(),
                        made: bool = False, lacks: tuple[str, ...] = ("taste",)) -> float:
        """+1 / -1 / 0: ``name`` is known to have an asked attribute, known not to, or not known
        (``attributes.names_attribute``: its words, else its dictionary gloss, else the tags
        of its kind, ``attributes.kind_attribute``, where a made thing has none of the families
        ``lacks``); for a catalogue thing, what the catalogue knows (its usual colours, its
        taste tags) decides."""
        said = names_attribute(name, asked, gloss, self.config.gloss_attribute_weight)
        thing = exact_thing(name, self.catalogue_objects)
        if not said and thing is None and self.config.kind_attribute_weight:
            # Only for a name that is no catalogue thing: the catalogue knows its own things
            # (WordNet's first "cake" is a block, a made thing, and the catalogue's is sweet).
            # A cup or a bowl may be as hot as what it holds: only its taste is ruled out.
            lacks = tuple(f for f in lacks if f != "temperature" or not holds_food(name))
            category = nearest_category(name)
            said = self.config.kind_attribute_weight * kind_attribute(tags, made, asked, lacks,
                                                                    category in PLAIN_KINDS, KIND_TASTES.get(category))
        if not said and thing is None and self.config.ingredient_colour:
            said = ingredient_colour(name, asked)
        if not said and thing is None and self.config.usual_colour_weight:
            # A made thing's colour is rarely in its definition; its kind's usual one may be.
            said = self.config.usual_colour_weight * usual_colour(name, asked, self.config.usual_colour_against)
        if said or thing is None or not self.config.open_colour:
            return said
        spec = OBJECTS[self.object_names.index(thing)]
        known = [catalogue_has(v, spec) for v in asked]
        if any(known):
            return 1.0
        return -1.0 if all(FAMILY[v] == "colour" for v in asked) and thing in OBJECT_COLOURS else 0.0

    def home_scores(self, catalogue: np.ndarray, clause_vectors: np.ndarray, home: HomeIndex,
                    tagged: np.ndarray | None = None, background: np.ndarray | None = None):
        """(scores, fits), each (num_listed_objects,): how well each listed object answers an
        implicit request whose catalogue objects score ``catalogue``. A name scores its best
        anchor less ``anchor_penalty`` x (1 - likeness) (``scores``, to choose by) or that
        anchor's own score (``fits``, for the refusal: the thing it stands for fits, or not); a
        name that is no catalogue thing may score ``direct_weight`` x its cosine to the request,
        or, by the needs its kind meets (``tagged``, ``tag_scores``), that need's score plus
        ``use_weight`` x its cosine to the request less ``tag_penalty``; with ``background``
        (requests in general, (M, 384)) the direct cosine counts only where it clears the name's
        usual cosine (also returned: (scores, fits, lift); lift is +inf for a name not scored by
        its direct cosine, or without ``background``)."""
        anchored = home.object_anchor >= 0
        discounted = np.where(anchored, catalogue[None, :] - self.config.anchor_penalty * (1.0 - home.object_anchor),
                              -np.inf)
        best = np.argmax(discounted, axis=1)
        rows = np.arange(len(home.objects))
        scores = discounted[rows, best]
        # A name barely like its anchor does not stand for it (``fit_likeness_penalty``).
        fits = np.where(anchored[rows, best], catalogue[best] - self.config.fit_likeness_penalty
                        * (1.0 - home.object_anchor[rows, best]), -np.inf)
        direct = (home.object_vectors @ clause_vectors.T).max(axis=1)
        if self.config.gloss_direct:
            # What the dictionary says the thing is ("a device for cutting cans open").
            described = self.config.gloss_direct * (home.object_gloss_vectors @ clause_vectors.T).max(axis=1)
            direct = np.maximum(direct, described)
        if tagged is not None:
            # What its kind meets: "iced tea" is a beverage, and a drink meets thirst.
            by_kind = tagged + self.config.use_weight * direct - self.config.tag_penalty
            better = by_kind > scores
            scores, fits = np.where(better, by_kind, scores), np.where(better, tagged + self.config.use_weight * direct, fits)
        lift = np.full(len(home.objects), np.inf)
        if background is not None and len(background):
            # How well each name fits requests in general (its hubness): the lift is how much
            # more this request is its own than most are.
            general = home.object_vectors @ background.T
            if self.config.gloss_direct:
                general = np.maximum(general, self.config.gloss_direct * (home.object_gloss_vectors @ background.T))
            k = min(self.config.lift_neighbours, general.shape[1])
            lift = direct - np.partition(general, general.shape[1] - k, axis=1)[:, -k:].mean(axis=1)
        standing = np.full(len(home.objects), np.inf)
        if background is not None and len(background):
            # How unusual this request's cosine is for the name, in its own spread over requests
            # in general: a thing for this purpose stands out (the can opener for "open this
            # tin"), a name merely near most requests does not (``purpose_min_standing``).
            standing = (direct - general.mean(axis=1)) / np.maximum(general.std(axis=1), 1e-6)
        direct = self.config.direct_weight * direct
        use_direct = ~home.object_exact & (direct > scores)
        return (np.where(use_direct, direct, scores), np.where(use_direct, direct, fits),
                np.where(use_direct, lift, np.inf), standing)

    def _named_object(self, a: QueryAnalysis, mention, home: HomeIndex) -> str:
        """The listed object a goal mention names: itself, or the listed name nearest in meaning
        to the catalogue thing it names ("a chocolate bar" in a home with ``candy_bar``)."""
        name = self._resolved_object(a, mention, home)
        if name is None:
            raise PlanRefusal("absent", f"this home has no {mention.name.replace('_', ' ')} "
                              f"(objects here: {_listing(home.objects)})")
        return name

    def _resolved_object(self, a: QueryAnalysis, mention, home: HomeIndex) -> str | None:
        """``_named_object``, or None where the home has nothing it names."""
        if mention.name in home.objects:
            return mention.name
        text = " ".join(a.tokens[mention.start:mention.end])
        vector = self.catalogue_objects.vector_of(text)
        vector = self._vectors_for([text])[0] if vector is None else vector
        name = best_match(vector, home.objects, home.object_vectors, self.config.same_similarity)
        if name is None and self.config.kind_answers:
            named = name_words(mention.name)
            kinds = [j for j, n in enumerate(home.objects) if named in kind_chain(n)]
            if kinds:
                name = home.objects[max(kinds, key=lambda j: float(home.object_vectors[j] @ vector))]
        return name

    def need_scores(self, need_sims: np.ndarray, kept_needs: np.ndarray | None = None) -> dict[str, float]:
        """need -> how well the request says it: the mean of its two best-matching wordings."""
        kept_needs = np.ones(len(self.need_phrases), bool) if kept_needs is None else kept_needs
        need_score: dict[str, float] = {}
        for need in sorted(set(self.need_of)):
            rows = [i for i, n in enumerate(self.need_of) if n == need and kept_needs[i]]
            if rows:
                need_score[need] = float(np.sort(need_sims[rows])[::-1][:2].mean())
        return need_score

    def tag_scores(self, need_sims: np.ndarray, kept_needs: np.ndarray, home: HomeIndex) -> np.ndarray:
        """(num_listed_objects,) the best need each listed name meets by the tags of its kind
        (``categories``), times ``tag_weight``; -inf for a name whose kind meets none."""
        from vilabot_warp.planner.categories import fits_need
        from vilabot_warp.planner.query_needs import NEEDS

        out = np.full(len(home.objects), -np.inf)
        if not self.config.tag_weight or not any(home.object_tags):
            return out
        need_score = self.need_scores(need_sims, kept_needs)
        for j, tags in enumerate(home.object_tags):
            met = [need_score[n.name] for n in NEEDS if n.name in need_score and fits_need(tags, n.all_of, n.none_of)]
            if met:
                out[j] = self.config.tag_weight * max(met)
        return out

    def object_scores(self, need_sims: np.ndarray, query_vectors: np.ndarray,
                      kept_needs: np.ndarray | None = None) -> np.ndarray:
        """(num_objects,) how well each catalogue object fits an implicit request: the best need
        that lists it (a need scores the mean of its two best-matching wordings), plus
        ``description_weight`` x the cosine of the query to the object's tag description, plus
        ``use_weight`` x its cosine to the best of the object's functional descriptions
        (``object_uses``: what the object is used for)."""
        need_score = self.need_scores(need_sims, kept_needs)
        fit = np.zeros(len(self.object_names))
        for need, score in need_score.items():
            for o in self.fitting_of[need]:
                k = self.object_names.index(o)
                fit[k] = max(fit[k], score)
        described = (self.description_vectors @ query_vectors.T).max(axis=1)
        use_sims = (self.use_vectors @ query_vectors.T).max(axis=1)  # (num_use_phrases,)
        used_for = np.where(self.use_owner, use_sims[None, :], -1.0).max(axis=1)
        return fit + self.config.description_weight * described + self.config.use_weight * used_for

    def _ground_target(self, query, a, window_vectors, query_vote, home, kept) -> str | None:
        """The target receptacle, or None when the object goes to the person. A place mention is
        the target when the examples vote so, half on the words around it and half on the whole
        query (among examples that name a place). A receptacle word naming a time ("before
        bed") is no place mention (``analyse``)."""
        receptacles = home.receptacles
        window_vectors_e = self.window_vectors[kept.windows]
        window_is_target = self.window_is_target[kept.windows]
        votes = [0.5 * (self._vote(window_vectors_e @ v, window_is_target) + query_vote)
                 for v in window_vectors]
        resolved = [self._named_receptacle(a, m, home) for m in a.places]
        # A receptacle this home lacks is refused as the target only on clear evidence; on weak
        # evidence it is taken as where the person is or means.
        # Round 11: a receptacle this home lacks is the target only of a request (a request
        # word, or a thing it names): "my back hurts from sitting at the desk all day" or "the
        # light shines into the bedroom" say where the person is, and ask for nothing to be put
        # there.
        requested = bool(a.goals or _requests(a.tokens)) or not self.config.absent_target_needs_request
        targets = [(m, name) for m, name, vote in zip(a.places, resolved, votes)
                   if vote >= 0.5 and (name is not None or (requested and vote >= self.config.absent_target_vote))]
        if targets:
            mention, name = targets[-1]
            if name is None:
                raise PlanRefusal("no_target", f"this home has no {mention.name.replace('_', ' ')} to put it on "
                                  f"(receptacles here: {_listing(receptacles)})")
            return name
        if a.places or a.times or a.acted_on:
            return None
        phrase = _target_phrase(list(a.tokens), list(a.clause_of))
        if phrase is None or query_vote < 0.5:
            return None
        # An unknown phrase ("the settee"): the listed receptacle nearest in meaning; else, if it
        # is a catalogue receptacle, one this home lacks. One like no furniture at all ("off to
        # the shops") is not a place to put things.
        vector = self.embed([phrase])[0]
        name = best_match(vector, receptacles, home.receptacle_vectors, self.config.receptacle_similarity)
        if name is not None:
            return name
        thing = best_match(vector, self.receptacle_names, self.receptacle_vectors, self.config.receptacle_similarity)
        if thing is not None and requested:
            raise PlanRefusal("no_target", f"{query.strip()!r} asks to put the object on {phrase!r} "
                              f"({thing.replace('_', ' ')}), which this home does not have "
                              f"(receptacles here: {_listing(receptacles)})")
        return None

    def _named_receptacle(self, a: QueryAnalysis, mention, home: HomeIndex) -> str | None:
        """The listed receptacle a place mention names, or the one nearest in meaning to the
        catalogue receptacle it names ("the sofa" in a home with a ``settee``); None if none."""
        if mention.name in home.receptacles:
            return mention.name
        text = " ".join(a.tokens[mention.start:mention.end])
        vector = self.catalogue_receptacles.vector_of(text)
        vector = self._vectors_for([text])[0] if vector is None else vector
        return best_match(vector, home.receptacles, home.receptacle_vectors, self.config.receptacle_similarity)


@dataclass(frozen=True)
class _Kept:
    """Which parts of E a plan may use (all of them, except in held-out validation): boolean
    masks over the examples, the need wordings, the receptacle-mention windows and the
    non-task examples."""

    examples: np.ndarray
    needs: np.ndarray
    windows: np.ndarray
    non_tasks: np.ndarray


def _top_mean(sims: np.ndarray, k: int) -> np.ndarray:
    """(num_columns,) mean of the ``k`` largest entries of each column of ``sims`` (-1 when it
    has no rows): with k > 1 a large set of examples is not favoured over a small one merely
    for holding one lucky neighbour."""
    if sims.shape[0] == 0:
        return np.full(sims.shape[1], -1.0)
    k = min(k, sims.shape[0])
    return np.partition(sims, sims.shape[0] - k, axis=0)[-k:].mean(axis=0)


#: Verbs of eating and drinking: "something to <verb>" says the thing is food or drink.
_EATING_VERBS = frozenset({"eat", "drink", "snack", "nibble", "munch", "sip", "chew", "swallow"})


def _states_eating(tokens) -> bool:
    """The request says its thing is to be eaten or drunk ("something warm to drink")."""
    return any(w in _EATING_VERBS and i and tokens[i - 1] == "to" for i, w in enumerate(tokens))


#: Who may "fancy" a thing: "I fancy a game of chess" asks for it, "Fancy seeing you here!" not.
_FANCIERS = frozenset({"i", "we", "i'd", "we'd", "really", "quite", "just", "kinda"})


def _requests(tokens) -> bool:
    """The request uses a request word (``analysis._REQUEST_WORDS``), or "fancy" as a verb of
    wanting after its subject ("I fancy something pink", British "I want"; round 11)."""
    return bool(_REQUEST_WORDS & set(tokens)) or any(
        w == "fancy" and i and tokens[i - 1] in _FANCIERS for i, w in enumerate(tokens))


def _asks_by_attribute(a: QueryAnalysis) -> bool:
    """The request asks for a thing by an attribute: one right after an indefinite head
    ("something yellow", "anything nice and cold") or before "one" ("the cold one")."""
    if a.goals:
        return False
    t = a.tokens
    for i, word in enumerate(t):
        if word in FAMILY:
            after_head = any(t[j] in _INDEFINITE for j in range(max(0, i - 3), i))
            before_one = i + 1 < len(t) and t[i + 1] in ("one", "ones")
            if after_head or before_one:
                return True
    return False


def _bare_attribute_request(a: QueryAnalysis) -> bool:
    """A clause that opens with an indefinite head and asks by an attribute, with no verb
    ("Something red, please.", "Anything cold?"): the "bring me" is understood."""
    firsts: dict[int, int] = {}
    for i, clause in enumerate(a.clause_of):
        firsts.setdefault(clause, i)
    return _asks_by_attribute(a) and any(a.tokens[i] in ("something", "anything") for i in firsts.values())


def _attribute_after_head(a: QueryAnalysis) -> bool:
    """The request asks for the thing that has the attribute itself: the word follows an
    indefinite head ("something cold", "anything nice and hot"). "A cold one" stands for a thing
    of a kind the speaker has in mind ("I want to open a cold one": a drink, to open with a made
    thing), so there a made thing is not ruled out by having no temperature."""
    t = a.tokens
    return any(word in FAMILY and any(t[j] in _INDEFINITE for j in range(max(0, i - 3), i))
               for i, word in enumerate(t))


def _listing(names, limit: int = 12) -> str:
    names = sorted(names)
    return ", ".join(names[:limit]) + (f", ... ({len(names)} in all)" if len(names) > limit else "")


def _catalogue(names: tuple[str, ...], table: dict, uses=()) -> CatalogueSurfaces:
    """A catalogue kind's surface forms (and ``uses``: (name, phrase) descriptions that a name
    may be like, "a salty crunchy snack"), embedded once (and kept on disk, ``embed_cached``)."""
    texts, owner = CatalogueSurfaces.texts_of(names, table)
    index = {n: i for i, n in enumerate(names)}
    extra = [(u, index[n]) for n, u in uses if u not in texts]
    texts = texts + tuple(u for u, _ in extra)
    owner = np.concatenate([owner, np.array([k for _, k in extra], dtype=int)])
    return CatalogueSurfaces(names, table, texts, owner, embed_cached(list(texts)))
