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
source "$root/benchmarks/rounds.sh"
run() {  # label, identify arguments...
  local label="$1"
  shift
  /usr/bin/time -f "$label: wall %e s, peak memory %M KB" \
    "$build/ident/identify" "$@" --model "$root/datasets/panda/model.yaml" \
    2>&1 >/dev/null | grep 'peak memory' >&2
}
run_streamed() { run streamed "$dir/log.csv" -o "$dir/out_streamed"; }
run_in_memory() {
  run "in memory" "$dir/log_t_q_tau.csv" --cutoff 20 --torque-cutoff 20 \
    --decimate 10 -o "$dir/out_in_memory"
}
alternate_rounds "$rounds" streamed run_streamed "in memory" run_in_memory
