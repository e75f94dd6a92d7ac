#!/usr/bin/env bash
# Runs every ```sh and ```python block of README.md and docs/*.md as
# written, file by file in order (a block may use what an earlier one
# wrote), in a scratch copy of the layout: datasets/ (copied), build/ (the
# real one) and ../shared/ beside it. The executables of build/ident are on
# PATH and the Python module on PYTHONPATH; every command of identify,
# excite, simulate and robot also runs through the module, which must give
# what the CLI gave. A ```output block after a block lists lines its output
# must hold, each number to half a unit of its last printed digit
# (scripts/doc_output_check.py). Blocks that call ./scripts/
# (the two set-up commands) are left out: CI runs them itself.
# Usage: scripts/check_docs.sh [BUILD]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="$(cd "${1:-${IDENT_BUILD_DIR:-$root/build}}" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
python="$(command -v /usr/bin/python3 || command -v python3)"

# Each executable is shimmed: after it, the same command line runs through
# the Python module, whose report, JSON and files must be the CLI's
# (python/tests/cli_through_module.py).
mkdir -p "$work/shim"
for program in identify excite simulate robot; do
  cat > "$work/shim/$program" <<EOF
#!/usr/bin/env bash
printed="\$(mktemp)"
trap 'rm -f "\$printed"' EXIT
"$build/ident/$program" "\$@" > "\$printed" || { code=\$?; cat "\$printed"; exit \$code; }
cat "\$printed"
for word in "\$@"; do case "\$word" in -h|--help) exit 0 ;; esac; done
"$python" "$root/python/tests/cli_through_module.py" $program \\
  "$build/ident/$program" "\$printed" "\$@"
EOF
  chmod +x "$work/shim/$program"
done

failures=0
for doc in "$root/README.md" "$root"/docs/*.md; do
  name="${doc#"$root"/}"
  scratch="$work/$(basename "$doc" .md)/repo"
  mkdir -p "$scratch"
  cp -r "$root/datasets" "$scratch/datasets"
  ln -s "$build" "$scratch/build"
  ln -s "$root/../shared" "$scratch/../shared"
  # Blocks as files: block_N.sh or block_N.py, with the line they start on.
  awk -v dir="$work/blocks" -v base="$(basename "$doc" .md)" '
    BEGIN { system("mkdir -p " dir) }
    /^```(sh|python)[[:space:]]*$/ && !inside {
      inside = 1; n++; ext = ($0 ~ /python/) ? "py" : "sh";
      file = sprintf("%s/%s_%02d.%s", dir, base, n, ext);
      printf "" > file; print NR > (file ".line"); last = file; next
    }
    /^```output[[:space:]]*$/ && !inside && last != "" {
      inside = 1; file = last ".out"; printf "" > file; next
    }
    /^```/ && inside { inside = 0; close(file); next }
    inside { print >> file }
  ' "$doc"
  for block in $(ls "$work/blocks/$(basename "$doc" .md)"_[0-9][0-9].* \
                   2>/dev/null | grep -v '\.line$\|\.out$' | sort); do
    line="$(cat "$block.line")"
    if grep -q '\./scripts/' "$block"; then continue; fi
    echo "check_docs: $name:$line" >&2
    if [[ "$block" == *.sh ]]; then
      run=(bash -euo pipefail "$block")
    else
      run=("$python" "$block")
    fi
    if ! (cd "$scratch" &&
          PATH="$work/shim:$build/ident:$PATH" PYTHONPATH="$build/python" \
          "${run[@]}" >"$work/out.txt" 2>&1); then
      echo "check_docs: $name:$line: the block failed; its last output:" >&2
      tail -n 15 "$work/out.txt" >&2
      failures=$((failures + 1))
    elif [ -f "$block.out" ] &&
         ! "$python" "$root/scripts/doc_output_check.py" "$block.out" \
           "$work/out.txt" >"$work/check.txt"; then
      echo "check_docs: $name:$line: the block's \`\`\`output is not what" \
        "it printed:" >&2
      cat "$work/check.txt" >&2
      failures=$((failures + 1))
    fi
  done
done
if [ "$failures" -gt 0 ]; then
  echo "check_docs: $failures block(s) failed" >&2
  exit 1
fi
echo "check_docs: every block ran" >&2
