#!/usr/bin/env bash
# The huge cases of the adversarial suite (issue 13), too big for `cargo test`: 10 MB lines in
# every input kind, a 10^7-row trajectory, a 10^5-state HOA automaton. Each input is generated
# into a scratch directory (nothing is committed), run once under /usr/bin/time -v and a
# timeout, and reported as one table row: input, exit code, first line of the message, peak
# RSS, wall time. A good row exits 0, 1 or 2 with a clear message; 124 is the timeout (a hang
# or a superlinear algorithm), 101 a panic, 137 an out-of-memory kill.
#
# usage: tools/adversarial/huge.sh [TLC_BINARY]     (default: target/release/tlc)
#        TIMEOUT=120 (seconds per case)
set -euo pipefail
cd "$(dirname "$0")/../.."
tlc=$(realpath "${1:-target/release/tlc}")
timeout_s=${TIMEOUT:-120}
[ -x "$tlc" ] || { echo "no binary at $tlc: cargo build --release" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "/usr/bin/time is needed: apt-get install time" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
repo=$(cd "$OLDPWD" && pwd)

mb10=10000000
# --- inputs -------------------------------------------------------------------------------
cp "$repo/fixtures/specs/grid.tl" grid.tl
cp "$repo/fixtures/specs/grid_flat.tl" grid_flat.tl
"$tlc" compile grid.tl -o grid.json
"$tlc" lomap grid.json --task phi2 -o phi2.lomap.json
printf '[q]\nupdates = 2000\nlog_every = 1000\n' > tiny.toml

# spec: a 10 MB comment line; a 10 MB line of one identifier; a sum of 10 MB
{ printf '// '; head -c $mb10 /dev/zero | tr '\0' 'c'; printf '\n'; cat grid.tl; } > comment.tl
{ cat grid.tl; head -c $mb10 /dev/zero | tr '\0' 'z'; printf '\n'; } > ident.tl
awk -v n=2500000 'BEGIN { printf "var x;\npred p = x"; for (i = 0; i < n; i++) printf " + x"; printf " < 1;\ntask main = F p;\n" }' > sum.tl
# CSV: 10^7 rows; one 10 MB row (a number of 10 MB); a 10 MB header
awk 'BEGIN { print "x,y"; for (i = 0; i < 10000000; i++) print (i % 9) "," (int(i / 9) % 9) }' > rows.csv
{ printf 'x,y\n1,'; head -c $mb10 /dev/zero | tr '\0' '7'; printf '\n'; } > wide.csv
{ printf 'x,y'; awk -v n=1000000 'BEGIN { for (i = 0; i < n; i++) printf ",c%06d", i }'; printf '\n1,7'; awk -v n=1000000 'BEGIN { for (i = 0; i < n; i++) printf ",0" }'; printf '\n'; } > header.csv
# artifact: minified to one line; and with a 10 MB source name
python3 - <<'PY'
import json
a = json.load(open("grid.json"))
json.dump(a, open("one-line.json", "w"), separators=(",", ":"))
a["source"]["name"] = "n" * 10_000_000
json.dump(a, open("padded.json", "w"), separators=(",", ":"))
PY
# HOA: a chain of 10^5 states; a 10 MB label (a flat disjunction); a 10 MB comment
awk -v n=100000 'BEGIN {
  printf "HOA: v1\nStates: %d\nStart: 0\nAP: 1 \"a\"\nacc-name: Buchi\nAcceptance: 1 Inf(0)\nproperties: trans-labels explicit-labels state-acc deterministic\n--BODY--\n", n
  for (i = 0; i < n - 1; i++) printf "State: %d\n[0] %d\n[!0] %d\n", i, i + 1, i
  printf "State: %d {0}\n[t] %d\n--END--\n", n - 1, n - 1 }' > chain.hoa
awk -v n=100000 'BEGIN {
  printf "HOA: v1\nStates: %d\nStart: 0\nAP: 1 \"a\"\nacc-name: Buchi\nAcceptance: 1 Inf(0)\nproperties: trans-labels explicit-labels state-acc deterministic\n--BODY--\n", n
  for (i = 0; i < n - 1; i++) printf "State: %d\n[0] %d\n[!0] %d\n", i, i + 1, 0
  printf "State: %d {0}\n[t] %d\n--END--\n", n - 1, n - 1 }' > reset-chain.hoa
{ printf 'HOA: v1\nStates: 1\nStart: 0\nAP: 1 "a"\nAcceptance: 1 Inf(0)\n--BODY--\nState: 0 {0}\n[0'; awk -v n=3300000 'BEGIN { for (i = 0; i < n; i++) printf "|0" }'; printf '] 0\n[!0] 0\n--END--\n'; } > label.hoa
{ printf 'HOA: v1\n/* '; head -c $mb10 /dev/zero | tr '\0' 'c'; printf ' */\nStates: 1\nStart: 0\nAP: 1 "a"\nAcceptance: 1 Inf(0)\n--BODY--\nState: 0 {0}\n[t] 0\n--END--\n'; } > comment.hoa
# Lomap: one line of 10 MB (a proposition name of 10 MB)
python3 - <<'PY'
import json
l = json.load(open("phi2.lomap.json"))
l["name"] = "n" * 10_000_000
json.dump(l, open("long.lomap.json", "w"))
PY
# TOML: a 10 MB comment line; a 10^6-entry array
{ printf '# '; head -c $mb10 /dev/zero | tr '\0' 'c'; printf '\n'; cat tiny.toml; } > comment.toml
{ printf 'policy_hidden = ['; awk -v n=1000000 'BEGIN { for (i = 0; i < n; i++) printf "8, " }'; printf '8]\n'; } > array.toml
cp "$repo/fixtures/specs/particle.tl" particle.tl

# --- runs ---------------------------------------------------------------------------------
rows=()
measure() {
  local label=$1; shift
  local code
  rm -f time.txt
  set +e
  /usr/bin/time -v -o time.txt timeout "$timeout_s" "$tlc" "$@" > stdout.txt 2> stderr.txt
  code=$?
  set -e
  local msg rss wall
  msg=$(grep -m1 -v '^\s*$' stderr.txt || true)
  [ -n "$msg" ] || msg=$(head -c 300 stdout.txt | grep -m1 -v '^\s*$' || true)
  [ "$code" = 124 ] && msg="(timeout after ${timeout_s} s) $msg"
  msg=$(printf '%s' "$msg" | cut -c1-110 | tr '|' '/')
  rss=$(awk -F': ' '/Maximum resident set size/ { printf "%.0f MB", $2 / 1024 }' time.txt)
  wall=$(awk -F': ' '/Elapsed \(wall clock\)/ { print $2 }' time.txt)
  rows+=("| $label | $code | $msg | $rss | $wall |")
  printf '%s\n' "${rows[-1]}" >&2
}
measure "spec: 10 MB comment line (compile)" compile comment.tl -o out.json
measure "spec: 10 MB identifier line (compile)" compile ident.tl -o out.json
measure "spec: sum of 2.5·10⁶ terms, 10 MB (compile)" compile sum.tl -o out.json
measure "CSV: 10⁷ rows, $(du -h rows.csv | cut -f1), flat task (check)" check grid_flat.tl rows.csv
measure "CSV: 10⁷ rows, hierarchical task (check)" check grid.tl rows.csv
head -n 10001 rows.csv > rows4.csv
head -n 20001 rows.csv > rows4x2.csv
measure "CSV: 10⁴ rows, hierarchical task (check)" check grid.tl rows4.csv
measure "CSV: 2·10⁴ rows, hierarchical task (check)" check grid.tl rows4x2.csv
measure "CSV: a 10 MB number (check)" check grid.tl wide.csv
measure "CSV: 10⁶ columns, 8 MB header (check)" check grid.tl header.csv
measure "artifact: one line, minified (stats)" stats one-line.json
measure "artifact: a 10 MB field on one line (stats)" stats padded.json
measure "HOA: chain of 10⁵ states (import)" import chain.hoa -o out.json
measure "HOA: 10⁵ states that reset to 0 (import)" import reset-chain.hoa -o out.json
measure "HOA: a 10 MB label, 3.3·10⁶ disjuncts (import)" import label.hoa -o out.json
measure "HOA: a 10 MB comment (import)" import comment.hoa -o out.json
measure "Lomap: a 10 MB name on one line (import)" import long.lomap.json -o out.json
measure "TOML: a 10 MB comment line (train grid)" train --env grid --fsa grid.json --config comment.toml --out run
measure "TOML: a 10⁶-entry array (train particle)" train --env particle --fsa particle.tl --config array.toml --out run-ppo
measure "CLI: a 120 KB formula argument (compile -e)" compile -e "$(awk 'BEGIN { printf "F a"; for (i = 0; i < 20000; i++) printf " | F a" }')" -o out.json

echo
echo "| input | exit | first line of the message | peak RSS | wall |"
echo "|---|---|---|---|---|"
printf '%s\n' "${rows[@]}"
