#!/usr/bin/env bash
# End-to-end checks of the helm-bench CLI: a generated run with every output, bad map files
# (recorded and skipped, exit 0 while something ran), bad folders and arguments (clear message,
# non-zero exit), and the move cap. Usage: helm_bench_cli_test.sh BUILD_BIN_DIR
set -u
BIN=$1/helm-bench
HERE=$(cd "$(dirname "$0")" && pwd)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fails=0
pass=0
check() {  # check NAME CONDITION...
  local name=$1
  shift
  if "$@"; then pass=$((pass + 1)); else echo "FAIL: $name" >&2; fails=$((fails + 1)); fi
}
contains() { grep -q -- "$2" "$1"; }

# 1. Generated maps, all outputs.
"$BIN" --generate 2 --seed 3 --planner nearest,greedy --json "$T/s.json" --csv "$T/s.csv" \
  --render "$T/png" >"$T/out.txt" 2>"$T/err.txt"
check "generated run exits 0" test $? -eq 0
check "table shows planners" contains "$T/out.txt" "greedy"
check "table shows published rows" contains "$T/out.txt" "Published"
check "json has planners" contains "$T/s.json" '"planners":\[{"name":"nearest"'
check "json has failures" contains "$T/s.json" '"failures":\[\]'
check "csv has 4 rows + header" test "$(wc -l <"$T/s.csv")" -eq 5
check "one picture per episode" test "$(ls "$T/png" | wc -l)" -eq 4
check "progress line on stderr" contains "$T/err.txt" "\[4/4\]"

# 2. A folder with one good map and four bad ones.
mkdir "$T/maps"
/usr/bin/python3 "$HERE/make_png.py" dare "$T/maps/good.png"
/usr/bin/python3 "$HERE/make_png.py" nomarker "$T/maps/nomarker.png"
/usr/bin/python3 "$HERE/make_png.py" rgb "$T/maps/rgb.png"
/usr/bin/python3 "$HERE/make_png.py" tiny "$T/maps/tiny.png"
echo "not an image" >"$T/maps/text.png"
"$BIN" --maps "$T/maps" --planner nearest --quiet --json "$T/m.json" >"$T/m.txt" 2>"$T/m.err"
check "mixed folder exits 0" test $? -eq 0
check "good map ran" contains "$T/m.txt" "1/1 (100%)"
check "no marker named" contains "$T/m.err" "nomarker.png.*start marker"
check "rgb named" contains "$T/m.err" "rgb.png.*RGB"
check "tiny named" contains "$T/m.err" "tiny.png.*3x3"
check "text named" contains "$T/m.err" "text.png.*not a PNG"
check "failures in json" contains "$T/m.json" '"map":"text.png"'

# 3. Nothing can run.
rm "$T/maps/good.png"
"$BIN" --maps "$T/maps" --planner nearest --quiet >"$T/n.txt" 2>"$T/n.err"
check "only bad maps exits non-zero" test $? -ne 0
check "says nothing ran" contains "$T/n.err" "no episode ran"
mkdir "$T/empty"
"$BIN" --maps "$T/empty" 2>"$T/e.err" >/dev/null
check "empty folder exits non-zero" test $? -ne 0
check "empty folder named" contains "$T/e.err" "holds no .png"
"$BIN" --maps "$T/missing" 2>"$T/x.err" >/dev/null
check "missing folder exits non-zero" test $? -ne 0
check "missing folder named" contains "$T/x.err" "does not exist"

# 4. Bad arguments.
"$BIN" --generate 1 --planner bogus 2>"$T/p.err" >/dev/null
check "unknown planner exits 2" test $? -eq 2
check "unknown planner listed" contains "$T/p.err" "known planners: nearest, greedy, tare_local, optimal.*llm"
"$BIN" --generate zero 2>"$T/g.err" >/dev/null
check "bad integer exits 2" test $? -eq 2
"$BIN" --map "$T/maps/rgb.png" --replay "$T/none.csv" 2>"$T/r.err" >/dev/null
check "replay on a bad map exits non-zero" test $? -ne 0

# 5. The move cap ends an episode as failed and lists it.
"$BIN" --generate 1 --seed 5 --planner nearest --max-moves 3 --quiet >"$T/c.txt" 2>&1
check "capped run exits 0" test $? -eq 0
check "capped episode listed" contains "$T/c.txt" "coverage test not reached within 3 moves"

# 6. helm-episode: one episode with its figures and picture; bad input gives a clear error.
EP=$(dirname "$BIN")/helm-episode
"$EP" --generate 4 --planner nearest --every 50 --render "$T/ep.png" >"$T/ep.txt" 2>&1
check "helm-episode exits 0" test $? -eq 0
check "helm-episode prints the coverage figure" contains "$T/ep.txt" "coverage test (≤ 250 free cells unknown): .* m after"
check "helm-episode writes the picture" test -s "$T/ep.png"
"$EP" --map "$T/maps/text.png" >/dev/null 2>"$T/ep.err"
check "helm-episode bad map exits 1" test $? -eq 1
check "helm-episode bad map named" contains "$T/ep.err" "text.png.*not a PNG"
"$EP" --planner nope >/dev/null 2>"$T/ep2.err"
check "helm-episode bad planner exits 2" test $? -eq 2

# 7. The llm planner (local reasoner) and its options.
TPL="$HERE/../../services/prompt/templates"
"$BIN" --generate 1 --seed 2 --planner llm --template-dir "$TPL" --quiet --json "$T/l.json" \
  >"$T/l.txt" 2>"$T/l.err"
check "llm run exits 0" test $? -eq 0
check "llm table has the model section" contains "$T/l.txt" "Language model (local backend)"
check "llm table has prompt tokens" contains "$T/l.txt" "prompt tokens p50 / max"
check "llm json has its figures" contains "$T/l.json" '"llm_calls":[1-9]'
check "llm json has prompt tokens" contains "$T/l.json" '"prompt_tokens_max":'
"$BIN" --generate 2 --planner llm --template-dir "$TPL" --preference "the bottom-left corner first" \
  --compare-none --quiet --json "$T/lp.json" >"$T/lp.txt" 2>"$T/lp.err"
check "llm with a preference exits 0" test $? -eq 0
check "llm with a preference has its twin" contains "$T/lp.json" '"name":"llm/none"'
check "llm with a preference is measured" contains "$T/lp.json" '"preference_maps":'
check "llm with a preference in the table" contains "$T/lp.txt" "D95 ratio"
"$BIN" --generate 1 --planner llm --template-dir "$T/none" 2>"$T/l2.err" >/dev/null
check "missing templates exit 2" test $? -eq 2
check "missing templates named" contains "$T/l2.err" "$T/none"
"$BIN" --generate 1 --planner llm --template-dir "$TPL" --llm-base-url ftp://x --llm-model m \
  2>"$T/l3.err" >/dev/null
check "bad endpoint URL exits 2" test $? -eq 2
check "bad endpoint URL named" contains "$T/l3.err" "base_url"
"$BIN" --generate 1 --planner llm --template-dir "$TPL" --llm-base-url http://127.0.0.1:1/v1 \
  2>"$T/l4.err" >/dev/null
check "endpoint without model exits 2" test $? -eq 2
check "missing model named" contains "$T/l4.err" "model"

echo "$pass passed, $fails failed"
[ "$fails" -eq 0 ]
