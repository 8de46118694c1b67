#!/usr/bin/env bash
# tools/build.sh DIR BUILD_TYPE [CMAKE_ARGS…]: configure once, build quietly.
# The compiler's output goes to DIR/build.log and is shown only when the build fails,
# so a second `make demo` or `make test` prints nothing but its results.
set -euo pipefail
dir=$1 type=$2; shift 2
gen=()
command -v ninja >/dev/null 2>&1 && gen=(-G Ninja)
if [ ! -f "$dir/CMakeCache.txt" ]; then
  echo "tourgen: configuring $dir ($type)"
  mkdir -p "$dir"
  cmake -S . -B "$dir" "${gen[@]}" -DCMAKE_BUILD_TYPE="$type" "$@" >"$dir/configure.log" 2>&1 ||
    { cat "$dir/configure.log" >&2; exit 1; }
fi
if ! cmake --build "$dir" -j "$(nproc)" >"$dir/build.log" 2>&1; then
  grep -E 'error|Error' -A3 "$dir/build.log" | head -60 >&2 || true
  echo "tourgen: build failed; full log in $dir/build.log" >&2
  exit 1
fi
if grep -q 'warning:' "$dir/build.log"; then
  grep 'warning:' "$dir/build.log" | sort -u | head -20 >&2
fi
