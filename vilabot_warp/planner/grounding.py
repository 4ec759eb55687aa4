"""Grounding in a home's own names, by what they mean.

A home lists its objects O and receptacles R under any names. For each listed name the planner
keeps (``HomeIndex``):

- the surface forms a request may use for it: its words as listed, singular and plural, and,
  where the name *is* a catalogue thing (its name or synonym: "remote_control" is the
  catalogue's remote), every surface form of that thing;
- its embedding (of its singular words), to match what a request says by meaning ("the settee"
  -> ``couch``, "a chocolate bar" -> ``candy_bar``);
- its **anchors** (``anchor_similarities``): the catalogue things it is, or is like, each with a
  likeness: 1 for the thing it names outright, at least ``head_anchor`` for the one thing named
  by its last words ("coffee mug" is a kind of mug, "bread knife" a kind of knife, not bread),
  and else the cosine of its embedding to the things' names and uses, for its ``num_anchors``
  nearest things at cosine ``anchor_similarity`` or more. A request that names no object scores every catalogue
  thing by need, use and description (the catalogue's knowledge); a listed name takes the best
  score of its anchors, less ``anchor_penalty`` x (1 - likeness), or, for a name that is no
  catalogue thing, ``direct_weight`` x the cosine of the request to the name itself if that is
  more ("something blue" -> ``blueberries``).

Names the catalogue does not know need no catalogue entry: they are matched by their embedding.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vilabot_warp.planner.lexicon import plural, words
from vilabot_warp.planner.vocabulary import canonical_name, name_words, singular_words


@dataclass(frozen=True)
class CatalogueSurfaces:
    """One kind of catalogue thing (objects or receptacles): its surface forms and their vectors.

    Attributes:
        names: catalogue names, index = thing.
        table: surface word tuple -> catalogue name (``lexicon.object_surfaces`` and the like).
        texts: each distinct surface text; owner: (S,) thing index of each; vectors: (S, 384).
    """

    names: tuple[str, ...]
    table: dict
    texts: tuple[str, ...]
    owner: np.ndarray
    vectors: np.ndarray

    @staticmethod
    def texts_of(names, table) -> tuple[tuple[str, ...], np.ndarray]:
        index = {n: i for i, n in enumerate(names)}
        texts, owner = [], []
        for key, name in table.items():
            text = " ".join(key)
            if text not in texts:
                texts.append(text)
                owner.append(index[name])
        return tuple(texts), np.array(owner, dtype=int)

    def thing_similarity(self, vector: np.ndarray) -> np.ndarray:
        """(num_things,) best cosine of ``vector`` to each thing's surface forms."""
        sims = self.vectors @ vector
        out = np.full(len(self.names), -1.0)
        np.maximum.at(out, self.owner, sims)
        return out

    def vector_of(self, text: str) -> np.ndarray | None:
        try:
            return self.vectors[self.texts.index(text)]
        except ValueError:
            return None


def exact_thing(name: str, catalogue: CatalogueSurfaces) -> str | None:
    """The catalogue thing ``name`` names outright (its name, a synonym, an alias, a plural)."""
    for text in (name_words(name), singular_words(name)):
        found = catalogue.table.get(tuple(text.split()))
        if found is not None:
            return found
    return None


def head_thing(name: str, catalogue: CatalogueSurfaces) -> str | None:
    """The catalogue thing named by the last words of a longer name ("coffee mug" -> mug)."""
    tokens = singular_words(name).split()
    for start in range(1, len(tokens)):
        found = catalogue.table.get(tuple(tokens[start:]))
        if found is not None:
            return found
    return None


def thing_hubness(catalogue: CatalogueSurfaces, k: int = 5) -> np.ndarray:
    """(num_things,) how near each catalogue thing is to things in general: the mean of its
    ``k`` best cosines to the other things (by their names' surface forms and uses). Short,
    generic words ("pan", "cup", "knife") sit near many names that have nothing to do with
    them ("muffins" -> pan, "jigsaw puzzle" -> knife)."""
    out = np.zeros(len(catalogue.names))
    for i in range(len(catalogue.names)):
        rows = catalogue.vectors[catalogue.owner == i]
        sims = np.max([catalogue.thing_similarity(v) for v in rows], axis=0)
        sims[i] = -1.0
        out[i] = np.sort(sims)[-k:].mean()
    return out


def anchor_similarities(name: str, vector: np.ndarray, catalogue: CatalogueSurfaces, head_anchor: float,
                        anchor_similarity: float, num_anchors: int, hubness: np.ndarray | None = None,
                        hub_weight: float = 0.0, kind_anchor: float = 0.0) -> np.ndarray:
    """(num_things,) likeness of ``name`` to each catalogue thing it anchors to, -1 elsewhere
    (see the module docstring). The nearest things are ranked by their cosine less
    ``hub_weight`` x their ``hubness`` (``thing_hubness``); the likeness kept is the cosine. A
    catalogue thing the dictionary calls it a kind of is an anchor too, of likeness at least
    ``kind_anchor`` (0: not used)."""
    out = np.full(len(catalogue.names), -1.0)
    exact = exact_thing(name, catalogue)
    if exact is not None:
        out[catalogue.names.index(exact)] = 1.0
        return out
    sims = catalogue.thing_similarity(vector)
    head = head_thing(name, catalogue)
    if head is not None and not _compound_of_another_kind(name, head, catalogue):
        # A kind of the thing its last words name ("bread knife" is a knife, not bread).
        k = catalogue.names.index(head)
        out[k] = max(sims[k], head_anchor)
        return out
    ranked = sims - hub_weight * hubness if hubness is not None else sims
    order = np.lexsort((np.arange(len(sims)), -ranked))[:num_anchors]
    keep = order[sims[order] >= anchor_similarity]
    out[keep] = sims[keep]
    if kind_anchor:
        # What the dictionary says it is a kind of ("wok": a kind of pan; "pretzel": a kind of
        # cracker), where that is a catalogue thing.
        for kind in kind_things(name, catalogue):
            k = catalogue.names.index(kind)
            out[k] = max(out[k], sims[k], kind_anchor)
    return out


def _compound_of_another_kind(name: str, head: str, catalogue: CatalogueSurfaces) -> bool:
    """The dictionary defines the whole longer ``name`` as a thing none of whose kinds is the
    catalogue thing ``head`` its last words name: a "magnifying glass" is a magnifier, no
    drinking glass; a "letter opener" a paper knife, no bottle opener. Such a compound is not a
    kind of its last word (a "coffee mug", which the dictionary does not list, still is a mug;
    a "paper towel" is a towel by its kinds, a "mobile phone" electronic equipment as a phone
    is)."""
    from vilabot_warp.planner.categories import kind_chain
    from vilabot_warp.planner.glosses import lookup

    found = lookup(name)
    if found is None or len(found[0].split()) < 2 or found[0] != singular_words(name).lower() and \
            found[0] != name_words(name).lower():
        return False
    # The chain's first entry is the name's own words, which name ``head`` by construction.
    chain = kind_chain(name)[1:]
    if any(exact_thing(kind, catalogue) == head or head_thing(kind, catalogue) == head for kind in chain):
        return False
    # Nor where the compound is a kind of what its last word is ("mobile phone": a telephone,
    # electronic equipment, as a phone is).
    last = singular_words(name).split()[-1]
    return not set(kind_chain(last)[:2]) & set(chain)


def kind_things(name: str, catalogue: CatalogueSurfaces) -> list[str]:
    """The catalogue things the dictionary calls ``name`` a kind of (its hypernyms' words, the
    nearest first; ``glosses``)."""
    from vilabot_warp.planner.categories import nearest_category
    from vilabot_warp.planner.glosses import lookup
    from vilabot_warp.scene.catalog import OBJECTS

    found = lookup(name)
    if found is None or not found[2]:
        return []
    # Food is a kind of food, not of a plate: "lasagna" is a dish (the food), not a ``plate``
    # (whose synonym is "dish"); and a medicated candy is a medicine, not a candy
    # (``categories.MEDICINE_WORDS``).
    eats = found[3] in ("food", "substance") and nearest_category(name) != "medicine"
    edible = {o.name for o in OBJECTS if {"food", "drink"} & set(o.tags) and "vessel" not in o.tags}
    out = []
    for kind in found[2].split(", "):
        thing = exact_thing(kind, catalogue) or head_thing(kind, catalogue)
        if thing is not None and thing not in out and (thing in edible) == eats:
            out.append(thing)
    return out


@dataclass(frozen=True)
class HomeIndex:
    """One home's names and what the planner knows of them (see the module docstring).

    Attributes:
        objects, receptacles: canonical names, in the order listed.
        object_table, receptacle_table: surface word tuple -> name for ``lexicon.find_mentions``;
            listed names first, then catalogue names the home does not list (so a request for a
            catalogue thing that is not here is seen, and refused or matched by meaning).
        object_vectors, receptacle_vectors: (N, 384) embeddings of the names' singular words.
        object_anchor: (num_objects, num_catalogue_objects) likeness of each listed object to
            the catalogue objects it anchors to, -1 elsewhere; object_exact: (num_objects,) the
            name is a catalogue object outright.
        object_glosses, object_gloss_vectors (num_objects, 384), object_made (num_objects,): a
            name's dictionary description, its vector (zero without one), it is an artifact.
        object_tags: catalogue tags each name that is no catalogue thing carries by its kind
            (``categories.name_tags``; empty for catalogue things, whose tags are known).
    """

    objects: tuple[str, ...]
    receptacles: tuple[str, ...]
    object_table: dict
    receptacle_table: dict
    object_vectors: np.ndarray
    receptacle_vectors: np.ndarray
    object_anchor: np.ndarray
    object_exact: np.ndarray
    object_glosses: tuple[str, ...] = ()
    object_gloss_vectors: np.ndarray | None = None
    object_made: np.ndarray | None = None
    object_tags: tuple[frozenset, ...] = ()


def _surface_table(names, catalogue: CatalogueSurfaces) -> dict:
    table: dict[tuple[str, ...], str] = {}
    for name in names:
        for text in (name_words(name), singular_words(name), plural(singular_words(name))):
            table.setdefault(tuple(words(text)), name)
    # A listed name that is a catalogue thing answers to every word for that thing.
    by_thing = {exact_thing(n, catalogue): n for n in names}
    for key, thing in catalogue.table.items():
        table.setdefault(key, by_thing.get(thing, thing))
    return table


def build_home_index(objects, receptacles, objects_catalogue: CatalogueSurfaces,
                     receptacles_catalogue: CatalogueSurfaces, vectors_for, head_anchor: float,
                     anchor_similarity: float, num_anchors: int, hubness: np.ndarray | None = None,
                     hub_weight: float = 0.0, gloss_anchor: float = 0.0, kind_anchor: float = 0.0) -> HomeIndex:
    """The ``HomeIndex`` of a home; ``vectors_for(texts)`` embeds (and caches) name texts.
    A name that is no catalogue thing is also described by the dictionary (``glosses``); its
    anchors are found from its name's vector plus ``gloss_anchor`` x its description's."""
    from vilabot_warp.planner.categories import name_tags
    from vilabot_warp.planner.glosses import description, made_thing

    objects = tuple(dict.fromkeys(canonical_name(n) for n in objects))
    receptacles = tuple(dict.fromkeys(canonical_name(n) for n in receptacles))
    exact = np.array([exact_thing(n, objects_catalogue) is not None for n in objects], bool)
    glosses = tuple("" if known else (description(n) or "") for n, known in zip(objects, exact))
    described = [g for g in glosses if g]
    vectors = vectors_for([singular_words(n) for n in objects + receptacles] + described)
    object_vectors, receptacle_vectors = vectors[:len(objects)], vectors[len(objects):len(objects) + len(receptacles)]
    gloss_vectors = np.zeros_like(object_vectors)
    rows = [i for i, g in enumerate(glosses) if g]
    gloss_vectors[rows] = vectors[len(objects) + len(receptacles):]
    anchor_vectors = object_vectors + gloss_anchor * gloss_vectors
    anchor_vectors = anchor_vectors / np.linalg.norm(anchor_vectors, axis=1, keepdims=True).clip(1e-12)
    anchors = np.array([anchor_similarities(n, v, objects_catalogue, head_anchor, anchor_similarity, num_anchors,
                                            hubness, hub_weight, kind_anchor)
                        for n, v in zip(objects, anchor_vectors)]).reshape(len(objects), -1)
    return HomeIndex(objects, receptacles, _surface_table(objects, objects_catalogue),
                     _surface_table(receptacles, receptacles_catalogue), object_vectors,
                     receptacle_vectors, anchors, exact, glosses, gloss_vectors,
                     np.array([made_thing(n) for n in objects], bool),
                     tuple(frozenset() if known else name_tags(n) for n, known in zip(objects, exact)))


def best_match(vector: np.ndarray, names: tuple[str, ...], vectors: np.ndarray,
               least: float) -> str | None:
    """The name whose vector is nearest ``vector``, if its cosine is at least ``least``."""
    if len(names) == 0:
        return None
    sims = vectors @ vector
    j = int(np.argmax(sims))
    return names[j] if sims[j] >= least else None
