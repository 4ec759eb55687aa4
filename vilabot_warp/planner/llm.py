"""The language-model planner: any OpenAI-compatible chat-completions endpoint (llama.cpp's
server, vLLM, Ollama, a hosted API) given by URL and model name.

The prompt is (O, A, R, E, Q) with E retrieved by the offline planner's embeddings
(``prompt``). The reply is parsed and validated against the home; a malformed or invalid reply
is re-asked once, saying what was wrong. When the endpoint fails (unreachable, timeout, HTTP
error, two bad replies) the planner raises ``PlanRefusal`` (reason "backend"), or, when built
with ``fallback``, returns the offline planner's plan instead. Standard library HTTP only.
"""

from __future__ import annotations

import json
import os
import re
import urllib.error
import urllib.request
from dataclasses import dataclass

from vilabot_warp.errors import UserError
from vilabot_warp.planner.plan import InvalidPlan, Plan, PlanRefusal, parse_plan, validate_plan
from vilabot_warp.planner.prompt import REFUSE_PREFIX, build_messages, reask_message


@dataclass(frozen=True)
class LLMConfig:
    """Attributes:
        url: the server's base URL ("http://127.0.0.1:8080/v1") or its full
            ".../chat/completions" URL.
        model: the model name the server expects.
        timeout_s: seconds to wait for each reply.
        num_examples: retrieved examples E in the prompt.
        max_tokens, temperature: sampling (0 = greedy, for repeatable plans).
        api_key_env: environment variable holding a bearer token, if the server wants one.
    """

    url: str
    model: str
    timeout_s: float = 30.0
    num_examples: int = 8
    max_tokens: int = 128
    temperature: float = 0.0
    api_key_env: str = "VILABOT_LLM_API_KEY"


def completions_url(url: str) -> str:
    url = url.rstrip("/")
    if not re.match(r"^https?://", url):
        raise UserError(f"--llm-url {url!r} must start with http:// or https://")
    if url.endswith("/chat/completions"):
        return url
    return url + ("/chat/completions" if url.endswith("/v1") else "/v1/chat/completions")


class BackendError(RuntimeError):
    """The endpoint did not answer with a chat completion."""


def chat(config: LLMConfig, messages: list[dict]) -> str:
    """One chat-completions call; the reply's text."""
    body = json.dumps({"model": config.model, "messages": messages, "temperature": config.temperature,
                       "max_tokens": config.max_tokens, "stream": False}).encode()
    headers = {"Content-Type": "application/json"}
    key = os.environ.get(config.api_key_env)
    if key:
        headers["Authorization"] = f"Bearer {key}"
    request = urllib.request.Request(completions_url(config.url), data=body, headers=headers, method="POST")
    try:
        with urllib.request.urlopen(request, timeout=config.timeout_s) as response:
            payload = json.loads(response.read().decode("utf-8"))
    except urllib.error.HTTPError as error:
        raise BackendError(f"HTTP {error.code} from {config.url}") from error
    except (urllib.error.URLError, TimeoutError, ConnectionError) as error:
        reason = getattr(error, "reason", error)
        raise BackendError(f"no reply from {config.url} within {config.timeout_s:g} s ({reason})") from error
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        raise BackendError(f"{config.url} did not answer with JSON") from error
    try:
        return str(payload["choices"][0]["message"]["content"])
    except (KeyError, IndexError, TypeError) as error:
        raise BackendError(f"{config.url} answered without choices[0].message.content") from error


def read_reply(reply: str, objects, receptacles) -> Plan:
    """A validated plan from the model's text; ``PlanRefusal`` for its refusal line;
    ``InvalidPlan`` when malformed."""
    text = re.sub(r"```[a-z]*", "", reply).strip()
    if text.upper().startswith(REFUSE_PREFIX):
        raise PlanRefusal("declined", f"the language model declined: {text[len(REFUSE_PREFIX):].strip()}")
    # Models often echo "Action Plan:" before the steps.
    text = re.sub(r"^\s*action plan\s*:\s*", "", text, flags=re.IGNORECASE)
    return validate_plan(parse_plan(text), objects, receptacles)


class LLMPlanner:
    """Plans with a language model; ``retriever`` (an ``OfflinePlanner``) supplies E."""

    def __init__(self, config: LLMConfig, retriever, fallback: bool = False):
        self.config = config
        self.retriever = retriever
        self.fallback = fallback

    def plan(self, query: str, objects, receptacles) -> Plan:
        if not query or not query.strip():
            raise PlanRefusal("empty", "the request is empty: say what to bring or where to put it")
        objects, receptacles = tuple(objects), tuple(receptacles)
        try:
            return self._ask(query, objects, receptacles)
        except (BackendError, InvalidPlan) as error:
            if self.fallback:
                return self.retriever.plan(query, objects, receptacles)
            raise PlanRefusal("backend", f"the language model gave no valid plan: {error} "
                              "(use --fallback to plan offline instead)") from error

    def _ask(self, query, objects, receptacles) -> Plan:
        examples = self.retriever.retrieve(query, self.config.num_examples)
        messages = build_messages(query, objects, receptacles, examples)
        reply = chat(self.config, messages)
        try:
            return read_reply(reply, objects, receptacles)
        except InvalidPlan as problem:
            # One re-ask, saying what was wrong; a second bad reply is final.
            reply = chat(self.config, messages + reask_message(reply, str(problem)))
            return read_reply(reply, objects, receptacles)
