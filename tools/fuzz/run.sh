#!/usr/bin/env bash
# tools/fuzz/run.sh SECONDS [TARGET…]: builds the libFuzzer targets (clang, ASan + UBSan)
# in build/fuzz, seeds each from the repository's files, runs each for SECONDS and prints
# one line per target: executions, rate, and whether it found anything. Exit status 1 when
# a target crashed, hung or reported (its input is kept in build/fuzz/artifacts/).
# Targets: fuzz_tour fuzz_load_model fuzz_load_x3d fuzz_serve_message fuzz_csv fuzz_render_part
# fuzz_tour_roundtrip (the default, as in .ci/run) and fuzz_load_vrml.
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-60}; shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_tour fuzz_load_model fuzz_load_x3d fuzz_serve_message fuzz_csv fuzz_render_part
                                     fuzz_tour_roundtrip)
dir=build/fuzz
if [ ! -f "$dir/CMakeCache.txt" ]; then
  mkdir -p "$dir"
  CC=clang CXX=clang++ cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTOURGEN_FUZZ=ON \
    -DTOURGEN_BUILD_TESTS=OFF -DTOURGEN_BUILD_BENCH=OFF >"$dir/configure.log" 2>&1 ||
    { cat "$dir/configure.log" >&2; exit 1; }
fi
cmake --build "$dir" --target "${targets[@]}" >"$dir/build.log" 2>&1 ||
  { grep -E 'error' -A3 "$dir/build.log" | head -40 >&2; exit 1; }

# Seeds. The model target's first byte picks the format (kExtensions in fuzz_load_model.cpp).
exts=(wrl wrz iv gltf glb obj stl dae ifc ply off 3ds fbx)
mkdir -p "$dir/artifacts"
for t in "${targets[@]}"; do
  corpus="$dir/corpus/$t"
  mkdir -p "$corpus"
  case $t in
    fuzz_tour) cp tours/*.yaml "$corpus/" ;;
    fuzz_tour_roundtrip)  # the repository's tours, naming the model the harness makes beside them
      for f in tours/*.yaml tests/data/serve/*.yaml; do
        [ -f "$f" ] && sed 's|^model:.*|model: m.wrl|' "$f" >"$corpus/$(basename "$f")"
      done ;;
    fuzz_csv)  # first byte: 0 --commands, 1 --guide, 2 a plan folder (guide.csv NUL camera.csv); then dt, steps
      { printf '\000\001\001\000'; cat tours/factory-demo-drag.csv; } >"$corpus/commands"
      printf '\000\002\000\100# a drag\nt,dl,dalpha\n0.5,0.1,0\n1.0,-0.2,3\n\n1e-320,0,0\n' >"$corpus/commands-small"
      printf '\001\002\000\000t,x,y,z,heading\n0.000,1.0000,0.0000,2.0000,90.000\n0.100,1.1000,0.0000,2.0000,90.000\n' >"$corpus/guide"
      printf '\002\002\000\000t,x,y,z,heading\n0.000,1,0,2,90\n0.100,1.1,0,2,90\n\000t,x,y,z,look_x,look_y,look_z,l,alpha,beta\n0.000,0,1.7,2,1,1.3,2,1,0,0\n0.100,0,1.7,2,1.1,1.3,2,1.1,0,0\n' >"$corpus/plan" ;;
    fuzz_render_part)  # a part's report as render writes it
      printf '{\n "fps": 10.0,\n "frames": [0, 12],\n "frames_total": 12,\n "samples": 2,\n "size": [64, 48],\n "seconds": 0.5}\n' >"$corpus/part.json"
      printf '{"frames_total": 1, "size": [8192, 1]}' >"$corpus/minimal.json" ;;
    fuzz_serve_message)  # messages the page sends
      for m in '{"type":"hello"}' '{"type":"play","speed":2}' '{"type":"drag","dx":0.3,"dy":-0.1}' \
               '{"type":"edit","stops":[{"x":1,"z":2,"dwell":3,"label":"a"}],"preferences":[{"from":0,"to":5,"w":[1,2,3,4]}],"planner":"optimal","online":"viability"}' \
               '{"type":"save","name":"t1"}' '{"type":"key","forward":1,"turn":-1}' '{"type":"steer","on":true}' \
               '{"type":"save","name":"\xff\xfe"}' '{"type":"\xc3\xa9\xc3\xa9\xc3\xa9\xc3\xa9\xc3\xa9\xc3\xa9\xc3\xa9\xc3\xa9\xc3\xa9\xc3\xa9\xc3\xa9\xc3\xa9\xc3\xa9\xc3\xa9\xc3\xa9\xc3\xa9\xc3\xa9\xc3\xa9\xc3\xa9\xc3\xa9"}' \
               '{"type":"seek","t":"a\xe2\x82\xac\xe2\x82\xac\xe2\x82\xac\xe2\x82\xac\xe2\x82\xac\xe2\x82\xac\xe2\x82\xac\xe2\x82\xac\xe2\x82\xac\xe2\x82\xac\xe2\x82\xac\xe2\x82\xac\xe2\x82\xac\xe2\x82\xac\xe2\x82\xac"}' \
               '{"type":"edit","stops":[{"x":1,"z":2,"label":"\xf0\x9f\x8f\xad \xed\xa0\x80 \xc0\xaf"}]}' \
               'GET /files/a.yaml?x=%00 HTTP/1.1\r\nHost: 127.0.0.1:8080\r\nOrigin: http://127.0.0.1:8080\r\n\r\n' \
               '\x81\xfe\x00\x10\x12\x34\x56\x78' '\x81\xff\x00\x00\x00\x40\x00\x00\x00\x00\x01\x02\x03\x04'; do
        printf '%b' "$m" >"$corpus/$(printf '%b' "$m" | md5sum | cut -c1-12)"
      done ;;
    fuzz_load_vrml) cp tests/data/good/*.wrl tests/data/bad/*.wrl tests/data/constructs/*.wrl "$corpus/" 2>/dev/null || true ;;
    fuzz_load_x3d)
      # The first byte picks the encoding (even: XML, odd: classic); the corpus's small X3D
      # files too when ../shared is beside the checkout.
      for f in tests/data/good/*.x3d tests/data/bad/x3d*.x3d tests/data/bad/x3dv*.x3dv \
               tests/data/constructs/*.x3d tests/data/constructs/*.x3dv \
               ../shared/models-external/*/*.x3d ../shared/models-external/*/*/*.x3d \
               ../shared/models-external/*/*/*.x3dv; do
        [ -f "$f" ] && [ "$(stat -c %s "$f")" -le 65536 ] || continue
        case $f in *.x3dv) b='\001' ;; *) b='\000' ;; esac
        { printf "$b"; cat "$f"; } >"$corpus/$(basename "$f")"
      done ;;
    fuzz_load_model)
      for f in tests/data/good/* tests/data/bad/* tests/data/constructs/*; do
        [ -f "$f" ] && [ "$(stat -c %s "$f")" -le 65536 ] || continue
        e=${f##*.}
        for i in "${!exts[@]}"; do
          if [ "${exts[$i]}" = "$e" ]; then
            { printf "\\$(printf %03o "$i")"; cat "$f"; } >"$corpus/$(basename "$f")"
          fi
        done
      done ;;
  esac
done

status=0
# The harnesses write their inputs here (tools/fuzz/fuzz_input.h); made new, removed at the end.
work=$(mktemp -d /tmp/tourgen_fuzz_run.XXXXXX)
trap 'rm -rf "$work"' EXIT
for t in "${targets[@]}"; do
  log="$dir/$t.log"
  dict=()
  [ "$t" = fuzz_load_x3d ] && dict=(-dict=tools/fuzz/x3d.dict)
  # The readers' memory under ASan (no address-space limit there): a bomb aborts the child.
  if TOURGEN_FUZZ_DIR="$work" ASAN_OPTIONS=detect_leaks=0:hard_rss_limit_mb=3072:malloc_limit_mb=3072:allocator_may_return_null=1 \
     UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
     "$dir/tools/fuzz/$t" -max_total_time="$seconds" -max_len=16384 -timeout=30 -rss_limit_mb=3072 \
       -artifact_prefix="$dir/artifacts/$t-" -print_final_stats=1 "${dict[@]}" "$dir/corpus/$t" >"$log" 2>&1; then
    result="no crash, no hang, no sanitizer report"
  else
    result="FOUND A PROBLEM (see $log and $dir/artifacts/)"
    status=1
  fi
  runs=$(grep -oE 'stat::number_of_executed_units: *[0-9]+' "$log" | tail -1 | grep -oE '[0-9]+$' || echo 0)
  echo "$t: $runs executions in ${seconds} s ($((runs / (seconds > 0 ? seconds : 1))) per second): $result"
done
exit $status
