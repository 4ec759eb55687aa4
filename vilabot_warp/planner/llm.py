"""The language-model planner: any OpenAI-compatible chat-completions endpoint (llama.cpp's
server, vLLM, Ollama, a hosted API) given by URL and model name.

The prompt is (O, A, R, E, Q) with E retrieved by the offline planner's embeddings
(``prompt``); O and R are the home's own names, whatever they are (``vocabulary``: the canonical
snake_case spelling), and the reply is parsed and validated against exactly those names, as the
offline planner's plans are. A malformed or invalid reply is re-asked once, saying what was
wrong. A request that is empty or not in English is refused before any call (``language``).
When the endpoint fails (unreachable, timeout, HTTP error, two bad replies) the planner raises
``PlanRefusal`` (reason "backend") with the real cause and the time it took, or, when built with
``fallback``, returns the offline planner's plan instead and says so through ``notify``.
``check_endpoint`` tells, before a run, whether anything listens at the URL at all. Standard
library HTTP only.
"""

from __future__ import annotations

import json
import os
import re
import socket
import time
import urllib.error
import urllib.parse
import urllib.request
from dataclasses import dataclass

from vilabot_warp.errors import UserError
from vilabot_warp.planner.language import check_request
from vilabot_warp.planner.plan import InvalidPlan, Plan, PlanRefusal, parse_plan, validate_plan
from vilabot_warp.planner.prompt import REFUSE_PREFIX, build_messages, reask_message
from vilabot_warp.planner.vocabulary import home_vocabulary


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


def check_endpoint(config: LLMConfig, timeout_s: float = 5.0) -> None:
    """``UserError`` (one line) when nothing accepts a connection at ``config.url``'s host and
    port: a dead server is reported before a run, not as one refusal per request."""
    url = completions_url(config.url)
    parts = urllib.parse.urlsplit(url)
    port = parts.port or (443 if parts.scheme == "https" else 80)
    start = time.monotonic()
    try:
        with socket.create_connection((parts.hostname, port), timeout=min(timeout_s, config.timeout_s)):
            pass
    except OSError as error:
        reason = getattr(error, "strerror", None) or type(error).__name__
        raise UserError(f"cannot reach the LLM server at {config.url}: {reason} "
                        f"(after {time.monotonic() - start:.1f} s, is it running?)") from None


def chat(config: LLMConfig, messages: list[dict]) -> str:
    """One chat-completions call; the reply's text."""
    body = json.dumps({"model": config.model, "messages": messages, "temperature": config.temperature,
                       "max_tokens": config.max_tokens, "stream": False}).encode()
    headers = {"Content-Type": "application/json"}
    key = os.environ.get(config.api_key_env)
    if key:
        headers["Authorization"] = f"Bearer {key}"
    request = urllib.request.Request(completions_url(config.url), data=body, headers=headers, method="POST")
    start = time.monotonic()
    try:
        with urllib.request.urlopen(request, timeout=config.timeout_s) as response:
            payload = json.loads(response.read().decode("utf-8"))
    except urllib.error.HTTPError as error:
        raise BackendError(f"HTTP {error.code} from {config.url}") from error
    except (urllib.error.URLError, TimeoutError, ConnectionError, OSError) as error:
        raise BackendError(_no_reply(config, error, time.monotonic() - start)) from error
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        raise BackendError(f"{config.url} did not answer with JSON") from error
    try:
        return str(payload["choices"][0]["message"]["content"])
    except (KeyError, IndexError, TypeError) as error:
        raise BackendError(f"{config.url} answered without choices[0].message.content") from error


def _no_reply(config: LLMConfig, error: Exception, elapsed_s: float) -> str:
    """What went wrong, truly: a time-out says the limit, anything else its own cause and time."""
    reason = getattr(error, "reason", error)
    if isinstance(reason, (TimeoutError, socket.timeout)) or elapsed_s >= config.timeout_s:
        return f"no reply from {config.url} within {config.timeout_s:g} s"
    text = getattr(reason, "strerror", None) or str(reason) or type(reason).__name__
    return f"cannot connect to {config.url}: {text} (after {elapsed_s:.1f} s)"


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

    def __init__(self, config: LLMConfig, retriever, fallback: bool = False, notify=None):
        """``notify(message)``: told each time a plan falls back to the offline planner."""
        self.config = config
        self.retriever = retriever
        self.fallback = fallback
        self.notify = notify

    def plan(self, query: str, objects, receptacles) -> Plan:
        check_request(query)
        vocabulary = home_vocabulary(objects, receptacles)
        objects, receptacles = vocabulary.objects, vocabulary.receptacles
        try:
            return self._ask(query, objects, receptacles)
        except (BackendError, InvalidPlan) as error:
            if self.fallback:
                if self.notify is not None:
                    self.notify(f"the language model gave no valid plan ({error}); planned offline (--fallback)")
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
