#!/bin/bash
# Build the lanes micro-benchmark out of tree (benchmarks/lanes/README.md):
#   bash benchmarks/lanes/build.sh [OUTDIR]        (default /tmp/rd_lanes)
# One binary per lane build; the scalar path is always compiled with the project's flags.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
OUT="${1:-/tmp/rd_lanes}"
mkdir -p "$OUT"
PY="$(command -v python3)"
"$PY" "$HERE/template_links.py" "$ROOT/generated/links4/links4.cpp" "$OUT/links4_lanes.hpp"
CXX="${CXX:-g++}"
BASE="-std=c++17 -O3 -DNDEBUG -fPIC -I$OUT -I$HERE"   # CMake's Release flags, as the core
"$CXX" $BASE -c "$HERE/rhs_scalar.cpp" -o "$OUT/scalar.o"
"$CXX" $BASE -c "$HERE/main.cpp" -o "$OUT/main.o"
"$CXX" $BASE -DRD_HAVE_POLY -c "$HERE/main.cpp" -o "$OUT/main_poly.o"
"$CXX" $BASE -c "$HERE/run_main.cpp" -o "$OUT/run_main.o"
"$CXX" $BASE -DRD_HAVE_POLY -c "$HERE/run_main.cpp" -o "$OUT/run_main_poly.o"
build() {  # name lanes flags...
  local name=$1 lanes=$2; shift 2
  local main="$OUT/main.o" run="$OUT/run_main.o"
  if [[ " $* " == *" -mavx2 "* ]]; then main="$OUT/main_poly.o"; run="$OUT/run_main_poly.o"; fi
  "$CXX" $BASE "$@" -DRD_LANES=$lanes -DRD_FLAGS="\"$*\"" -c "$HERE/rhs_lanes.cpp" -o "$OUT/$name.o"
  "$CXX" "$main" "$OUT/scalar.o" "$OUT/$name.o" -o "$OUT/$name" -lm
  "$CXX" "$run" "$OUT/scalar.o" "$OUT/$name.o" -o "$OUT/run_$name" -lm
}
build lanes4_portable 4 -ffp-contract=off
build lanes4_avx2 4 -mavx2 -mfma -ffp-contract=off
build lanes4_avx2_fma 4 -mavx2 -mfma
build lanes8_avx512 8 -mavx512f -mavx512dq -mavx2 -mfma -ffp-contract=off
build lanes4_avx2_O2 4 -O2 -mavx2 -mfma -ffp-contract=off
echo "built in $OUT: {,run_}lanes4_portable, lanes4_avx2, lanes4_avx2_fma, lanes8_avx512, lanes4_avx2_O2"
