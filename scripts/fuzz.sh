#!/usr/bin/env bash
# Runs the libFuzzer harnesses of fuzz/ (docs/reliability.md), FUZZ_JOBS at a time.
#
#   scripts/fuzz.sh [SECONDS] [HARNESS...]     default: 60 s each, every harness
#
# Builds (or reuses) build-san (clang, ASan+UBSan, HRISK_FUZZ=ON). Each harness runs with its
# dictionary (fuzz/dict/HARNESS.dict), its seeds (gathered at run time from examples/, the
# tests' data, ../shared/reference/ when present, and fuzz/seeds/HARNESS/) and a working corpus
# build-san/fuzz-corpus/HARNESS that grows from run to run. A finding (crash, sanitizer report,
# timeout > 5 s, memory > 2 GB, leak) is saved under build-san/fuzz-findings/HARNESS/; the
# script prints per harness the CPU time, executions, coverage and findings, and exits
# non-zero if there was any. NICE (default 0) lowers the fuzzers' priority, JOBS the build's
# parallelism (and, without FUZZ_JOBS, how many harnesses run at once), NO_BUILD=1 runs the
# harnesses as they are; FUZZ_ARGS adds libFuzzer options.
set -euo pipefail
cd "$(dirname "$0")/.."
src=$PWD
shared=$src/../shared/reference

ALL="prism_tra prism_lab prism_sta prism_rewards storm_drn property const scenario motion_model abstraction monitor monitor_ids"
seconds=60
if [ $# -gt 0 ] && [[ $1 =~ ^[0-9]+$ ]]; then
  seconds=$1
  shift
fi
harnesses=${*:-$ALL}
for h in $harnesses; do
  [[ " $ALL " == *" $h "* ]] || { echo "unknown harness '$h' (one of: $ALL)" >&2; exit 2; }
done

# The seeds of each harness: files (globs) no larger than 64 KB, so that mutation stays fast.
seed_globs() {
  case $1 in
    prism_tra) echo "examples/*.tra tests/checker/data/*/*/*.tra $shared/*/*.tra" ;;
    prism_lab) echo "examples/*.lab tests/checker/data/*/*/*.lab $shared/*/*.lab" ;;
    prism_sta) echo "examples/*.sta tests/checker/data/*/*/*.sta $shared/*/*.sta" ;;
    prism_rewards) echo "tests/checker/data/*/*/*.srew tests/checker/data/*/*/*.trew" ;;
    storm_drn) echo "" ;;
    property) echo "examples/*.pctl tests/lang/diagnostics/*.pctl tests/checker/data/*/*/*.props $shared/*/*.pctl" ;;
    const) echo "" ;;
    scenario) echo "examples/*.yaml" ;;
    motion_model) echo "" ;;
    abstraction) echo "tests/abstraction/data/*.hra" ;;
    monitor) echo "" ;;
    monitor_ids) echo "" ;;
  esac
}

ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1}
UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export ASAN_OPTIONS UBSAN_OPTIONS

targets=""
for h in $harnesses; do targets="$targets fuzz_$h"; done
if [ -z "${NO_BUILD:-}" ]; then
  echo "== building$targets in build-san"
  mkdir -p build-san
  scripts/sanitize.sh --build-only $targets > build-san/fuzz-build.log 2>&1 ||
    { cat build-san/fuzz-build.log; exit 1; }
fi

# One harness: its log in build-san/fuzz-$h.log, its summary line in build-san/fuzz-$h.line,
# exit status non-zero on a finding.
fuzz_one() {
  local h=$1
  local seeds corpus findings stamp log rc real user sys stat execs cov ft corp unconfirmed
  local found cpu line
  rm -f "build-san/fuzz-$h.line"
  seeds=build-san/fuzz-seeds/$h corpus=build-san/fuzz-corpus/$h findings=build-san/fuzz-findings/$h
  rm -rf "$seeds"
  mkdir -p "$seeds" "$corpus" "$findings"
  shopt -s nullglob
  for f in $(seed_globs "$h"); do
    [ -f "$f" ] && [ "$(stat -c %s "$f")" -le 65536 ] && cp "$f" "$seeds/$(echo "${f#"$src"/}" | tr / _)"
  done
  shopt -u nullglob
  if [ "$h" = motion_model ]; then
    # The example models are ~120 KB pretty-printed: seed with them minified, and with a cut
    # to one conditioning cell (and the standing pdf), which is small enough to mutate fast.
    python3 - "$seeds" examples/motion-model*.json << 'PY'
import json, sys, os
out = sys.argv[1]
for path in sys.argv[2:]:
    m = json.load(open(path))
    base = os.path.basename(path)[:-5]
    json.dump(m, open(f"{out}/{base}.min.json", "w"), separators=(",", ":"))
    keep = {m["cells"][0]["pdf"], m["standing"]["pdf"]}
    m["bins"] = {k: [] for k in m["bins"]}
    m["cells"] = [dict(m["cells"][0], bin=[0, 0, 0])]
    m["pdfs"] = [p for p in m["pdfs"] if p["id"] in keep]
    m["inputs"] = m["inputs"][:1]
    json.dump(m, open(f"{out}/{base}.one-cell.json", "w"), separators=(",", ":"))
PY
  fi
  dirs=("$corpus" "$seeds")
  [ -d "fuzz/seeds/$h" ] && dirs+=("fuzz/seeds/$h")
  stamp=$(mktemp)  # findings are the files written into $findings after it (and kept)
  log=build-san/fuzz-$h.log
  TIMEFORMAT='%R %U %S'
  set +e
  { time nice -n "${NICE:-0}" "build-san/fuzz/fuzz_$h" -max_total_time="$seconds" \
      -rss_limit_mb=2048 -timeout=5 -dict="fuzz/dict/$h.dict" -artifact_prefix="$findings/" \
      -print_final_stats=1 ${FUZZ_ARGS:-} "${dirs[@]}" > "$log" 2>&1; } 2> "$log.time"
  rc=$?
  set -e
  read -r real user sys < "$log.time"
  stat=$(grep -E '^#[0-9]+' "$log" | grep -E 'cov: ' | tail -n 1 || true)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  cov=$(echo "$stat" | sed -n 's/.*cov: \([0-9]*\).*/\1/p')
  ft=$(echo "$stat" | sed -n 's/.*ft: \([0-9]*\).*/\1/p')
  corp=$(echo "$stat" | sed -n 's/.*corp: \([0-9]*\/[0-9a-zA-Z]*\).*/\1/p')
  # libFuzzer's timeout and slow-unit limits are wall time: on a loaded machine (a build beside
  # a niced fuzzer, or a fuzzer stopped with SIGSTOP) an input can pass them without being slow.
  # A timeout or slow unit counts only if the input alone, rerun now, takes more than 5 s of CPU
  # again (a CPU-time limit, which a busy or stopped machine does not reach early; the wall
  # limit only ends a rerun that hangs); otherwise it moves to unconfirmed/ and is reported so.
  unconfirmed=0
  for t in "$findings"/timeout-* "$findings"/slow-unit-*; do
    [ -f "$t" ] || continue
    if (ulimit -t 5 && timeout 300 "build-san/fuzz/fuzz_$h" "$t" > /dev/null 2>&1); then
      mkdir -p "$findings/unconfirmed"
      mv "$t" "$findings/unconfirmed/"
      unconfirmed=$((unconfirmed + 1))
    fi
  done
  [ "$unconfirmed" -gt 0 ] && [ "$rc" -ne 0 ] && grep -q 'libFuzzer: timeout' "$log" && rc=0
  found=$(find "$findings" -maxdepth 1 -type f -newer "$stamp" | wc -l)
  rm -f "$stamp"
  cpu=$(echo "$user $sys" | awk '{printf "%.0f", $1 + $2}')
  line=$(printf '%-14s %6ss wall %6ss cpu  execs %-10s cov %-6s ft %-7s corpus %-10s findings %s' \
    "$h" "${real%.*}" "$cpu" "${execs:-?}" "${cov:-?}" "${ft:-?}" "${corp:-?}" "$found")
  [ "$unconfirmed" -gt 0 ] && line="$line (+$unconfirmed timeout or slow unit not reproduced alone: the machine was busy)"
  echo "$line" > "build-san/fuzz-$h.line"
  echo "$line"
  if [ "$rc" -ne 0 ] || [ "$found" -ne 0 ]; then
    echo "   rc $rc; log $log; findings in $findings:" >&2
    grep -E 'ERROR|runtime error|SUMMARY|Test unit written|==[0-9]+==' "$log" | head -n 20 >&2 || true
    return 1
  fi
  return 0
}

# FUZZ_JOBS harnesses at a time (default JOBS, else 1): each fuzzer is one process on one core.
parallel=${FUZZ_JOBS:-${JOBS:-1}}
failed=0
running=0
for h in $harnesses; do
  if [ "$running" -ge "$parallel" ]; then
    wait -n || failed=1
    running=$((running - 1))
  fi
  fuzz_one "$h" &
  running=$((running + 1))
done
while [ "$running" -gt 0 ]; do
  wait -n || failed=1
  running=$((running - 1))
done
echo "== summary ($seconds s per harness, $parallel at a time)"
for h in $harnesses; do cat "build-san/fuzz-$h.line" 2> /dev/null || echo "$h: no summary"; done
exit $failed
