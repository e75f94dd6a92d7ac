#!/usr/bin/env bash
# An hour of a 3-joint arm (the UArm II) logged at 10 kHz: 36 million rows,
# about 4.5 GB of CSV, streamed through identify. Prints the wall time, the
# peak memory and the largest error of the base parameters against the
# truth in units of their reported std. Needs ~5 GB in $TMPDIR (removed
# afterwards).   benchmarks/hour_log_10khz.sh [seconds, default 3600]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${IDENT_BUILD_DIR:-$root/build}"
seconds="${1:-3600}"
dir="$(mktemp -d "${TMPDIR:-/tmp}/ident_hour_XXXXXX")"
trap 'rm -rf "$dir"' EXIT
model="$root/datasets/uarm2/model.yaml"
/usr/bin/time -f "write: wall %e s" \
  "$build/benchmarks/long_log_writer" "$model" 10000 "$seconds" 0.01 \
  "$dir/log.csv"
ls -la "$dir/log.csv" >&2
/usr/bin/time -f "identify: wall %e s, peak memory %M KB" \
  "$build/ident/identify" "$dir/log.csv" --model "$model" -o "$dir/out" \
  --method ols
# Errors against the truth, in reported standard deviations.
"$build/ident/robot" "$model" --base --json >"$dir/base.json"
python3 - "$dir/out/report.json" "$dir/base.json" <<'PY'
import json, math, sys
text = open(sys.argv[1]).read()
report = json.loads(text)
nominal = {b["name"]: b["nominal_value"] for b in json.load(open(sys.argv[2]))["base_parameters"]}
z = [abs(b["value"] - nominal[b["name"]]) / b["std"] for b in report["base_parameters"]]
print(f"samples {report['samples']}, relative error {report['relative_error']:.3g}, "
      f"largest |error|/std {max(z):.2f} over {len(z)} base parameters, "
      f"NaN in the report: {'NaN' in text or 'nan' in text}")
PY
