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
# The Python package, where the build made one: installed under the prefix,
# importable from there alone, and fitting a render there.
if [ -d "$build/python/ctfit" ]; then
  cached() { sed -n "s/^$1:[A-Z]*=//p" "$build/CMakeCache.txt"; }
  site="$tmp/prefix/$(cached CTFIT_PYTHON_INSTALL_DIR)"
  python=$(cached PYTHON_EXECUTABLE)
  test -f "$site/ctfit/__init__.py"
  (cd "$tmp" && PYTHONPATH="$site" "${python:-/usr/bin/python3}" -c '
import ctfit, os, sys
assert ctfit.__file__.startswith(sys.argv[1]), ctfit.__file__
image = ctfit.render({"model": {"name": "cook-torrance"}, "parameters": {"m": 0.3, "eta": 1.5, "ks": 0.3, "kd": [0.5, 0.3, 0.2]}}, light=[0.3, 0.4, 1], size=64, circle=[32, 32, 26])
m = ctfit.fit(image, lights=[0.3, 0.4, 1], circle=[32, 32, 26])
assert abs(m["parameters"]["m"] - 0.3) < 0.02, m["parameters"]
print("python package installed and fitting:", ctfit.__file__)
' "$site")
fi
