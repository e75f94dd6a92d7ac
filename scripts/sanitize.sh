#!/usr/bin/env bash
# The whole test suite built with AddressSanitizer + UndefinedBehaviorSanitizer
# (gcc, -DIDENT_SANITIZE=ON) into build-asan; any report fails the run.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${IDENT_ASAN_BUILD_DIR:-$root/build-asan}"
"$root/scripts/install_deps.sh"
# -O2 for speed; Eigen's own asserts on (no NDEBUG: index and size checks
# that ASan cannot see inside fixed-size objects); -g1, line tables only,
# keeps the build at a fraction of the disk that full debug info takes.
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1" \
  -DIDENT_SANITIZE=ON -DIDENT_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" --parallel "$(nproc)"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export LSAN_OPTIONS="suppressions=$root/tests/fuzz/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
ctest --test-dir "$build" --output-on-failure --parallel "$(nproc)" \
  --timeout 900
