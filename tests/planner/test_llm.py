"""The LLM backend against a local stand-in server speaking the chat-completions protocol.

The server runs in a daemon thread on 127.0.0.1 (a free port), answers by URL path
(good / malformed-then-good / always-bad / slow / HTTP 500) and is shut down after the module.
"""

import json
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest

from vilabot_warp.planner.llm import LLMConfig, LLMPlanner, completions_url, read_reply
from vilabot_warp.planner.plan import DELIVER, InvalidPlan, Plan, PlanRefusal

GOOD = "1. Find apple\n2. Pick it\n3. Bring it to person\n4. Done"
MALFORMED = "Sure! First I will look for the apple, then hand it over."
HOME_O, HOME_R = ("apple", "mug", "book"), ("counter", "couch")


class StandIn(BaseHTTPRequestHandler):
    def do_POST(self):
        body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
        mode = self.path.strip("/").split("/")[0]
        calls = self.server.calls.setdefault(mode, [])
        calls.append(body)
        if mode == "http500":
            self.send_error(500)
            return
        if mode == "slow":
            threading.Event().wait(1.0)
        content = {"good": GOOD, "slow": GOOD, "bad": MALFORMED, "refuse": "REFUSE: no such thing here",
                   "candy": "1. Find Candy Bar\n2. Pick it\n3. Bring it to person\n4. Done",
                   "flaky": MALFORMED if len(calls) % 2 == 1 else GOOD}[mode]
        payload = json.dumps({"id": "x", "object": "chat.completion", "model": body["model"],
                              "choices": [{"index": 0, "message": {"role": "assistant", "content": content},
                                           "finish_reason": "stop"}]}).encode()
        try:
            self.send_response(200)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(payload)))
            self.end_headers()
            self.wfile.write(payload)
        except (BrokenPipeError, ConnectionResetError):
            pass  # the client gave up (the timeout test)

    def log_message(self, *args):
        pass


@pytest.fixture(scope="module")
def server():
    httpd = ThreadingHTTPServer(("127.0.0.1", 0), StandIn)
    httpd.daemon_threads = True
    httpd.calls = {}
    thread = threading.Thread(target=httpd.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)
    thread.start()
    yield httpd
    httpd.shutdown()
    httpd.server_close()
    thread.join(timeout=5)


def _planner(server, planner, mode, fallback=False, timeout_s=5.0):
    url = f"http://127.0.0.1:{server.server_address[1]}/{mode}/v1"
    return LLMPlanner(LLMConfig(url=url, model="stand-in", timeout_s=timeout_s, num_examples=4), planner,
                      fallback=fallback)


def test_good_reply_and_the_prompt_carries_O_A_R_E_Q(server, planner):
    plan = _planner(server, planner, "good").plan("Bring me an apple", HOME_O, HOME_R)
    assert plan == Plan(DELIVER, "apple")
    body = server.calls["good"][-1]
    assert body["model"] == "stand-in" and body["temperature"] == 0.0
    user = body["messages"][-1]["content"]
    assert "Objects (O): apple, book, mug" in user and "Receptacles (R): couch, counter" in user
    assert "Bring it to person" in user and user.count("Query: ") == 4
    assert user.rstrip().endswith("Query (Q): Bring me an apple\nAction Plan:")


def test_malformed_reply_is_reasked_once(server, planner):
    plan = _planner(server, planner, "flaky").plan("Bring me an apple", HOME_O, HOME_R)
    assert plan == Plan(DELIVER, "apple")
    calls = server.calls["flaky"]
    assert len(calls) == 2
    assert calls[1]["messages"][-2] == {"role": "assistant", "content": MALFORMED}
    assert "not a valid plan" in calls[1]["messages"][-1]["content"]


def test_always_bad_fails_clearly_or_falls_back(server, planner):
    before = len(server.calls.get("bad", []))
    with pytest.raises(PlanRefusal) as refused:
        _planner(server, planner, "bad").plan("Bring me an apple", HOME_O, HOME_R)
    assert refused.value.reason == "backend" and "--fallback" in str(refused.value)
    assert len(server.calls["bad"]) - before == 2  # asked, re-asked once, then gave up
    fallen = _planner(server, planner, "bad", fallback=True).plan("Bring me an apple", HOME_O, HOME_R)
    assert fallen == planner.plan("Bring me an apple", HOME_O, HOME_R)


def test_timeout_http_error_and_refusal(server, planner):
    with pytest.raises(PlanRefusal, match="within 0.2 s"):
        _planner(server, planner, "slow", timeout_s=0.2).plan("Bring me an apple", HOME_O, HOME_R)
    with pytest.raises(PlanRefusal, match="HTTP 500"):
        _planner(server, planner, "http500").plan("Bring me an apple", HOME_O, HOME_R)
    with pytest.raises(PlanRefusal) as refused:
        _planner(server, planner, "refuse").plan("Bring me a unicorn", HOME_O, HOME_R)
    assert refused.value.reason == "declined"
    with pytest.raises(PlanRefusal) as refused:
        _planner(server, planner, "good").plan("  ", HOME_O, HOME_R)
    assert refused.value.reason == "empty"


def test_unreachable_server_fails_clearly():
    # A closed port answers at once: the message gives that cause and time, not a time-out.
    config = LLMConfig(url="http://127.0.0.1:9/v1", model="m", timeout_s=30.0)
    with pytest.raises(PlanRefusal, match=r"cannot connect to http://127.0.0.1:9/v1: .*refused") as refused:
        LLMPlanner(config, retriever=_NoExamples()).plan("Bring me an apple", HOME_O, HOME_R)
    assert "within 30" not in str(refused.value)


def test_dead_endpoint_is_one_line_exit_2_before_the_run(capsys):
    from vilabot_warp.cli import main

    argv = ["plan-eval", "--backend", "llm", "--llm-url", "http://127.0.0.1:9/v1", "--llm-model", "x",
            "--limit", "3"]
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.strip().splitlines()) == 1
    assert err.startswith("vilabot plan-eval: error: cannot reach the LLM server at http://127.0.0.1:9/v1")
    # A missing --llm-model or --llm-url is one line too, before anything loads.
    for flags in (["--llm-url", "http://127.0.0.1:9/v1"], ["--llm-model", "x"]):
        assert main(["plan-eval", "--backend", "llm", *flags, "--limit", "3"]) == 2
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and "--backend llm needs --llm-" in err


def test_fallback_says_so_on_stderr(planner, capsys):
    from vilabot_warp.cli import main

    argv = ["plan", "Put the apple on the couch", "--objects", "apple", "--receptacles", "couch", "--backend", "llm",
            "--llm-url", "http://127.0.0.1:9/v1", "--llm-model", "x", "--fallback"]
    assert main(argv) == 0
    out, err = capsys.readouterr()
    assert out.splitlines()[0] == "1. Find apple"
    assert len(err.strip().splitlines()) == 1 and "planning offline" in err and "cannot reach" in err


def test_any_vocabulary_and_the_same_validation(server, planner):
    home_o, home_r = ("Candy Bar", "remote_control", "scissors"), ("TV cabinet",)
    llm = _planner(server, planner, "candy")
    assert llm.plan("I want something sweet", home_o, home_r) == Plan(DELIVER, "candy_bar")
    user = server.calls["candy"][-1]["messages"][-1]["content"]
    assert "Objects (O): candy_bar, remote_control, scissors" in user and "Receptacles (R): tv_cabinet" in user
    # A reply naming a thing the home does not list is never a plan, whatever its spelling.
    with pytest.raises(InvalidPlan):
        read_reply("1. Find chocolate\n2. Pick it\n3. Bring it to person\n4. Done", home_o, home_r)


def test_non_english_is_refused_without_calling_the_model(server, planner):
    before = len(server.calls.get("good", []))
    with pytest.raises(PlanRefusal) as refused:
        _planner(server, planner, "good").plan("Tráeme una manzana, por favor", HOME_O, HOME_R)
    assert refused.value.reason == "not_english" and "only English" in str(refused.value)
    assert len(server.calls.get("good", [])) == before


def test_reply_reading_and_urls():
    assert read_reply("```\nAction Plan:\n" + GOOD + "\n```", HOME_O, HOME_R) == Plan(DELIVER, "apple")
    with pytest.raises(InvalidPlan):  # names a thing the home lacks: never executed
        read_reply("1. Find cookie\n2. Pick it\n3. Bring it to person\n4. Done", HOME_O, HOME_R)
    assert completions_url("http://h:1/v1") == "http://h:1/v1/chat/completions"
    assert completions_url("http://h:1") == "http://h:1/v1/chat/completions"
    assert completions_url("http://h:1/v1/chat/completions/") == "http://h:1/v1/chat/completions"


class _NoExamples:
    def retrieve(self, query, k):
        return []


def test_cli_llm_backend_and_fallback(server, planner, capsys):
    from vilabot_warp.cli import main

    base = f"http://127.0.0.1:{server.server_address[1]}"
    home = ["--objects", "apple,mug", "--receptacles", "counter"]
    assert main(["plan", "Bring me an apple", *home, "--backend", "llm", "--llm-url", f"{base}/good/v1",
                 "--llm-model", "m", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["steps"] == ["Find apple", "Pick it", "Bring it to person", "Done"]
    argv = ["plan", "Put the mug on the counter", *home, "--backend", "llm", "--llm-url", f"{base}/bad/v1",
            "--llm-model", "m"]
    assert main(argv) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert main(argv + ["--fallback", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["steps"][2] == "Find counter"


@pytest.mark.parametrize("objects, receptacles, message", [
    ((), ("counter",), "lists no objects"),
    (("apple", "..."), ("counter",), "no letter or digit"),
    (("apple",), ("?!",), "no letter or digit"),
])
def test_llm_backend_refuses_a_bad_vocabulary_as_the_offline_one_does(server, planner, objects, receptacles,
                                                                      message):
    from vilabot_warp.errors import UserError

    before = len(server.calls.get("good", []))
    for backend in (planner, _planner(server, planner, "good")):
        with pytest.raises(UserError, match=message):
            backend.plan("Bring me an apple", objects, receptacles)
    assert len(server.calls.get("good", [])) == before  # the model is never asked
