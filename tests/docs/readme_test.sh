#!/usr/bin/env bash
# Runs the README tutorial as written: every ```sh block that follows a "<!-- tutorial -->" line,
# in order, as one bash script with `set -euo pipefail`, from the repository root (as the README
# says), with WORK set to a fresh temporary folder (removed afterwards unless KEEP=1). Prints the
# time of each block, and checks that the tutorial's video and metrics were written.
#   tests/docs/readme_test.sh [VBC]     (default: build/vbc; its folder goes first on the PATH)
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
vbc=$(realpath "${1:-$repo/build/vbc}")
work=$(mktemp -d "${TMPDIR:-/tmp}/vbc-readme-test.XXXXXX")
if [[ "${KEEP:-0}" != 1 ]]; then trap 'rm -rf "$work"' EXIT; fi

# The tutorial blocks, each preceded by a line that prints its number and README line, and
# followed by one that prints its time.
script="$work/tutorial.sh"
awk '
  /^<!-- tutorial -->$/ { marked = 1; next }
  marked && /^```sh$/ { in_block = 1; marked = 0; n++
    printf "echo \"== tutorial block %d (README.md line %d)\"; block_start=$(date +%%s.%%N)\n", n, NR + 1
    next }
  in_block && /^```$/ { in_block = 0
    print "echo \"== block " n ": $(awk -v a=\"$block_start\" -v b=\"$(date +%s.%N)\" \"BEGIN {printf \\\"%.1f\\\", b - a}\") s\""
    next }
  in_block { print; next }
  marked && !/^$/ { marked = 0 }
  END { if (n == 0) { print "no tutorial blocks" > "/dev/stderr"; exit 1 } }
' "$repo/README.md" >"$script.body"
{
  echo "set -euo pipefail"
  cat "$script.body"
} >"$script"
echo "readme_test: $(grep -c '^echo "== tutorial block' "$script") tutorial blocks, WORK=$work"

export WORK="$work/tutorial"
PATH="$(dirname "$vbc"):$PATH"
export PATH
start=$(date +%s)
(cd "$repo" && bash "$script")
echo "readme_test: the tutorial took $(($(date +%s) - start)) s"

for f in full/video.mp4 eval/summary.json; do
  if [[ ! -s "$WORK/$f" ]]; then
    echo "readme_test: the tutorial did not write $f" >&2
    exit 1
  fi
done
echo "readme_test: ok"
