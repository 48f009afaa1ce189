#!/usr/bin/env bash
# Installs hrisk from BUILD_DIR into a temporary prefix, builds examples/embedding against the
# installed package only, and runs it on the bundled die; then examples/predictor, the predictor
# API, on the bundled cell. Proves the package works from outside.
set -euo pipefail
build_dir=$1
source_dir=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build_dir" --prefix "$work/prefix" > "$work/install.log"
# Only public headers are installed: no detail/ folder, no Boost.
if find "$work/prefix/include" -path '*detail*' | grep -q .; then
  echo "private detail/ headers were installed" >&2
  exit 1
fi
cmake -S "$source_dir/examples/embedding" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/configure.log" || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/build" > "$work/build.log" || { cat "$work/build.log"; exit 1; }
out=$("$work/build/check_die" "$source_dir/examples/die.tra" 'P=? [ F "six" ]; P>=0.125 [ F<=3 "six" ]')
echo "$out"
expected=$'P=? [ F "six" ] = 0.166667\nP>=0.125 [ F<=3 "six" ] = true'
[ "$out" = "$expected" ] || { echo "unexpected output; expected:"; echo "$expected"; exit 1; }
# The predictor API (api/cell.hpp) from the installed package, run from the project root with
# no arguments: the bundled cell, its abstraction built from the motion model.
cmake -S "$source_dir/examples/predictor" -B "$work/build-predictor" -G Ninja \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/configure-predictor.log" \
  || { cat "$work/configure-predictor.log"; exit 1; }
cmake --build "$work/build-predictor" > "$work/build-predictor.log" \
  || { cat "$work/build-predictor.log"; exit 1; }
decision=$(cd "$source_dir" && "$work/build-predictor/predict_person")
echo "$decision"
case "$decision" in
  "HALT P(impact) in ["*"]: person 0: impact probability may reach 0.05"*) ;;
  *) echo "unexpected decision from examples/predictor"; exit 1 ;;
esac
far=$(cd "$source_dir" && "$work/build-predictor/predict_person" examples/shoe-cell.yaml \
  examples/motion-model-0.33.json 0.3 2.8 0 0 0)
echo "$far"
case "$far" in "GO P(impact) in ["*) ;; *) echo "expected GO far from the arm"; exit 1 ;; esac
# The controller-style loop (api/work_cell.hpp): robot state and samples in, decisions acted on.
cmake -S "$source_dir/examples/controller" -B "$work/build-controller" -G Ninja \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/configure-controller.log" \
  || { cat "$work/configure-controller.log"; exit 1; }
cmake --build "$work/build-controller" > "$work/build-controller.log" \
  || { cat "$work/build-controller.log"; exit 1; }
(cd "$source_dir" && "$work/build-controller/controller") > "$work/controller.out" \
  || { cat "$work/controller.out"; echo "the controller example failed"; exit 1; }
tail -n 1 "$work/controller.out"
grep -q "HALT: " "$work/controller.out" || { echo "the controller never halted"; exit 1; }
# pkg-config sees the package too, and its flags link the predictor example without CMake.
PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" pkg-config --cflags hrisk | grep -q "include/hrisk"
# shellcheck disable=SC2046  # the flags are words
c++ -std=c++20 -O1 "$source_dir/examples/predictor/main.cpp" -o "$work/predict_person_pc" \
  $(PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" pkg-config --cflags --libs --static hrisk)
[ "$(cd "$source_dir" && "$work/predict_person_pc")" = "$decision" ] \
  || { echo "the pkg-config build decides differently"; exit 1; }
