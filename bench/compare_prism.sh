#!/usr/bin/env bash
# hrisk against PRISM's explicit engine on the same files, paired and repeated.
#
#   bench/compare_prism.sh [PRISM_BINARY]
#
# PRISM is not a dependency of hrisk: give the path of a PRISM binary as the argument or in
# $PRISM (PRISM's own notes: ../shared/PRISM-AS-ORACLE.md); without one the script says so and
# exits 0. It writes random DTMCs of 10^4 .. 10^7 transitions (10 per state, 1 % "bad", 5 %
# "goal") with hrisk_generate_dtmc and, for each of them and for the six shared reference
# models, runs both tools R times, alternating which goes first, recording for every run the
# whole process's wall time and peak RSS (/usr/bin/time), each tool's own model-checking time
# per property (PRISM's "Time for model checking", hrisk's --json time_ms), the value, the
# method PRISM's log names and hrisk's certified error bound, and the 1-minute load average
# before and after the run. Random models: `P=? [ F<=100 "bad" ]` alone (the whole-process
# comparison of issue 13), then the file `P=? [ F<=100 "bad" ]`, `P=? [ F "bad" ]`,
# `P=? [ !"bad" U "goal" ]`; reference models: their .pctl file. PRISM runs with its defaults
# (explicit engine, epsilon 1e-6 relative), hrisk with its (certified absolute 1e-10).
#
# Environment: PRISM (binary), BUILD_DIR (hrisk build, default build/), R (repetitions,
# default 3), OUT (work folder and CSV, default /tmp/hrisk-vs-prism), SIZES (transitions,
# default "1e4 1e5 1e6 1e7"), REFERENCE (default ../shared/reference beside the repo),
# PRISM_JAVAMAXMEM (default 8g), OMP_NUM_THREADS (hrisk's threads; unset = all cores).
# Output: $OUT/runs.csv (one row per run and property), $OUT/summary.csv and a table of
# medians and ratios (PRISM / hrisk: above 1 means hrisk is faster or smaller).
# SUMMARY_ONLY=1 prints the tables of an existing $OUT/runs.csv without running anything.
set -euo pipefail

prism=${1:-${PRISM:-}}
summary_only=${SUMMARY_ONLY:-0}
if [ "$summary_only" = 0 ] && { [ -z "$prism" ] || [ ! -x "$prism" ]; }; then
  echo "compare_prism.sh: no PRISM binary (give its path as the argument or in \$PRISM); nothing to compare."
  exit 0
fi
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD_DIR:-$repo/build}
hrisk=$build/cli/hrisk
generate=$build/bench/hrisk_generate_dtmc
reps=${R:-3}
out=${OUT:-/tmp/hrisk-vs-prism}
sizes=${SIZES:-1e4 1e5 1e6 1e7}
reference=${REFERENCE:-$repo/../shared/reference}
export PRISM_JAVAMAXMEM=${PRISM_JAVAMAXMEM:-8g}
runs=$out/runs.csv
if [ "$summary_only" = 0 ]; then
for tool in "$hrisk" "$generate" /usr/bin/time; do
  [ -x "$tool" ] || { echo "compare_prism.sh: $tool is missing (build hrisk first)" >&2; exit 1; }
done
mkdir -p "$out/models" "$out/logs"
echo "model,transitions,config,tool,rep,order,index,property,value,check_s,method,error_bound,construction_s,wall_s,rss_kb,load_before,load_after" > "$runs"

load1() { cut -d' ' -f1 /proc/loadavg; }

# run_pair MODEL TRANSITIONS CONFIG PROPS_FILE TRA LAB [STA]
run_pair() {
  local model=$1 transitions=$2 config=$3 props=$4 tra=$5 lab=$6 sta=${7:-}
  local prism_args=(-importtrans "$tra" -importlabels "$lab")
  [ -n "$sta" ] && prism_args+=(-importstates "$sta")
  prism_args+=(-dtmc -explicit "$props")
  local rep tool order
  for ((rep = 1; rep <= reps; rep++)); do
    # Alternate which tool goes first, so that a drift in the load hits both alike.
    if ((rep % 2 == 1)); then order="prism hrisk"; else order="hrisk prism"; fi
    local position=0
    for tool in $order; do
      position=$((position + 1))
      local log=$out/logs/$model.$config.$tool.$rep
      local before after
      before=$(load1)
      if [ "$tool" = prism ]; then
        /usr/bin/time -f '%e %M' -o "$log.time" "$prism" "${prism_args[@]}" > "$log.out" 2>&1 || true
      else
        /usr/bin/time -f '%e %M' -o "$log.time" "$hrisk" check "$tra" --props "$props" --json \
          > "$log.out" 2> "$log.err" || true
      fi
      after=$(load1)
      python3 - "$tool" "$log" "$model" "$transitions" "$config" "$rep" "$position" "$before" "$after" >> "$runs" <<'PY'
import json, re, sys
tool, log, model, transitions, config, rep, position, before, after = sys.argv[1:]
wall, rss = open(log + ".time").read().split()[-2:]
rows = []
text = open(log + ".out").read()
if tool == "prism":
    construction = ""
    m = re.search(r"Time for model construction: ([0-9.eE+-]+) seconds", text)
    if m: construction = m.group(1)
    blocks = re.split(r"\nModel checking: ", text)[1:]
    for i, block in enumerate(blocks, 1):
        prop = block.split("\n", 1)[0].strip()
        t = re.search(r"Time for model checking: ([0-9.eE+-]+) seconds", block)
        v = re.search(r"\nResult: (\S+)", block)
        methods = re.findall(r"\(with ([A-Za-z-]+)\)", block)
        rows.append([i, prop, v.group(1) if v else "ERROR", t.group(1) if t else "",
                     methods[0] if methods else "", "", construction])
else:
    try:
        doc = json.loads(text)
        for r in doc["results"]:
            value = r.get("value")
            if isinstance(value, bool): value = str(value).lower()
            rows.append([r["index"], r["property"], value, r["time_ms"] / 1000.0,
                         r.get("method", ""), r.get("error_bound", ""), ""])
    except (ValueError, KeyError):
        rows.append([0, "", "ERROR", "", "", "", ""])
for r in rows:
    prop = '"' + str(r[1]).replace('"', '""') + '"'
    print(",".join(str(x) for x in [model, transitions, config, tool, rep, position, r[0], prop,
                                     r[2], r[3], r[4], r[5], r[6], wall, rss, before, after]))
PY
    done
  done
}

cat > "$out/models/bounded.pctl" <<'EOF'
P=? [ F<=100 "bad" ]
EOF
cat > "$out/models/random.pctl" <<'EOF'
P=? [ F<=100 "bad" ]
P=? [ F "bad" ]
P=? [ !"bad" U "goal" ]
EOF

echo "machine: $(nproc) cores, $(grep MemTotal /proc/meminfo | tr -s ' '), load now $(load1)"
for size in $sizes; do
  transitions=$(python3 -c "print(int(float('$size')))")
  states=$((transitions / 10))
  stem=r$size
  if [ ! -f "$out/models/$stem.tra" ]; then
    "$generate" "$out/models" "$stem" "$states" 10 0.01 1 0.05
  fi
  tra=$out/models/$stem.tra
  lab=$out/models/$stem.lab
  echo "random $stem: $states states, $transitions transitions"
  run_pair "$stem" "$transitions" bounded "$out/models/bounded.pctl" "$tra" "$lab"
  run_pair "$stem" "$transitions" file "$out/models/random.pctl" "$tra" "$lab"
done
if [ -d "$reference" ]; then
  for dir in "$reference"/*/; do
    name=$(basename "$dir")
    [ -f "$dir/$name.tra" ] || continue
    transitions=$(sed -n '2p' "$dir/$name.tra" | cut -d' ' -f2)
    echo "reference $name: $transitions transitions"
    run_pair "$name" "$transitions" file "$dir/$name.pctl" "$dir/$name.tra" "$dir/$name.lab" \
      "$dir/$name.sta"
  done
else
  echo "no reference models at $reference"
fi
fi  # summary_only

python3 - "$runs" "$out/summary.csv" <<'PY'
import csv, statistics, sys
from collections import defaultdict
rows = list(csv.DictReader(open(sys.argv[1])))
def med(xs):
    xs = [float(x) for x in xs if x not in ("", None)]
    return statistics.median(xs) if xs else float("nan")
def num(v):
    try: return float(v)
    except (TypeError, ValueError): return None
def ratio(a, b):
    return a / b if a == a and b == b and a > 0 and b > 0 else float("nan")
def fmt(x, spec):
    return "—" if x is None or x != x else format(x, spec)
proc = defaultdict(lambda: defaultdict(list))   # (model, config) -> (tool, what) -> values
check = defaultdict(lambda: defaultdict(list))  # (model, config, index) -> tool -> seconds
info, order = {}, []
for r in rows:
    key = (r["model"], r["config"])
    if key not in proc: order.append(key)
    if r["index"] in ("0", "1"):  # one row per run carries the whole process's figures
        proc[key][(r["tool"], "wall")].append(r["wall_s"])
        proc[key][(r["tool"], "rss")].append(r["rss_kb"])
        proc[key][("load", "")] += [r["load_before"], r["load_after"]]
    pk = key + (r["index"],)
    check[pk][r["tool"]].append(r["check_s"])
    i = info.setdefault(pk, {"property": r["property"], "transitions": r["transitions"]})
    i[r["tool"] + "_value"] = r["value"]
    if r["method"]: i[r["tool"] + "_method"] = r["method"]
    if r["error_bound"]: i["error_bound"] = r["error_bound"]
def process(key):
    p = proc[key]
    loads = [float(x) for x in p[("load", "")]]
    return (med(p[("prism", "wall")]), med(p[("hrisk", "wall")]), med(p[("prism", "rss")]) / 1024,
            med(p[("hrisk", "rss")]) / 1024, min(loads), max(loads))
def diff(i):
    a, b = num(i.get("prism_value")), num(i.get("hrisk_value"))
    if a is not None and b is not None: return abs(a - b)
    return 0.0 if i.get("prism_value") == i.get("hrisk_value") else None
out = csv.writer(open(sys.argv[2], "w", newline=""))
out.writerow(["model", "transitions", "config", "index", "property", "prism_check_s", "hrisk_check_s",
              "check_ratio", "prism_method", "hrisk_method", "hrisk_error_bound", "abs_diff",
              "prism_wall_s", "hrisk_wall_s", "wall_ratio", "prism_rss_mib", "hrisk_rss_mib",
              "rss_ratio", "load_min", "load_max"])
random_rows, reference = [], defaultdict(list)
for key in order:
    pw, hw, pr, hr, lmin, lmax = process(key)
    for pk in sorted((k for k in check if k[:2] == key), key=lambda k: int(k[2])):
        i = info[pk]
        pc, hc = med(check[pk]["prism"]), med(check[pk]["hrisk"])
        d = diff(i)
        out.writerow([key[0], i["transitions"], key[1], pk[2], i["property"], pc, hc, ratio(pc, hc),
                      i.get("prism_method", ""), i.get("hrisk_method", ""), i.get("error_bound", ""),
                      "" if d is None else d, pw, hw, ratio(pw, hw), pr, hr, ratio(pr, hr), lmin, lmax])
        if key[0].startswith("r1e"): random_rows.append((key, i, pc, hc, d))
        elif key[1] == "file": reference[key].append((i, pc, hc, d))
print()
print("Random models, each tool's model-checking time per property (median of the runs; run")
print("bounded: the property alone, file: the three properties in one process):")
print()
print("| model | transitions | run | property | PRISM s | hrisk s | PRISM/hrisk | PRISM method | hrisk method | hrisk certified error | abs diff |")
print("|---|---:|---|---|---:|---:|---:|---|---|---:|---:|")
for key, i, pc, hc, d in random_rows:
    print(f"| {key[0]} | {i['transitions']} | {key[1]} | `{i['property']}` | {fmt(pc, '.3f')} | {fmt(hc, '.4f')} | "
          f"{fmt(ratio(pc, hc), '.1f')} | {i.get('prism_method', '')} | {i.get('hrisk_method', '')} | "
          f"{fmt(num(i.get('error_bound')), '.1e')} | {fmt(d, '.1e')} |")
print()
print("Reference models, the whole .pctl file (sum of the per-property medians):")
print()
print("| model | transitions | properties | PRISM s | hrisk s | PRISM/hrisk | max certified error | max abs diff |")
print("|---|---:|---:|---:|---:|---:|---:|---:|")
for key, items in reference.items():
    pc = sum(x[1] for x in items if x[1] == x[1])
    hc = sum(x[2] for x in items if x[2] == x[2])
    eb = [num(x[0].get("error_bound")) for x in items if num(x[0].get("error_bound")) is not None]
    ds = [x[3] for x in items if x[3] is not None]
    print(f"| {key[0]} | {items[0][0]['transitions']} | {len(items)} | {pc:.3f} | {hc:.4f} | "
          f"{fmt(ratio(pc, hc), '.1f')} | {fmt(max(eb) if eb else None, '.1e')} | "
          f"{fmt(max(ds) if ds else None, '.1e')} |")
print()
print("Whole process (wall time and peak RSS, medians; bounded = P=? [ F<=100 \"bad\" ] alone):")
print()
print("| model | properties | PRISM wall s | hrisk wall s | PRISM/hrisk | PRISM RSS MiB | hrisk RSS MiB | PRISM/hrisk | load (1 min) |")
print("|---|---|---:|---:|---:|---:|---:|---:|---|")
for key in order:
    pw, hw, pr, hr, lmin, lmax = process(key)
    print(f"| {key[0]} | {key[1]} | {pw:.2f} | {hw:.2f} | {fmt(ratio(pw, hw), '.1f')} | {pr:.0f} | "
          f"{hr:.0f} | {fmt(ratio(pr, hr), '.2f')} | {lmin:.2f}–{lmax:.2f} |")
PY
echo
echo "runs: $runs; summary: $out/summary.csv"
