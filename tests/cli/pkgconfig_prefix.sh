#!/usr/bin/env bash
# Installs hrisk from BUILD_DIR to two prefixes chosen at install time (cmake --install
# --prefix) and checks that each installed hrisk.pc names its own prefix, and that its include
# and library directories exist there.
set -euo pipefail
build_dir=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for prefix in "$work/first" "$work/second/nested"; do
  cmake --install "$build_dir" --prefix "$prefix" > "$work/install.log" ||
    { cat "$work/install.log"; exit 1; }
  pc=$(find "$prefix" -name hrisk.pc)
  [ -n "$pc" ] || { echo "no hrisk.pc installed under $prefix" >&2; exit 1; }
  export PKG_CONFIG_PATH=$(dirname "$pc")
  got=$(pkg-config --variable=prefix hrisk)
  [ "$got" = "$prefix" ] || { echo "hrisk.pc under $prefix says prefix=$got" >&2; exit 1; }
  for var in includedir libdir; do
    dir=$(pkg-config --variable=$var hrisk)
    case "$dir" in "$prefix"/*) ;; *) echo "$var=$dir is outside $prefix" >&2; exit 1 ;; esac
    [ -d "$dir" ] || { echo "$var=$dir does not exist" >&2; exit 1; }
  done
  echo "$pc: prefix=$got"
done
