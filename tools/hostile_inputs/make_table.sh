#!/usr/bin/env bash
# Runs every hostile-input case of tools/hostile_inputs/cases.txt against a built `skein` and
# writes the table docs/hostile_input.md (or the second argument; id | class | input | exit | message).
#
#   tools/hostile_inputs/make_table.sh [path/to/skein]      (default: build/app/skein)
#
# Each case runs from the repository root in a fresh scratch folder ($TMP), under a 20 s timeout
# and a 4 GiB address-space limit. The message is the first line of stdout+stderr that contains the
# case's `expect` string (the first line if "-"), with scratch paths shown as $TMP, the repository
# root stripped, and tools/hostile_inputs/cases/ shown as cases/.
#
# Exit status: 0 if every case gave its expected exit code (and its expected message); 1 if any did
# not, or exited 3 (internal error), or died by a signal, or timed out; 2 on a usage error. The table
# is written in every case; the cases that did not behave are marked "open" in it.
set -u -o pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$ROOT" || exit 2
BIN=${1:-build/app/skein}
if [[ ! -x $BIN || -d $BIN ]]; then
  echo "make_table.sh: no executable skein at '$BIN' (build it: cmake --build build --target skein)" >&2
  exit 2
fi
BIN_ABS=$(realpath "$BIN")
C=tools/hostile_inputs/cases
CASES=tools/hostile_inputs/cases.txt
DOC=${2:-docs/hostile_input.md}   # a second argument writes the table elsewhere (ctest does)
TIMEOUT_S=20
MEM_LIMIT_KB=$((4 * 1024 * 1024))
# An ASan build reserves terabytes of shadow address space at start-up, which `ulimit -v` refuses
# on some kernels (CI: "AddressSanitizer failed to allocate 0xdfff0001000 bytes"). There the same
# 4 GiB cap is ASan's own resident-memory limit instead of an address-space limit.
# (ldd's output is captured first: under pipefail, `ldd | grep -q` fails whenever grep exits at the
# first match while ldd is still writing, ldd dies of SIGPIPE, and the ASan build got the ulimit.)
ldd_out=$(ldd "$BIN_ABS" 2>/dev/null || true)
if [[ $ldd_out == *libasan* ]]; then
  MEM_LIMIT_KB=unlimited
  export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}hard_rss_limit_mb=4096"
fi
MSG_MAX=300

TMPROOT=$(mktemp -d "${TMPDIR:-/tmp}/skein_hostile.XXXXXX") || exit 2
trap 'rm -rf "$TMPROOT"' EXIT
mkdir -p "$TMPROOT/bin" "$TMPROOT/cases"
ln -s "$BIN_ABS" "$TMPROOT/bin/skein"

trim() {
  local s=$1
  s=${s#"${s%%[![:space:]]*}"}
  s=${s%"${s##*[![:space:]]}"}
  printf '%s' "$s"
}

# a table cell: inside a code span, '|' escaped, backticks made quotes
cell_code() {
  local s=$1
  s=${s//\`/\'}
  s=${s//|/\\|}
  printf '`%s`' "$s"
}
cell_text() {
  local s=$1
  s=${s//|/\\|}
  printf '%s' "$s"
}

# stdout+stderr of one case, made presentable: valid UTF-8, no CR, paths stripped
clean_log() {
  local log=$1 casetmp=$2
  iconv -f UTF-8 -t UTF-8 -c < "$log" 2>/dev/null | tr -d '\r' | while IFS= read -r line || [[ -n $line ]]; do
    line=${line//"$casetmp"/\$TMP}
    line=${line//"$TMPROOT"/\$TMP}
    line=${line//"$ROOT/$C/"/cases/}
    line=${line//"$C/"/cases/}
    line=${line//"$ROOT/"/}
    line=${line//"$ROOT"/.}
    printf '%s\n' "$line"
  done
}

declare -a ROWS=() OPEN=() NOTED=()
declare -A NOTES=()
# notes first (they may come after their case)
while IFS= read -r raw || [[ -n $raw ]]; do
  [[ $raw == @note* ]] || continue
  IFS='|' read -r f_id f_text <<< "${raw#@note}"
  NOTES[$(trim "$f_id")]=$(trim "${f_text-}")
done < "$CASES"

n=0
n_pass=0
ids=" "

while IFS= read -r raw || [[ -n $raw ]]; do
  [[ -z $(trim "$raw") || $(trim "$raw") == \#* ]] && continue
  [[ $raw == @note* ]] && continue
  IFS='|' read -r f_id f_class f_exit f_expect f_cmd <<< "$raw"
  id=$(trim "$f_id")
  class=$(trim "${f_class-}")
  want=$(trim "${f_exit-}")
  expect=$(trim "${f_expect-}")
  cmd=$(trim "${f_cmd-}")
  if [[ -z $id || -z $cmd || ! $want =~ ^[0-9]+$ ]]; then
    echo "make_table.sh: $CASES: malformed line: $raw" >&2
    exit 2
  fi
  if [[ $ids == *" $id "* ]]; then
    echo "make_table.sh: $CASES: duplicate id '$id'" >&2
    exit 2
  fi
  ids+="$id "
  n=$((n + 1))

  casetmp=$TMPROOT/cases/$id
  mkdir -p "$casetmp"
  log=$casetmp.log
  (
    ulimit -v "$MEM_LIMIT_KB" 2>/dev/null
    export PATH="$TMPROOT/bin:$PATH" C ROOT TMP="$casetmp"
    exec timeout -k 5 "$TIMEOUT_S" bash -c "$cmd"
  ) < /dev/null > "$log" 2>&1
  rc=$?

  cleaned=$(clean_log "$log" "$casetmp")
  if [[ $expect == "-" || -z $expect ]]; then
    msg=$(printf '%s\n' "$cleaned" | grep -m1 -v '^[[:space:]]*$')
    msg_ok=1
  else
    msg=$(printf '%s\n' "$cleaned" | grep -m1 -F -- "$expect")
    msg_ok=1
    if [[ -z $msg ]]; then
      msg_ok=0
      msg=$(printf '%s\n' "$cleaned" | grep -m1 -v '^[[:space:]]*$')
    fi
  fi
  msg=$(trim "$msg")
  [[ -z $msg ]] && msg="(no output)"
  if ((${#msg} > MSG_MAX)); then msg="${msg:0:MSG_MAX} ..."; fi

  problem=""
  exit_shown=$rc
  if ((rc == 124 || (rc == 137 && want != 137))); then
    problem="timed out after ${TIMEOUT_S} s"
    exit_shown="timeout"
  elif ((rc > 128 && rc != 130 && rc != want)); then
    problem="killed by signal $((rc - 128))"
    exit_shown="signal $((rc - 128))"
  elif ((rc == 3)); then
    problem="exit 3: internal error"
  elif ((rc != want)); then
    problem="exit $rc, expected $want"
  elif ((msg_ok == 0)); then
    problem="the message does not contain '$expect'"
  fi
  note=${NOTES[$id]-}
  if [[ -n $problem ]]; then
    OPEN+=("\`$id\`: $problem; message: $(cell_code "$msg")${note:+. $note}")
    echo "FAIL $id: $problem" >&2
    msg_cell="**open** ($problem): $(cell_code "$msg")"
  else
    n_pass=$((n_pass + 1))
    if [[ $class == open* ]]; then
      OPEN+=("\`$id\`: $(cell_text "$class"); message: $(cell_code "$msg")${note:+. $note}")
      msg_cell="**open**: $(cell_code "$msg")"
    else
      msg_cell=$(cell_code "$msg")
      [[ -n $note ]] && NOTED+=("\`$id\`: $note")
    fi
  fi
  shown_cmd=${cmd//\$ROOT\/\$C\//\$ROOT/$C/}
  shown_cmd=${shown_cmd//\$C\//cases/}
  ROWS+=("| $id | $(cell_text "$class") | $(cell_code "$shown_cmd") | $exit_shown | $msg_cell |")
  printf '%-28s exit %-8s %s\n' "$id" "$exit_shown" "${problem:-ok}"
done < "$CASES"

{
  cat <<EOF
# Hostile input: every bad-input class tried, and the message it gets

This table is generated: every row is one case of \`tools/hostile_inputs/cases.txt\` (its input files
are in \`tools/hostile_inputs/cases/\`, shown below as \`cases/\`), run against the built \`skein\`.
Regenerate it after building the CLI, from the repository root:

    tools/hostile_inputs/make_table.sh build/app/skein

The script exits non-zero if any case's exit code differs from the one \`cases.txt\` expects, if any
case exits 3 or dies by a signal or runs past its 20 s timeout, or if the message lacks the string
the case expects. Each case runs from the repository root with a fresh scratch folder (\`\$TMP\`) and
a 4 GiB address-space limit; the message is the first line of stdout and stderr together that
contains the case's expected string, with the repository root stripped from paths. Rows are
reproducible except for timings (the interrupted run's stop time).

The exit-code contract of \`skein\` (app/main.cc):

| exit | meaning |
|---|---|
| 0 | the command ran (for \`run\`/\`compare\`: the simulation finished, whatever its verdict) |
| 1 | \`--strict\` and a success criterion of the scenario failed |
| 2 | bad input: refused before any run; the message names the file (or option), the field path and the value |
| 3 | an unexpected internal error (never the right answer to bad input) |
| 130 | the run was stopped by SIGINT/SIGTERM (its outputs and summary are written) |

$n cases, $n_pass with the expected result. A row marked **open** is a case whose behaviour is not
yet right (listed again at the end).

| id | class | input | exit | message |
|---|---|---|---|---|
EOF
  printf '%s\n' "${ROWS[@]}"
  echo
  if ((${#OPEN[@]} == 0)); then
    echo "## Open cases"
    echo
    echo "None: every case gave its expected exit code and message."
  else
    echo "## Open cases"
    echo
    for o in "${OPEN[@]}"; do echo "- $o"; done
  fi
  if ((${#NOTED[@]} > 0)); then
    echo
    echo "## Notes"
    echo
    for o in "${NOTED[@]}"; do echo "- $o"; done
  fi
} > "$DOC"

echo "$n cases, $n_pass with the expected result; wrote $DOC"
if ((${#OPEN[@]} > 0)); then
  echo "open:" >&2
  for o in "${OPEN[@]}"; do echo "  $o" >&2; done
fi
((n_pass == n)) || exit 1
exit 0
