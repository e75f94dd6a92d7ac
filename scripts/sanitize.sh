#!/usr/bin/env bash
# The whole test suite built with AddressSanitizer + UndefinedBehaviorSanitizer
# (gcc, -DIDENT_SANITIZE=ON) into build-asan; any report fails the run.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${IDENT_ASAN_BUILD_DIR:-$root/build-asan}"
"$root/scripts/install_deps.sh"
# -O1: the Eigen-heavy units compile in about 60 % of their -O2 time (the
# build is most of this stage) and still run fast enough. Eigen's own
# asserts on (no NDEBUG: index and size checks that ASan cannot see inside
# fixed-size objects); -g1, line tables only, keeps the disk use small.
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DIDENT_SANITIZE=ON -DIDENT_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" --parallel "$(nproc)"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export LSAN_OPTIONS="suppressions=$root/tests/fuzz/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# Left out here, run in the normal build: the statistical studies
# (optimised-versus-random excitation over 100 seeds, the bootstrap's
# spread, consistent fits on noisy logs, the payload, drive-gain and
# closed-loop Monte Carlo runs) repeat code paths that smaller tests of the
# same units cover; the first three took 1 700 of the 2 000 CPU seconds
# this suite spent under the sanitizers. So do the closed-loop CLI's IV and
# DIDIM runs, the PUMA's noise-free closed-loop case (the Panda's stays)
# and the noisy-log z-score study: together 330 of the 1 330 CPU seconds
# left. Also three of the four robust-loss cases (the PUMA's one-sided
# stays), the Stribeck friction curve (the sigmoid one stays), the design's
# same-seed check and the self-collision design study: 340 CPU seconds
# more. And the documented commands over 20 seeds (140 runs of the CLI).
statistical='ThreeTimesBetterThanRandom|BootstrapStdCoversTheErrors'
statistical+='|Consistent\.OnNoisyDataItCostsUnderOnePercent'
statistical+='|NoisyPayload\.|DriveGains\.|TwoLogPayload\.|NoisyClosedLoop\.'
statistical+='|ClosedLoopCli\.IvAndDidim|NoiseFreeClosedLoop\..*puma560'
statistical+='|NoisyLogs\.ErrorsAreWithinTheReportedUncertainty'
statistical+='|ExcitationDesign\.AFloorTheUnconstrainedDesignBreaks'
statistical+='|ExciteCli\.EndsExactlyAtRestAtAnyRate|SelfCollisionDesign\.'
statistical+='|Outliers\..*/panda|Outliers\..*/puma560EitherSign'
statistical+='|FrictionCurves\..*/stribeck|ExcitationDesign\.TheSameSeedGives'
statistical+='|DocumentedCommands\.'
ctest --test-dir "$build" --output-on-failure --parallel "$(nproc)" \
  --timeout 900 -E "$statistical"
