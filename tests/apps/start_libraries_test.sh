#!/usr/bin/env bash
# The program starts without ODE, OpenCV or libzip (apps/physics_plugin.h): they are not among
# its shared libraries, an abstract-profile run never loads them, and the runs that need them
# load them through the plug-ins.
#   bash start_libraries_test.sh path/to/habanero
set -euo pipefail
bin=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
heavy='libode|libopencv|libzip|libcrypto|libhabanero_physics|libhabanero_zip'

needed=$(readelf -d "$bin" | sed -n 's/.*Shared library: \[\(.*\)\]/\1/p')
echo "NEEDED: $(echo $needed)"
if ! grep -q 'libstdc++' <<< "$needed"; then echo "FAIL: readelf listed no libstdc++"; fail=1; fi
if grep -Eq "$heavy" <<< "$needed"; then echo "FAIL: the program links $(grep -E "$heavy" <<< "$needed")"; fail=1; fi

# The shared objects a run opened (the dynamic loader's own account).
loaded() {
  rm -f "$work"/ld.*
  LD_DEBUG=files LD_DEBUG_OUTPUT="$work/ld" "$bin" "$@" > /dev/null 2> "$work/err" || {
    echo "FAIL: $* exited non-zero: $(cat "$work/err")"; fail=1; }
  sed -n 's/.*file=\([^ ]*\) *\[0\];  *needed by.*/\1/p; s/.*file=\([^ ]*\) *\[0\];  *dynamically loaded by.*/\1/p' "$work"/ld.* | sort -u
}
run="simulate --mission stop --duration 2 --seed 3"

abstract=$(loaded $run --profile abstract)
if grep -Eq "$heavy" <<< "$abstract"; then
  echo "FAIL: an abstract run loaded: $(grep -E "$heavy" <<< "$abstract" | tr '\n' ' ')"; fail=1
fi
physics=$(loaded $run --profile physics)
for lib in libhabanero_physics libode libopencv_core; do
  grep -q "$lib" <<< "$physics" || { echo "FAIL: a physics run did not load $lib"; fail=1; }
done
grep -q libzip <<< "$physics" && { echo "FAIL: a physics run without a recording loaded libzip"; fail=1; }
recorded=$(loaded $run --profile abstract --record "$work/r.zip")
grep -q libhabanero_zip <<< "$recorded" || { echo "FAIL: --record did not load the ZIP plug-in"; fail=1; }
grep -q libopencv <<< "$recorded" && { echo "FAIL: --record loaded OpenCV"; fail=1; }
[ -s "$work/r.zip" ] || { echo "FAIL: --record wrote no archive"; fail=1; }
[ "$fail" = 0 ] && echo "ok: the abstract profile starts and runs with $(wc -w <<< "$needed") shared libraries"
exit "$fail"
