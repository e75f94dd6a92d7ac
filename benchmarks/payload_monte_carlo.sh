#!/usr/bin/env bash
# The payload and drive-gain workflows of the README, through the real
# executables, over noise seeds on the shipped Panda trajectory (10 s at
# 100 Hz, tau noise 0.2 N m): the payload's mass and centre of mass from
# one log with the true robot model, and with a robot model 10 % heavy
# from one log and from two (loaded and unloaded); the drive gains (true
# 0.5-1.2 N m/A, nominal off by up to 30 %) with the payload's mass known.
# Prints per seed, then the RMS of error / sigma and the worst gain error.
# Usage: benchmarks/payload_monte_carlo.sh [SEEDS]   (default 20)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${IDENT_BUILD_DIR:-$root/build}/ident"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
model="$root/datasets/panda/model.yaml"
trajectory="$root/datasets/panda/trajectory.csv"
seeds="${1:-20}"
cat > "$work/truth.yaml" <<'YAML'
payload:
  mass: 2.5
  com: [0.02, -0.03, 0.08]
  inertia: [0.006, 0.0002, 0.007, -0.0003, 0.0001, 0.004]
YAML
# The robot's model with every parameter 10 % heavy (the kinematics kept).
/usr/bin/python3 - "$model" "$work/wrong.yaml" <<'PY'
import sys, yaml
m = yaml.safe_load(open(sys.argv[1]))
for link in m["parameters"]["links"]:
    link["mass"] *= 1.1
    link["inertia"] = [1.1 * x for x in link["inertia"]]
m["parameters"]["drive"] = [[1.1 * x for x in d] for d in m["parameters"]["drive"]]
yaml.safe_dump(m, open(sys.argv[2], "w"))
PY
k_true=0.9,0.8,1.1,1.2,0.5,0.6,0.7
for seed in $(seq 1 "$seeds"); do
  s() { "$bin/simulate" "$model" "$trajectory" --tau-noise 0.2 "$@" 2> /dev/null; }
  s --seed "$seed" --payload "$work/truth.yaml" -o "$work/loaded.csv"
  s --seed $((1000 + seed)) -o "$work/unloaded.csv"
  s --seed "$seed" --payload "$work/truth.yaml" --torque-constants $k_true -o "$work/iloaded.csv"
  s --seed $((1000 + seed)) --torque-constants $k_true -o "$work/iunloaded.csv"
  id() { "$bin/identify" "$@" --json -o "$work/out"; }
  id "$work/loaded.csv" --model "$model" --payload > "$work/true.json"
  id "$work/loaded.csv" --model "$work/wrong.yaml" --payload > "$work/one.json"
  id "$work/loaded.csv" --model "$work/wrong.yaml" --payload --unloaded "$work/unloaded.csv" > "$work/two.json"
  id "$work/iloaded.csv" --model "$model" --unloaded "$work/iunloaded.csv" \
    --known-payload-mass 2.5 --current-columns 'i{i}' \
    --torque-constants 1,1,1,1,0.6,0.6,0.6 > "$work/gains.json"
  /usr/bin/python3 - "$work" "$k_true" <<'PY'
import json, sys
w, k = sys.argv[1], [float(x) for x in sys.argv[2].split(",")]
def z(name):
    p = json.load(open(f"{w}/{name}.json"))["payload"]
    zs = [(p["mass"] - 2.5) / p["mass_std"]]
    zs += [(p["com"][i] - c) / p["com_std"][i] for i, c in enumerate([0.02, -0.03, 0.08])]
    return zs, p["mass"], p["mass_std"]
g = json.load(open(f"{w}/gains.json"))["drive_gains"]
gain_error = [abs(x["value"] - k[i]) / k[i] for i, x in enumerate(g)]
gain_z = [(x["value"] - k[i]) / x["std"] for i, x in enumerate(g)]
row = {n: z(n) for n in ("true", "one", "two")}
print(json.dumps({"row": {n: v[0] for n, v in row.items()},
                  "mass": {n: [v[1], v[2]] for n, v in row.items()},
                  "gain_error": gain_error, "gain_z": gain_z}))
PY
done > "$work/rows.jsonl"
/usr/bin/python3 - "$work/rows.jsonl" <<'PY'
import json, math, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
print(f"{len(rows)} seeds, Panda, payload 2.5 kg at (0.02, -0.03, 0.08) m")
for name, what in (("true", "one log, true robot model"),
                   ("one", "one log, robot model 10 % heavy"),
                   ("two", "two logs, robot model 10 % heavy")):
    zs = [z for r in rows for z in r["row"][name]]
    rms = math.sqrt(sum(z * z for z in zs) / len(zs))
    worst = max(abs(z) for z in zs)
    m = [r["mass"][name][0] for r in rows]
    s = [r["mass"][name][1] for r in rows]
    print(f"  {what}: mass mean {sum(m)/len(m):.4f} kg, sigma {sum(s)/len(s):.4f}; "
          f"mass and com: RMS z {rms:.2f}, worst |z| {worst:.1f}")
gz = [z for r in rows for z in r["gain_z"]]
worst = [max(r["gain_error"][j] for r in rows) * 100 for j in range(7)]
print("  drive gains: worst relative error per joint " +
      " ".join(f"{e:.2f}" for e in worst) + " %, "
      f"RMS z {math.sqrt(sum(z * z for z in gz) / len(gz)):.2f}")
PY
