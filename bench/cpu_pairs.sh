#!/usr/bin/env bash
# Whether this machine's two CPUs are alike for hrisk-mpi's product right now, beside the
# 2-rank time it bounds (docs/distributed.md, "Where two ranks lose on rand1m"). Per round: one
# rank alone on CPU 0, alone on CPU 1, two independent 1-rank runs at once (CPU 0 and CPU 1),
# then 2 ranks; each the result's time_ms. A 2-rank product waits for the slower CPU at every
# step, so its speed-up over the CPU 0 run is capped by the CPU 1 run's ratio to it.
#
#   bench/cpu_pairs.sh MODEL.tra PROPS ROUNDS [HRISK_MPI]
set -euo pipefail
model=$1 props=$2 rounds=$3
bin=${4:-$(dirname "$0")/../build/distributed/hrisk-mpi}
ms() { python3 -c 'import json,sys; print("%.0f" % json.load(sys.stdin)["results"][0]["time_ms"])'; }
alone() { taskset -c "$1" "$bin" check "$model" --props "$props" --json 2> /dev/null | ms; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for i in $(seq 1 "$rounds"); do
  a=$(alone 0)
  b=$(alone 1)
  alone 0 > "$tmp/0" &
  alone 1 > "$tmp/1"
  wait
  c=$(mpirun --allow-run-as-root --bind-to core -np 2 "$bin" check "$model" --props "$props" \
    --json 2> /dev/null | ms)
  echo "round $i: alone CPU 0 $a ms, CPU 1 $b ms | at once CPU 0 $(cat "$tmp/0") ms, CPU 1 $(cat "$tmp/1") ms | 2 ranks $c ms"
done
