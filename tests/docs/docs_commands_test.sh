#!/usr/bin/env bash
# Every vbc command written in README.md and docs/*.md exists, with the options written beside it.
# Looks at code only (inline `code` and fenced blocks, continuation lines joined): each "vbc WORD
# [WORD]" must be a command or subcommand of the binary, and each -x/--option that follows it on
# the same command line must appear in that command's --help. docs/cli.md is left out (generated).
#   tests/docs/docs_commands_test.sh [VBC]     (default: build/vbc)
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
vbc=$(realpath "${1:-$repo/build/vbc}")
cd "$repo"

# Every command and its --help, read once ("" = vbc itself).
declare -A is_command help_text
help_text[" "]=$("$vbc" --help)
while IFS= read -r cmd; do
  is_command["$cmd"]=1
  # shellcheck disable=SC2086  # cmd is a list of words
  help_text[" $cmd"]=$("$vbc" $cmd --help)
done < <(scripts/cli-reference --vbc "$vbc" --list)

# Code of a markdown file, one piece a line as "LINE<TAB>code": fenced blocks line by line (a line
# ending in a backslash joined with the next, shell comments cut off), inline `code` spans elsewhere.
code_of() {
  awk '
    /^ *```/ { fenced = !fenced; joined = ""; next }
    fenced {
      line = $0
      sub(/(^| )#.*$/, "", line)   # shell comments are prose
      if (joined == "") start = NR
      if (line ~ /\\$/) { joined = joined substr(line, 1, length(line) - 1) " "; next }
      print start "\t" joined line; joined = ""; next
    }
    {
      n = split($0, parts, "`")
      for (i = 2; i <= n; i += 2) print NR "\t" parts[i]
    }' "$1"
}

problems=0
checked=0
for file in README.md docs/*.md; do
  [[ "$file" == docs/cli.md ]] && continue
  while IFS=$'\t' read -r line code; do
    # Each "vbc" word (after a space, slash, quote or the start) that a command word follows.
    rest=$code
    while [[ "$rest" =~ (^|[[:space:]/\"\(\$])vbc[[:space:]]+(.*)$ ]]; do
      rest=${BASH_REMATCH[2]}
      read -r -a words <<<"${rest%%[;|&#)]*}"
      # Global options before the subcommand.
      i=0
      while [[ ${words[i]:-} == --threads || ${words[i]:-} == --log-level ]]; do i=$((i + 2)); done
      cmd=""
      while [[ $i -lt ${#words[@]} && ${words[i]} =~ ^[a-z][a-z-]*$ && -n "${is_command["${cmd:+$cmd }${words[i]}"]:-}" ]]; do
        cmd="${cmd:+$cmd }${words[i]}"
        i=$((i + 1))
      done
      if [[ -z "$cmd" && $i -lt ${#words[@]} && ${words[i]} =~ ^[a-z][a-z-]*$ ]]; then
        # "vbc WORD": prose like "vbc JSON" starts with an upper-case letter or a dot; a lower-case
        # word right after vbc in code is meant as a command.
        echo "$file:$line: 'vbc ${words[i]}' is not a vbc command (in: $code)"
        problems=1
        continue
      fi
      if [[ -n "$cmd" && $i -lt ${#words[@]} && ${words[i]} =~ ^[a-z][a-z]*$ ]] &&
         [[ "${help_text[" $cmd"]}" == *$'\nSubcommands:\n'* ]]; then
        echo "$file:$line: 'vbc $cmd ${words[i]}': '$cmd' has no subcommand '${words[i]}' (in: $code)"
        problems=1
        continue
      fi
      checked=$((checked + 1))
      # Options written after the command.
      for ((; i < ${#words[@]}; i++)); do
        word=${words[i]#[}
        [[ "$word" =~ ^(-[a-zA-Z]|--[a-z][a-z0-9-]*)(=.*)?$ ]] || continue
        option=${BASH_REMATCH[1]}
        pattern="(^|[ ,])$option([ ,={]|\$)"
        if ! grep -qE -- "$pattern" <<<"${help_text[" $cmd"]}"; then
          echo "$file:$line: 'vbc${cmd:+ $cmd}' has no option '$option' (in: $code)"
          problems=1
        fi
      done
    done
  done < <(code_of "$file")
done

if [[ $problems == 1 ]]; then
  echo "docs_commands_test: commands or options in the docs that vbc does not have (see above)" >&2
  exit 1
fi
echo "docs_commands_test: $checked vbc command lines in README.md and docs/ checked"
