"""Every keyword of the module's tasks, from their own keyword lists (so
that one added later is swept too), given the numbers a hostile or
careless caller gives: each call ends within 10 s, in 1.5 GB of address
space, with a result or an InputError, TypeError or ValueError whose
message names the keyword (or the CLI option it stands for)."""
import json
import os
import subprocess
import sys
import tempfile

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
WORKER = os.path.join(os.path.dirname(os.path.abspath(__file__)),
                      "keyword_sweep_worker.py")


@pytest.mark.parametrize("task", ["excite", "simulate", "identify", "inspect"])
def test_every_keyword_is_answered_quickly_and_by_name(task):
    with tempfile.TemporaryDirectory() as out:
        run = subprocess.run(
            [sys.executable, WORKER, task, os.path.join(ROOT, "datasets"), out],
            capture_output=True, text=True, timeout=3600)
    lines = [json.loads(l) for l in run.stdout.splitlines() if l.startswith("{")]
    started = [l["start"] for l in lines if "start" in l]
    ended = [l for l in lines if "start" not in l]
    assert run.returncode == 0, (
        f"the worker ended with {run.returncode} during "
        f"{started[-1] if started else 'set-up'}: {run.stderr[-500:]}")
    assert len(started) == len(ended) and len(started) >= 40, (task, len(started))
    for outcome in ended:
        assert "failed" not in outcome, outcome
        if "refused" in outcome:
            keyword = outcome["keyword"]
            message = outcome["message"]
            assert (keyword in message or
                    "--" + keyword.replace("_", "-") in message), outcome
