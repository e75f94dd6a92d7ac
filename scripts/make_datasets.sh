#!/usr/bin/env bash
# Regenerates the shipped simulated logs from the shipped models: a seeded
# excitation trajectory (10 s, 5 harmonics, 100 Hz) and an open-loop log with
# Gaussian torque noise. Same inputs and seeds give the same bytes.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${IDENT_BUILD_DIR:-$root/build}"
make_log() {  # model, torque sigma
  local dir="$root/datasets/$1"
  "$build/ident/excite" "$dir/model.yaml" -o "$dir/trajectory.csv" \
    --period 10 --harmonics 5 --rate 100 --seed 1 --random
  "$build/ident/simulate" "$dir/model.yaml" "$dir/trajectory.csv" \
    -o "$dir/log.csv" --tau-noise "$2" --seed 1
}
make_log uarm2 0.002
make_log puma560 0.5
make_log panda 0.2
