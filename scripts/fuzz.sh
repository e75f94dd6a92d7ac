#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) into build-fuzz and
# runs each for the given number of seconds (default 60) from its seed
# corpus in tests/fuzz/corpus/<target>. New interesting inputs go to
# build-fuzz/corpus/<target> (the seeds stay as they are); a crash leaves
# its input in build-fuzz/findings/<target>/ and the script exits 1.
#   scripts/fuzz.sh [seconds] [target ...]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${IDENT_FUZZ_BUILD_DIR:-$root/build-fuzz}"
seconds="${1:-60}"
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(model_yaml urdf log_csv trajectory_csv coefficients_json log_format
    payload_yaml srdf mesh ros2_bag_mcap ros2_bag_sqlite joint_state_cdr)
fi
"$root/scripts/install_deps.sh"
if ! command -v clang++ >/dev/null ||
    ! dpkg -s libclang-rt-14-dev >/dev/null 2>&1; then
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq \
    --no-install-recommends clang libclang-rt-14-dev
fi
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER=clang++ -DIDENT_FUZZ=ON >/dev/null
cmake --build "$build" --parallel "$(nproc)" \
  --target $(printf '%s_fuzzer ' "${targets[@]}")
export LSAN_OPTIONS="suppressions=$root/tests/fuzz/lsan.supp:print_suppressions=0"
# The readers first look for interrupted commits beside the file they read:
# a folder of their own keeps that scan to the fuzz input.
TMPDIR="$(mktemp -d)"
export TMPDIR
trap 'rm -rf "$TMPDIR"' EXIT
status=0
for target in "${targets[@]}"; do
  corpus="$build/corpus/$target"
  findings="$build/findings/$target"
  mkdir -p "$corpus" "$findings"
  echo "fuzz: $target for ${seconds} s" >&2
  if ! "$build/tests/fuzz/${target}_fuzzer" "$corpus" \
      "$root/tests/fuzz/corpus/$target" -max_total_time="$seconds" \
      -timeout=10 -rss_limit_mb=4096 -max_len=65536 \
      -artifact_prefix="$findings/" -print_final_stats=1 \
      2>"$build/$target.log"; then
    status=1
    echo "fuzz: $target found a problem; see $build/$target.log and $findings" >&2
  fi
  grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb" \
    "$build/$target.log" | sed "s/^/fuzz: $target /" >&2 || true
done
exit "$status"
