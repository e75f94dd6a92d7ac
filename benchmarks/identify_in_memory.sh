#!/usr/bin/env bash
# Timed CLI runs: the in-memory path (filtering, derivation, decimation: the
# TX40 kind of processing) against the streamed one on the same samples.
# The generated N-sample Panda log of identify_large_log.sh is cut to t, q
# and tau, and identified with q low-passed at 20 Hz and differentiated,
# tau and W_b low-passed in parallel and decimated by 10; rounds alternate
# with the streamed identification of the whole log (q, qd, qdd, tau).
# Usage: identify_in_memory.sh [samples, default 1000000] [rounds, default 5].
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${IDENT_BUILD_DIR:-$root/build}"
samples="${1:-1000000}"
rounds="${2:-5}"
dir="${TMPDIR:-/tmp}/ident_large_$samples"
"$root/benchmarks/identify_large_log.sh" "$samples" 0
if [ ! -f "$dir/log_t_q_tau.csv" ]; then
  awk -F, -v OFS=, 'NR == 1 {
      for (i = 1; i <= NF; ++i) if ($i ~ /^(t|q[0-9]+|tau[0-9]+)$/) keep[++n] = i
    }
    { line = $keep[1]; for (k = 2; k <= n; ++k) line = line OFS $keep[k]; print line }' \
    "$dir/log.csv" > "$dir/log_t_q_tau.csv.part"
  mv "$dir/log_t_q_tau.csv.part" "$dir/log_t_q_tau.csv"
fi
seconds() { date +%s.%N; }
minus() { awk -v a="$1" -v b="$2" 'BEGIN {print a - b}'; }
median() { sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
run() {  # label, identify arguments...
  local label="$1" start
  shift
  start=$(seconds)
  /usr/bin/time -f "$label: wall %e s, peak memory %M KB" \
    "$build/ident/identify" "$@" --model "$root/datasets/panda/model.yaml" \
    2>&1 >/dev/null | grep 'peak memory' >&2
  minus "$(seconds)" "$start"
}
streamed_all="" memory_all="" ratio_all=""
for round in $(seq "$rounds"); do
  streamed=$(run streamed "$dir/log.csv" -o "$dir/out_streamed")
  memory=$(run "in memory" "$dir/log_t_q_tau.csv" --cutoff 20 \
    --torque-cutoff 20 --decimate 10 -o "$dir/out_in_memory")
  ratio=$(awk -v a="$memory" -v b="$streamed" 'BEGIN {print a / b}')
  printf 'round %d: streamed %.2f s, in memory %.2f s: %.2fx\n' "$round" \
    "$streamed" "$memory" "$ratio" >&2
  streamed_all+="$streamed"$'\n' memory_all+="$memory"$'\n'
  ratio_all+="$ratio"$'\n'
done
printf 'median of %d rounds: streamed %.2f s, in memory %.2f s, ratio %.2f\n' \
  "$rounds" "$(printf '%s' "$streamed_all" | median)" \
  "$(printf '%s' "$memory_all" | median)" \
  "$(printf '%s' "$ratio_all" | median)" >&2
