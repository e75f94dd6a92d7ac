#!/usr/bin/env bash
# Base parameters of long serial chains: writes an N-joint DH model (alpha
# cycling pi/2, -pi/2, 0; rotor inertia, viscous and Coulomb friction per
# joint) and times `robot --base --json` and `excite --random` on it, with
# their peak memory.
# Usage: benchmarks/long_chain_base.sh [N ...]   (default: 50 100 200)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${IDENT_BUILD_DIR:-$root/build}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
for n in "${@:-50 100 200}"; do
  for joints in $n; do
    model="$work/chain$joints.yaml"
    awk -v n="$joints" 'BEGIN {
      split("pi/2 -pi/2 0", alpha, " ");
      printf "name: chain%d\ndh: standard\ngravity: [0, 0, -9.81]\njoints:\n", n;
      for (i = 0; i < n; i++)
        printf "  - {name: j%d, type: revolute, a: %.3f, alpha: %s, d: %.3f, theta: 0, limits: {q: [-2.5, 2.5], qd: 2, qdd: 10, tau: 100}}\n",
          i + 1, 0.05 + 0.01 * (i % 5), alpha[i % 3 + 1], 0.02 * (i % 4);
      print "drive: [rotor_inertia, viscous, coulomb]";
    }' > "$model"
    /usr/bin/time -f "$joints joints: %e s wall, %M KiB peak" \
      "$build/ident/robot" "$model" --base --json > "$work/base.json"
    grep -m1 '"rank"' "$work/base.json"
    /usr/bin/time -f "$joints joints: excite --random %e s wall, %M KiB peak" \
      "$build/ident/excite" "$model" --random --seed 1 -o "$work/random.csv"
  done
done
