#!/usr/bin/env bash
# Installs the build into a scratch prefix, builds examples/embed against the installed CMake
# package (find_package(Habanero)) and runs it: the library, its header, its package files and
# the models it finds beside itself are what a user's program gets.
set -euo pipefail
build="$1"
source_dir="$2"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
cmake --install "$build" --prefix "$scratch/prefix" >/dev/null
test -f "$scratch/prefix/include/habanero/habanero.h"
test -f "$scratch/prefix/share/habanero/models/epuck.xml"
cmake -S "$source_dir/examples/embed" -B "$scratch/embed" -G Ninja \
  -DCMAKE_PREFIX_PATH="$scratch/prefix" >/dev/null
cmake --build "$scratch/embed" >/dev/null
out="$(env -u HABANERO_MODELS "$scratch/embed/embed")"
echo "$out"
grep -q "^models $scratch/prefix/share/habanero/models$" <<<"$out"
grep -Eq "^aggregation score [0-9.]+ after 1800 steps$" <<<"$out"
grep -Eq "^robot 0 at t = 10 s: " <<<"$out"
# The library's own symbols only: nothing of ODE, OpenCV or the layers inside is exported.
if nm -D --defined-only "$scratch/prefix/lib/libhabanero.so" | grep -E " T (d[A-Z]|_ZN2cv|_ZN8habanero(4core|5world|8automode))" | head -1 | grep -q .; then
  echo "install_test: libhabanero.so exports internal symbols" >&2
  exit 1
fi
echo "install_test: installed package builds and runs the example"
