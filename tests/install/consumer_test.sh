#!/usr/bin/env bash
# Installs ctfit from BUILD_DIR into a temporary prefix, builds the consumer
# project against it with find_package(ctfit), and runs it.
set -euo pipefail
build=$1
source_dir=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
test -x "$tmp/prefix/bin/ctfit"
test -f "$tmp/prefix/include/ctfit/fit/fit_material.h"
cmake -S "$source_dir/tests/install/consumer" -B "$tmp/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$tmp/prefix" >/dev/null
cmake --build "$tmp/consumer" >"$tmp/build.log" || { cat "$tmp/build.log"; exit 1; }
"$tmp/consumer/consumer"
