#!/usr/bin/env bash
# Set-up and the main job on a shipped dataset: the UArm II of the lecture,
# inspected at a state (DH table, transforms, Jacobian, dynamic equation),
# then its base parameters.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${IDENT_BUILD_DIR:-$root/build}"
"$root/scripts/build.sh"
"$build/ident/robot" "$root/datasets/uarm2/model.yaml" \
  --q 0.3,0.5,-0.4 --qd 0.2,-0.1,0.3 --qdd 1.0,0.5,-0.5
"$build/ident/robot" "$root/datasets/uarm2/model.yaml" --base
