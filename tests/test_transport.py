"""How a run's outcome travels: probe to server as raw lines, server to grader.

The server passes observations on as the probe encoded them; the judge
decodes each once. A server that answers with something else than an
outcome is killed and its request reported as crashed, never reused.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from autograder.limits import Limits
from autograder.sandbox.pool import ProbeServer
from autograder.sandbox.runner import RawObservations, RunOutcome, decode_observation


def wire_lines(outcome: RunOutcome) -> tuple[bytes, list[bytes]]:
    header, *lines = outcome.to_wire().split(b"\n")
    assert lines[-1] == b""  # every line ends with a newline
    return header, lines[:-1]


def test_an_outcome_survives_the_wire_unchanged():
    observations = RawObservations({
        "a": b'{"results":[{"value":true}],"note":"two\\nlines"}',
        "b": b"not json at all",
    })
    outcome = RunOutcome(failures={"c": {"kind": "timeout", "detail": "stopped"}},
                         observations=observations, output="printed\nby the student\n",
                         layers=["audit_hook", "landlock"])
    header, lines = wire_lines(outcome)
    assert lines == [observations.raw["a"], observations.raw["b"]]  # passed on as they came
    back = RunOutcome.from_wire(header, lines)
    assert back.failures == outcome.failures and back.output == outcome.output
    assert back.layers == outcome.layers and back.load_error is None
    assert back.observations["a"] == {"results": [{"value": True}], "note": "two\nlines"}
    assert back.observations["b"] == {"unencodable_observation": "not valid JSON"}


def test_plain_dict_observations_are_encoded_for_the_wire():
    outcome = RunOutcome(observations={"a": {"path": [[1.0, 2.0]]}})
    header, lines = wire_lines(outcome)
    assert RunOutcome.from_wire(header, lines).observations["a"] == {"path": [[1.0, 2.0]]}


def test_what_is_not_an_observation_decodes_to_a_marker():
    assert decode_observation(b"[1, 2]") == {"unencodable_observation": "not a JSON object"}
    assert decode_observation(b"\xff\xfe") == {"unencodable_observation": "not valid JSON"}
    deep = b"[" * 100_000 + b"]" * 100_000
    assert decode_observation(deep) == {"unencodable_observation": "not valid JSON"}
    assert decode_observation(b'{"returned": false}') == {"returned": False}


def fake_server(answer: str, then: str = "time.sleep(60)") -> ProbeServer:
    """A ProbeServer whose process reads one request, answers ``answer``, then ``then``."""
    server = ProbeServer()
    server.process.stdin.close()
    server.process.wait()
    server.process.stdout.close()
    script = (f"import sys, time; sys.stdin.readline(); sys.stdout.write({answer!r}); "
              f"sys.stdout.flush(); {then}")
    server.process = subprocess.Popen([sys.executable, "-c", script], stdin=subprocess.PIPE,
                                      stdout=subprocess.PIPE, start_new_session=True)
    return server


REQUEST = {"cases": [{"id": "one"}, {"id": "two"}]}


def crashed_cases(outcome: RunOutcome) -> dict[str, str]:
    return {case: failure["kind"] for case, failure in outcome.failures.items()}


def test_a_server_that_answers_garbage_is_killed_and_its_run_crashed():
    server = fake_server("this is no outcome\n")
    try:
        outcome = server.run(b"", REQUEST, Limits())
        assert crashed_cases(outcome) == {"one": "crashed", "two": "crashed"}
        assert "died or stopped answering" in outcome.failures["one"]["detail"]
        assert not server.alive  # it would answer the next request with this one's reply
    finally:
        server.close()


def test_a_server_that_dies_halfway_through_an_outcome_crashes_the_run():
    header = RunOutcome(observations={"one": {}, "two": {}}).to_wire().split(b"\n")[0]
    server = fake_server(header.decode() + "\n{}\n", then="sys.exit(0)")  # 1 line of 2
    try:
        outcome = server.run(b"", REQUEST, Limits())
        assert crashed_cases(outcome) == {"one": "crashed", "two": "crashed"}
        assert outcome.observations == {}
    finally:
        server.close()


def test_the_judge_keeps_no_observation_of_a_group_it_has_judged():
    # An observation can be megabytes once decoded: each group's are dropped as
    # soon as its tests are judged, not kept for the whole submission.
    from autograder.judge.engine import grade_source
    from autograder.judge.rubric import all_tests
    from autograder.sandbox.pool import ServerPool

    outcomes = []
    source = (Path(__file__).resolve().parents[1] / "solutions" / "P1_astar.py").read_bytes()
    with ServerPool(1) as pool:
        def runner(src, request, limits):
            outcomes.append(pool.run(src, request, limits))
            assert outcomes[-1].observations  # the probe did answer
            return outcomes[-1]

        result = grade_source("ada", source, runner=runner)
    assert result.total == sum(t.points for t in all_tests())
    assert len(outcomes) == 5 and all(len(o.observations) == 0 for o in outcomes)
