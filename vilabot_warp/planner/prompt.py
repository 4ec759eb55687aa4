"""The language-model prompt: the paper's tuple (O, A, R, E, Q) as chat messages.

O: objects present in the home, A: the action vocabulary, R: receptacles present, E: example
queries with their plans (the ones nearest to the query, retrieved by the offline planner's
sentence embeddings), Q: the query. The model answers with a numbered plan or a refusal line.
"""

from __future__ import annotations

from vilabot_warp.planner.plan import ACTIONS, format_plan, parse_plan

REFUSE_PREFIX = "REFUSE:"

SYSTEM_PROMPT = (
    "You are the task planner of an assistive home robot. Turn the person's request into a plan "
    "the robot can execute. Use only the actions listed, and only the objects and receptacles "
    "listed for this home, spelled exactly as listed (snake_case), whatever they are called. Two "
    "plan shapes exist: to "
    "bring an object to the person: Find <object>, Pick it, Bring it to person, Done; to put an "
    "object somewhere: Find <object>, Pick it, Find <receptacle>, Place it, Done. When the "
    "request names no object, or names it by other words, pick the listed object that best fits "
    "what it asks for (a need, a colour, a taste, a purpose). Answer with the "
    "numbered plan only, one step a line, nothing else. If the request is not a task for the "
    f"robot, or needs something this home does not have, answer one line: {REFUSE_PREFIX} <reason>."
)


def format_example(example: dict) -> str:
    return f"Query: {example['query']}\nAction Plan:\n{format_plan(parse_plan(example['steps']))}"


def build_messages(query: str, objects, receptacles, examples: list[dict]) -> list[dict]:
    """Chat-completions messages for (O, A, R, E, Q)."""
    user = "\n".join([
        f"Objects (O): {', '.join(sorted(objects))}",
        f"Actions (A): {'; '.join(ACTIONS)}",
        f"Receptacles (R): {', '.join(sorted(receptacles))}",
        "",
        "Examples (E):",
        "\n\n".join(format_example(e) for e in examples),
        "",
        f"Query (Q): {query.strip()}",
        "Action Plan:",
    ])
    return [{"role": "system", "content": SYSTEM_PROMPT}, {"role": "user", "content": user}]


def reask_message(reply: str, problem: str) -> list[dict]:
    """The follow-up turn after a malformed reply: what was wrong, and the rules again."""
    return [
        {"role": "assistant", "content": reply},
        {"role": "user", "content": f"That reply is not a valid plan: {problem}. Answer again with the "
                                    "numbered plan only, using only the listed actions, objects and "
                                    f"receptacles, or one line '{REFUSE_PREFIX} <reason>'."},
    ]
