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
# one column. Rounds alternate awk and identify, so that both meet the same
# load on this shared machine; the median of each and of their per-round
# ratio is printed last.
rounds="${2:-5}"
seconds() { date +%s.%N; }
minus() { awk -v a="$1" -v b="$2" 'BEGIN {print a - b}'; }
median() { sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
awk_all="" identify_all="" ratio_all=""
for round in $(seq "$rounds"); do
  start=$(seconds)
  awk -F, '{s+=$2} END {print "awk sum", s}' "$dir/log.csv" > /dev/null
  awk_s=$(minus "$(seconds)" "$start")
  start=$(seconds)
  /usr/bin/time -f "identify: wall %e s, peak memory %M KB" \
    "$build/ident/identify" "$dir/log.csv" \
    --model "$root/datasets/panda/model.yaml" -o "$dir/out" 2>&1 >/dev/null |
    grep 'peak memory' >&2
  identify_s=$(minus "$(seconds)" "$start")
  ratio=$(awk -v a="$identify_s" -v b="$awk_s" 'BEGIN {print a / b}')
  printf 'round %d: awk %.2f s, identify %.2f s: %.2fx awk\n' "$round" \
    "$awk_s" "$identify_s" "$ratio" >&2
  awk_all+="$awk_s"$'\n' identify_all+="$identify_s"$'\n'
  ratio_all+="$ratio"$'\n'
done
[ "$rounds" -gt 0 ] || exit 0
printf 'median of %d rounds: awk %.2f s, identify %.2f s, identify/awk %.2f\n' \
  "$rounds" "$(printf '%s' "$awk_all" | median)" \
  "$(printf '%s' "$identify_all" | median)" \
  "$(printf '%s' "$ratio_all" | median)" >&2
