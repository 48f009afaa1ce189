#!/usr/bin/env bash
# One command for a fresh Debian 12 machine: install the dependencies, build (Release), and
# run the main jobs on the bundled examples: check Knuth & Yao's die against its properties,
# then build the human-motion abstraction of the shoe-manufacturing cell and predict the
# collision risk of a person walking towards the arm.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build build -j2
./build/cli/hrisk check examples/die.tra --props examples/die.pctl
echo
./build/cli/hrisk abstract examples/motion-model-0.33.json --dx 0.05 --dt 0.33 --out build/shoe-5cm.hra
./build/cli/hrisk predict --scenario examples/shoe-cell.yaml --abstraction build/shoe-5cm.hra \
  --state 0.6,1.0,0.5,0.3 --time 3
