#!/usr/bin/env python3
"""The Python module's vectorised calls against the C++ benchmarks, per
state, medians of 7 runs: the observation matrix of 10 000 states
(Model.regressor on N x n arrays) against BM_ObservationMatrix10k, into a
preallocated array (out=) as the C++ benchmark does and into a new one
(which adds the first touch of tens of MB); inverse and forward dynamics
of 10 000 states against BM_InverseDynamics10k and BM_ForwardDynamics10k
(one workspace for all states on both sides).
Usage: PYTHONPATH=build/python benchmarks/python_vectorised.py [BUILD]"""
import json
import os
import subprocess
import sys
import time

import numpy as np

import ident

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
build = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "build")
# The models of dynamics_benchmark, in its order (its range argument).
names = ["planar2", "uarm2", "puma560", "stanford", "panda", "tx40"]

cpp = json.loads(subprocess.run(
    [os.path.join(build, "benchmarks", "dynamics_benchmark"),
     "--benchmark_filter=BM_(ObservationMatrix|InverseDynamics|"
     "ForwardDynamics)10k", "--benchmark_repetitions=7",
     "--benchmark_format=json"], check=True, capture_output=True,
    text=True).stdout)
cpp_median = {}  # (benchmark, model) -> s per state
for b in cpp["benchmarks"]:
    if b.get("aggregate_name") == "median":
        bench, index = b["run_name"].split("/")[:2]
        cpp_median[bench, names[int(index)]] = b["real_time"] * 1e-3 / 10000

rng = np.random.default_rng(7)
for name in names:
    model = ident.load_model(os.path.join(root, "datasets", name, "model.yaml"))
    n = model.num_joints
    q, qd, qdd = (rng.standard_normal((10000, n)) for _ in range(3))
    out = np.empty((10000 * n, model.num_parameters), order="F")

    def median(call):
        times = []
        for _ in range(7):
            start = time.perf_counter()
            call()
            times.append(time.perf_counter() - start)
        return float(np.median(times)) / 10000

    into = median(lambda: model.regressor(q, qd, qdd, out=out))
    fresh = median(lambda: model.regressor(q, qd, qdd))
    base = cpp_median["BM_ObservationMatrix10k", name]
    print(f"{name:8s} n={n}: regressor: C++ {base * 1e6:6.3f} us/state; "
          f"python into out= {into * 1e6:6.3f} ({into / base:.2f}x), into a "
          f"new array {fresh * 1e6:6.3f} ({fresh / base:.2f}x)")
    tau = model.inverse_dynamics(q, qd, qdd)
    for label, bench, call in [
            ("inverse dynamics", "BM_InverseDynamics10k",
             lambda: model.inverse_dynamics(q, qd, qdd)),
            ("forward dynamics", "BM_ForwardDynamics10k",
             lambda: model.forward_dynamics(q, qd, tau))]:
        ours, base = median(call), cpp_median[bench, name]
        print(f"{name:8s} n={n}: {label}: C++ {base * 1e6:6.3f} us/state; "
              f"python {ours * 1e6:6.3f} ({ours / base:.2f}x)")
