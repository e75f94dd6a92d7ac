#!/usr/bin/env bash
# Set-up and the main job on a shipped dataset: identify the PUMA 560 from
# its simulated log (report in build/identification/puma560/), then inspect
# the lecture's UArm II (DH table, transforms, Jacobian, dynamic equation).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${IDENT_BUILD_DIR:-$root/build}"
"$root/scripts/build.sh"
"$build/ident/identify" "$root/datasets/puma560/log.csv" \
  -o "$build/identification/puma560"
"$build/ident/robot" "$root/datasets/uarm2/model.yaml" \
  --q 0.3,0.5,-0.4 --qd 0.2,-0.1,0.3 --qdd 1.0,0.5,-0.5
