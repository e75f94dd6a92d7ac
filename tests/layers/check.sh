#!/usr/bin/env bash
# The layer check passes on the project's tree and fails, naming the file,
# the line and the rule, on a tree with one include of each wrong kind.
# Usage: tests/layers/check.sh SOURCE_DIR
set -euo pipefail
src="$1"
script="$src/cmake/check_layers.cmake"
cmake -DSOURCE_DIR="$src" -P "$script"

bad="$(mktemp -d)"
trap 'rm -rf "$bad"' EXIT
mkdir -p "$bad/ident/support/internal" "$bad/ident/model" "$bad/cli" "$bad/python"
printf '#pragma once\n\n#include "ident/estimation/identification.h"\n' \
  > "$bad/ident/support/error.h"
printf '#pragma once\n#include "ident/support/internal/quad.h"\n' \
  > "$bad/ident/model/robot_model.h"
printf '#include "python/module.h"\n' > "$bad/cli/robot_main.cc"
printf '// fine: an internal header in a source file\n#include "ident/support/internal/quad.h"\n' \
  > "$bad/ident/model/robot_model.cc"
mkdir -p "$bad/ident/newlayer"
printf '// a folder of no layer\n' > "$bad/ident/newlayer/a.cc"
if out="$(cmake -DSOURCE_DIR="$bad" -P "$script" 2>&1)"; then
  echo "check.sh: expected the layer check to fail on the wrong tree" >&2
  exit 1
fi
expected=(
  'ident/support/error.h:3: includes "ident/estimation/identification.h": ident/support may not include ident/estimation'
  'ident/model/robot_model.h:2: includes "ident/support/internal/quad.h": a public header may not include an internal one'
  'cli/robot_main.cc:1: includes "python/module.h": cli may not include python'
  'ident/newlayer/a.cc: is in no layer'
  'check_layers: 4 include(s) against the layers'
)
for line in "${expected[@]}"; do
  grep -qF "$line" <<<"$out" || {
    echo "check.sh: expected a line with: $line" >&2
    echo "got:" >&2; echo "$out" >&2
    exit 1
  }
done
echo "layer check: passes on $src, refuses each wrong include"
