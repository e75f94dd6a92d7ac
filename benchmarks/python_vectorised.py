#!/usr/bin/env python3
"""The Python module's vectorised calls against the C++ benchmark: the
observation matrix of 10 000 states (Model.regressor on N x n arrays)
against BM_ObservationMatrix10k, per state, medians of 7 runs. Into a
preallocated array (out=) as the C++ benchmark does, and into a new one
(which adds the first touch of tens of MB).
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
names = ["planar2", "uarm2", "puma560", "panda"]

cpp = json.loads(subprocess.run(
    [os.path.join(build, "benchmarks", "dynamics_benchmark"),
     "--benchmark_filter=BM_ObservationMatrix10k", "--benchmark_repetitions=7",
     "--benchmark_format=json"], check=True, capture_output=True,
    text=True).stdout)
cpp_median = {}
for b in cpp["benchmarks"]:
    if b.get("aggregate_name") == "median":
        index = int(b["run_name"].split("/")[1])
        cpp_median[names[index]] = b["real_time"] * 1e-3 / 10000  # ms -> s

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
    base = cpp_median[name]
    print(f"{name:8s} n={n}: C++ {base * 1e6:6.3f} us/state; python into out= "
          f"{into * 1e6:6.3f} ({into / base:.2f}x), into a new array "
          f"{fresh * 1e6:6.3f} ({fresh / base:.2f}x)")
