#!/usr/bin/env bash
# Writes the `--help` blocks of docs/cli/<subcommand>.md from the vbc binary, or checks them.
#
#   scripts/make-cli-docs.sh [--check] [VBC]     VBC: the binary (default: build/bin/vbc)
#
# docs/cli/<name>.md documents `vbc <name>` and its subcommands. Its help blocks lie between
# the lines `<!-- help:begin -->` and `<!-- help:end -->`, one block per command, in the order
# `vbc <name>` first, then each subcommand as `vbc <name> --help` lists it. The binary runs as
# `vbc` (argv[0]) and the repository's absolute path is written `<repo>`, so the pages do not
# depend on where the clone or the build lives.
#
# Without --check the blocks are rewritten (a missing page is created with its blocks only).
# With --check nothing is written; the exit code is 1 when a page is missing, stale or has the
# wrong number of blocks (each such page is named, with a diff), 2 for a bad command line.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
root_physical="$(cd "$root" && pwd -P)"
begin='<!-- help:begin -->'
end='<!-- help:end -->'

check=0
bin=""
for arg in "$@"; do
  case "$arg" in
    --check) check=1 ;;
    -h | --help)
      sed -n '2,14s/^# \{0,1\}//p' "${BASH_SOURCE[0]}"
      exit 0
      ;;
    -*)
      echo "make-cli-docs: unknown option '$arg' (expected --check or the binary)" >&2
      exit 2
      ;;
    *)
      if [[ -n "$bin" ]]; then
        echo "make-cli-docs: one binary only (got '$bin' and '$arg')" >&2
        exit 2
      fi
      bin="$arg"
      ;;
  esac
done
[[ -n "$bin" ]] || bin="$root/build/bin/vbc"
[[ "$bin" == /* ]] || bin="$PWD/$bin"
if [[ ! -x "$bin" || -d "$bin" ]]; then
  echo "make-cli-docs: '$bin' is not an executable (build vbc first, or give its path)" >&2
  exit 2
fi

# The help text of `vbc WORDS... --help`, as the pages show it.
help_text() {
  local text
  # VBC_ASSETS pins the defaults shown to the clone's assets, wherever the binary was built.
  if ! text="$(cd "$root" && VBC_ASSETS="$root/assets" LC_ALL=C exec -a vbc "$bin" "$@" --help 2>&1)"; then
    echo "make-cli-docs: 'vbc $* --help' failed:" >&2
    printf '%s\n' "$text" >&2
    return 1
  fi
  text="${text//"$root_physical"/<repo>}"
  [[ "$root" == "$root_physical" ]] || text="${text//"$root"/<repo>}"
  printf '%s\n' "$text"
}

# The subcommands a help text lists (the names under "Subcommands:").
subcommands_of() {
  awk '/^Subcommands:$/ { on = 1; next }
       on && /^$/ { on = 0 }
       on && /^  [A-Za-z0-9][A-Za-z0-9_-]*( |$)/ { print $1 }'
}

# Every command of a page: `vbc WORDS...` and, depth first, its subcommands (one per line).
commands_of() {
  local subs sub
  subs="$(help_text "$@" | subcommands_of)" || return 1
  printf '%s\n' "$*"
  for sub in $subs; do
    commands_of "$@" "$sub" || return 1
  done
}

# The block of one command, markers excluded.
block_of() {
  local text
  text="$(help_text "$@")" || return 1
  printf '%s\n' '```text' "\$ vbc $* --help" "$text" '```'
}

# Writes to stdout the page `file` (named `page` in messages) with its blocks replaced by those of `commands` (an array
# name); fails naming the page when its markers do not pair up or do not match the commands.
render_page() {
  local file="$1" page="$2"
  local -n cmds="$3"
  local -a lines
  mapfile -t lines <"$file"
  local i=0 n=${#lines[@]} k=0
  while ((i < n)); do
    local line="${lines[i]}"
    if [[ "$line" == "$end" ]]; then
      echo "make-cli-docs: $page:$((i + 1)): '$end' without '$begin'" >&2
      return 1
    fi
    printf '%s\n' "$line"
    i=$((i + 1))
    [[ "$line" == "$begin" ]] || continue
    local start=$i
    while ((i < n)) && [[ "${lines[i]}" != "$end" ]]; do
      if [[ "${lines[i]}" == "$begin" ]]; then
        echo "make-cli-docs: $page:$((i + 1)): '$begin' inside the block opened at line $start" >&2
        return 1
      fi
      i=$((i + 1))
    done
    if ((i == n)); then
      echo "make-cli-docs: $page:$start: '$begin' without '$end'" >&2
      return 1
    fi
    if ((k < ${#cmds[@]})); then
      # shellcheck disable=SC2086  # the words of the command
      block_of ${cmds[k]} || return 1
    fi
    printf '%s\n' "$end"
    i=$((i + 1))
    k=$((k + 1))
  done
  if ((k != ${#cmds[@]})); then
    local list
    # shellcheck disable=SC2016  # backquotes are Markdown here
    list="$(printf '`vbc %s`, ' "${cmds[@]}")"
    echo "make-cli-docs: $page has $k help blocks, but vbc has ${#cmds[@]} commands for it" \
      "(${list%, }): give it one '$begin' ... '$end' pair per command, in that order" >&2
    return 1
  fi
}

# A page for a subcommand that has none: a title, the summary line and the blocks.
stub_page() {
  local name="$1"
  local -n cmds="$2"
  local c summary
  summary="$(help_text "$name")" || return 1
  # shellcheck disable=SC2016
  printf '# `vbc %s`\n\n%s\n' "$name" "${summary%%$'\n'*}"
  for c in "${cmds[@]}"; do
    # shellcheck disable=SC2016
    printf '\n## `vbc %s`\n\n%s\n' "$c" "$begin"
    # shellcheck disable=SC2086
    block_of $c || return 1
    printf '%s\n' "$end"
  done
}

top="$(help_text)"
mapfile -t names < <(printf '%s\n' "$top" | subcommands_of)
if ((${#names[@]} == 0)); then
  echo "make-cli-docs: '$bin --help' lists no subcommands" >&2
  exit 1
fi

((check)) || mkdir -p "$root/docs/cli"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
failed=()
for name in "${names[@]}"; do
  page="docs/cli/$name.md"
  file="$root/$page"
  if ! list="$(commands_of "$name")"; then
    failed+=("$page")
    continue
  fi
  # shellcheck disable=SC2034  # read through a nameref
  mapfile -t commands <<<"$list"
  new="$tmp/$name.md"
  if [[ ! -f "$file" ]]; then
    if ((check)); then
      echo "make-cli-docs: $page is missing (\`vbc $name\` has no page); run scripts/make-cli-docs.sh" >&2
      failed+=("$page")
      continue
    fi
    if ! stub_page "$name" commands >"$new"; then
      failed+=("$page")
      continue
    fi
  elif ! render_page "$file" "$page" commands >"$new"; then
    failed+=("$page")
    continue
  fi
  if [[ -f "$file" ]] && cmp -s "$new" "$file"; then
    continue
  fi
  if ((check)); then
    echo "make-cli-docs: $page differs from the --help of $bin; run scripts/make-cli-docs.sh $bin" >&2
    diff -u --label "$page" --label "$page (from --help)" "$file" "$new" >&2 || true
    failed+=("$page")
  else
    # Whole or not at all: a temporary beside the page, renamed over it.
    cp "$new" "$file.tmp-$$"
    mv "$file.tmp-$$" "$file"
    echo "make-cli-docs: wrote $page"
  fi
done

# A page for a subcommand that no longer exists.
for file in "$root"/docs/cli/*.md; do
  [[ -e "$file" ]] || continue
  name="$(basename "$file" .md)"
  if [[ " ${names[*]} " != *" $name "* ]]; then
    echo "make-cli-docs: docs/cli/$name.md documents \`vbc $name\`, which $bin does not have" >&2
    ((check)) && failed+=("docs/cli/$name.md")
  fi
done

if ((${#failed[@]})); then
  echo "make-cli-docs: ${#failed[@]} page(s) to fix: ${failed[*]}" >&2
  exit 1
fi
((check)) && echo "make-cli-docs: docs/cli/*.md match the --help of $bin"
exit 0
