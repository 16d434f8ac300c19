#!/usr/bin/env bash
# docs/cli.md is what scripts/cli-reference writes from the current binary (else: the diff, and
# how to regenerate), and every command's --help is complete (a description line, help text on
# every option, positional and subcommand).
#   tests/docs/cli_reference_test.sh [VBC]     (default: build/vbc)
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
vbc=$(realpath "${1:-$repo/build/vbc}")
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT

"$repo/scripts/cli-reference" --vbc "$vbc" -o "$tmp" >/dev/null
if ! diff -u "$repo/docs/cli.md" "$tmp"; then
  echo "cli_reference_test: docs/cli.md is stale; regenerate it with scripts/cli-reference" >&2
  exit 1
fi
"$repo/scripts/cli-reference" --vbc "$vbc" --check
