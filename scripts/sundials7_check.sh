#!/usr/bin/env bash
# Build the core twice, against the system's SUNDIALS (6.x on Debian 12) and against Debian 13's
# SUNDIALS 7.1 (headers and libraries unpacked by scripts/sundials7_headers.sh, nothing
# installed), run scripts/sundials_check.cpp with each, and compare: the same statuses and event
# counts, the same numbers to 1e-9 (they are bit-identical on the machines tried), and the solver's
# message in the error path.  About a minute on 2 cores; .ci/run runs it.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
work="$here/build/sundials7-check"
mapfile -t inc7 < <(bash "$here/scripts/sundials7_headers.sh" "$here/build/sundials7" --libs)
lib7="$here/build/sundials7/prefix/usr/lib/x86_64-linux-gnu"
mkdir -p "$work"
{
  for d in "$here"/generated/links*/; do echo "#include \"$d$(basename "$d").hpp\""; done
  printf '#define RD_MODEL_LIST'
  for d in "$here"/generated/links*/; do n="$(basename "$d")"; printf ' RD_MODEL(%s)' "${n#links}"; done
  echo
} > "$work/rd_models.inc"
sources=("$here"/cpp/src/*.cpp "$here"/cpp/src/*/*.cpp  # every source of the core, subfolders too
         "$here"/generated/links*/links*.cpp "$here/scripts/sundials_check.cpp")
build() {  # build VERSION EXTRA_FLAGS...: objects into $work/VERSION
  local v="$1"; shift
  mkdir -p "$work/$v"
  printf '%s\n' "${sources[@]}" | xargs -P "$(nproc)" -I{} sh -c \
    'c++ -std=c++17 -O1 -c -o "$0/$(echo "$1" | tr / _).o" "$@"' \
    "$work/$v" {} "$@" -I"$here/cpp/include" -I"$work" -isystem /usr/include/eigen3
}
build 6
c++ -o "$work/check6" "$work"/6/*.o -lsundials_cvode -lsundials_arkode -lsundials_nvecserial \
  -lsundials_sunmatrixdense -lsundials_sunlinsoldense -lsundials_sunnonlinsolfixedpoint -ldl -lpthread
build 7 "${inc7[@]/#/-isystem}"
# SUNDIALS 7's core references MPI (Debian builds it with MPI): the system's libmpi.so.40 serves.
c++ -o "$work/check7" "$work"/7/*.o -L"$lib7" -Wl,-rpath,"$lib7" -l:libsundials_cvode.so.7 -l:libsundials_arkode.so.6 \
  -l:libsundials_nvecserial.so.7 -l:libsundials_sunmatrixdense.so.5 -l:libsundials_sunlinsoldense.so.5 \
  -l:libsundials_sunnonlinsolfixedpoint.so.4 -l:libsundials_core.so.7 -lmpi -ldl -lpthread
"$work/check6" > "$work/out6.txt"
"$work/check7" > "$work/out7.txt"
python3 - "$work/out6.txt" "$work/out7.txt" <<'PY'
import math, sys
a, b = (open(p).read().splitlines() for p in sys.argv[1:3])
assert a[0].startswith("sundials 6.") and b[0].startswith("sundials 7."), (a[0], b[0])
same_bits = True
for x, y in zip(a[1:], b[1:]):
    if x.startswith("error"):
        assert "CV_TOO_MUCH_WORK" in x and "CV_TOO_MUCH_WORK" in y and "mxstep" in y, (x, y)
        continue
    for u, v in zip(x.split(), y.split()):
        try:
            fu, fv = float(u), float(v)
        except ValueError:
            assert u == v, (x, y)
            continue
        same_bits &= u == v
        assert math.isclose(fu, fv, rel_tol=1e-9, abs_tol=1e-15), (x, y)
print(f"SUNDIALS {a[0].split()[1]} and {b[0].split()[1]}: the same results"
      + (" bit for bit" if same_bits else " to 1e-9"))
PY
