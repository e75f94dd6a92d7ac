# Timed rounds for the benchmark scripts (sourced): two commands run in
# turn, so that both meet the same load on this shared machine, and the
# medians of each and of their per-round ratio.
seconds() { date +%s.%N; }
minus() { awk -v a="$1" -v b="$2" 'BEGIN {print a - b}'; }
median() {
  sort -g | awk '{v[NR] = $1}
    END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'
}
# alternate_rounds ROUNDS LABEL_A COMMAND_A LABEL_B COMMAND_B: prints each
# round and the medians on stderr; the ratio is B's time over A's.
alternate_rounds() {
  local rounds="$1" label_a="$2" command_a="$3" label_b="$4" command_b="$5"
  local all_a="" all_b="" all_ratios="" a b ratio start round
  for round in $(seq "$rounds"); do
    start=$(seconds)
    "$command_a"
    a=$(minus "$(seconds)" "$start")
    start=$(seconds)
    "$command_b"
    b=$(minus "$(seconds)" "$start")
    ratio=$(awk -v a="$a" -v b="$b" 'BEGIN {print b / a}')
    printf 'round %d: %s %.2f s, %s %.2f s: %.2fx\n' "$round" "$label_a" \
      "$a" "$label_b" "$b" "$ratio" >&2
    all_a+="$a"$'\n' all_b+="$b"$'\n' all_ratios+="$ratio"$'\n'
  done
  [ "$rounds" -gt 0 ] || return 0
  printf 'median of %d rounds: %s %.2f s, %s %.2f s, %s / %s %.2f\n' \
    "$rounds" "$label_a" "$(printf '%s' "$all_a" | median)" "$label_b" \
    "$(printf '%s' "$all_b" | median)" "$label_b" "$label_a" \
    "$(printf '%s' "$all_ratios" | median)" >&2
}
