#!/usr/bin/env bash
# Installs the toolkit from BUILD into a temporary prefix, builds the
# consumer project against it with find_package(ident), runs it on MODEL and
# checks its line. Usage: tests/consumer/check.sh BUILD MODEL EXPECTED_LINE
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="$1" model="$2" expected="$3"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S "$here" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/build" >/dev/null
line="$("$work/build/consumer" "$model")"
echo "$line"
case "$line" in
  "$expected"*) ;;
  *) echo "check.sh: expected a line starting \"$expected\", got \"$line\"" >&2
     exit 1 ;;
esac
