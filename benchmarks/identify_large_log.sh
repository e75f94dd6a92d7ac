#!/usr/bin/env bash
# Timed CLI run: identify a generated N-sample, 7-joint (Panda) log from CSV
# to report; prints wall time and peak memory. Usage: identify_large_log.sh
# [samples, default 1000000] [rounds, default 5; 0 only makes the log]. The
# log is generated once per size in $TMPDIR.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${IDENT_BUILD_DIR:-$root/build}"
samples="${1:-1000000}"
dir="${TMPDIR:-/tmp}/ident_large_$samples"
mkdir -p "$dir"
if [ ! -f "$dir/log.csv" ]; then
  # One period of samples/1000 s at 1 kHz, open loop, torque noise 0.2 N m.
  period=$(( samples / 1000 ))
  "$build/ident/excite" "$root/datasets/panda/model.yaml" -o "$dir/traj.csv" \
    --period "$period" --rate 1000 --harmonics 5 --seed 1 --random
  "$build/ident/simulate" "$root/datasets/panda/model.yaml" "$dir/traj.csv" \
    -o "$dir/log.csv" --tau-noise 0.2 --seed 1
  rm -f "$dir/traj.csv"
fi
ls -la "$dir/log.csv" >&2
# The floor to compare with: awk reading the same (cached) file and parsing
# one column, in rounds alternating with identify.
source "$root/benchmarks/rounds.sh"
run_awk() {
  awk -F, '{s+=$2} END {print "awk sum", s}' "$dir/log.csv" > /dev/null
}
run_identify() {
  /usr/bin/time -f "identify: wall %e s, peak memory %M KB" \
    "$build/ident/identify" "$dir/log.csv" \
    --model "$root/datasets/panda/model.yaml" -o "$dir/out" 2>&1 >/dev/null |
    grep 'peak memory' >&2
}
alternate_rounds "${2:-5}" awk run_awk identify run_identify
