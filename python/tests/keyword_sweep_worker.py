"""Runs one task of the module with each keyword set to each hostile
number, in a process bounded in address space; prints one JSON line per
call before it starts and one when it ends, so that the parent sees a
call that hung or took the process down. Used by test_keyword_sweep.py."""
import json
import resource
import signal
import sys

import ident

task, datasets, out = sys.argv[1], sys.argv[2], sys.argv[3]
resource.setrlimit(resource.RLIMIT_AS, (1500 * 2**20, 1500 * 2**20))
model = ident.load_model(f"{datasets}/uarm2/model.yaml")
VALUES = [float("nan"), float("inf"), float("-inf"), 0, -0.0, -1, 1e-300,
          1e300, 2**63, 10**1000]
calls = {
    "excite": (ident.excite_keywords(),
               lambda kw: ident.excite(model, random=True, **kw)),
    "simulate": (ident.simulate_keywords(),
                 lambda kw: ident.simulate(
                     f"{datasets}/uarm2/model.yaml",
                     f"{datasets}/uarm2/trajectory.csv", **kw)),
    "identify": (ident.identify_keywords(),
                 lambda kw: ident.identify(model, f"{datasets}/uarm2/log.csv",
                                           **kw)),
    "inspect": (ident.inspect_keywords(),
                lambda kw: ident.inspect(f"{datasets}/uarm2/model.yaml", **kw)),
}
names, call = calls[task]
call({})  # the call itself works: what is refused below is the keyword
signal.signal(signal.SIGALRM, signal.SIG_DFL)  # 10 s and the process ends
for name in names:
    if name in ("output", "random"):
        continue  # where results go, and excite's quick mode: not numbers
    for value in VALUES:
        label = f"{name}={str(value)[:24]}"
        print(json.dumps({"start": label}), flush=True)
        signal.alarm(10)
        try:
            call({name: value})
            outcome = {"ok": label}
        except (ident.InputError, TypeError, ValueError) as e:
            outcome = {"refused": label, "keyword": name, "message": str(e)}
            if "incompatible function arguments" in str(e):
                outcome = {"failed": label, "message": str(e)}
        except Exception as e:  # noqa: BLE001 - any other is the finding
            outcome = {"failed": label, "type": type(e).__name__,
                       "message": str(e)}
        signal.alarm(0)
        print(json.dumps(outcome), flush=True)
