#!/usr/bin/env bash
# tools/hall/bench_heights.sh TOURGEN [DIR]: the generated-hall benchmark of a camera that
# changes height. For each hall (the demo's, seed 34, and two more seeds of larger halls) it
# writes both tour variants (tools/hall/make_hall.py --heights single / levels: identical but
# for the height keys) into DIR (default build/bench-hall), plans both with best-first and prints
# each camera's mean |l - l0|, |alpha - alpha0| and |h - h0| (tools/hall/preference_gap.py), and
# how often the preferred pose is legal at 1.7 m and at the best level (tools/hall/preferred_pose.py).
# Goal: the height-aware camera at least 2x closer to l0 and alpha0 than the single-height one,
# no plan failure (exit 3) where a raised camera is feasible, 0 occluded steps.
# A plan that fails with exit 3 is a result and is printed; any other failure stops here (exit 1).
set -uo pipefail
tourgen=${1:?usage: bench_heights.sh TOURGEN [DIR]}
dir=${2:-build/bench-hall}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$dir"
halls=("--demo" "--seed 2 --rows 3 --length 40 --overhead 2" "--seed 3 --rows 4 --length 50 --overhead 2")
status=0
n=0
for h in "${halls[@]}"; do
  n=$((n + 1))
  tag=hall$n
  echo "bench hall $n: make_hall.py $h (in $dir/$tag-single, $dir/$tag-levels)"
  rm -f "$dir/$tag-"*/gap.json
  for v in single levels; do
    out="$dir/$tag-$v"
    mkdir -p "$out"
    # shellcheck disable=SC2086  # the options are words
    python3 "$here/make_hall.py" $h --heights $v --out "$out/in" >"$out/make_hall.log" || { cat "$out/make_hall.log"; exit 1; }
    tour=$(find "$out/in" -name '*.yaml' | head -1)
    /usr/bin/time -f "%e %M" -o "$out/time.txt" "$tourgen" plan "$tour" --out "$out/plan" >"$out/plan.log" 2>&1
    rc=$?
    if [ "$rc" -eq 3 ]; then
      echo "  $v: no plan (exit 3): $(grep -m1 -i 'error\|no path\|cannot' "$out/plan.log")"
      continue
    elif [ "$rc" -ne 0 ]; then
      echo "  $v: tourgen plan failed (exit $rc): $(head -c 300 "$out/plan.log")"
      status=1
      continue
    fi
    read -r wall_s peak_kb <"$out/time.txt"
    gap=$(python3 "$here/preference_gap.py" "$out/plan" "$tour" --json) || { status=1; continue; }
    echo "$gap" >"$out/gap.json"
    python3 - "$v" "$gap" "$out/plan/report.json" "$wall_s" "$peak_kb" <<'PY'
import json, sys
v, g, rep = sys.argv[1], json.loads(sys.argv[2]), json.load(open(sys.argv[3]))
cam = rep.get("camera", {})
h = "n/a" if g["mean_h_gap_m"] is None else "%.2f m" % g["mean_h_gap_m"]
print("  %-6s: mean |l - l0| %.2f m, |alpha - alpha0| %.1f deg, |h - h0| %s; %s occluded steps; %.1f s, %.0f MB"
      % (v, g["mean_l_gap_m"], g["mean_alpha_gap_deg"], h, cam.get("occluded_steps", "?"),
         float(sys.argv[4]), int(sys.argv[5]) / 1024))
PY
    if [ "$v" = single ]; then
      # shellcheck disable=SC2086
      python3 "$here/preferred_pose.py" "$out/plan/guide.csv" $h | sed 's/^/    /'
    fi
  done
  if [ -f "$dir/$tag-single/gap.json" ] && [ -f "$dir/$tag-levels/gap.json" ]; then
    python3 - "$dir/$tag-single/gap.json" "$dir/$tag-levels/gap.json" <<'PY'
import json, sys
s, l = (json.load(open(p)) for p in sys.argv[1:3])
rl = s["mean_l_gap_m"] / max(l["mean_l_gap_m"], 1e-9)
ra = s["mean_alpha_gap_deg"] / max(l["mean_alpha_gap_deg"], 1e-9)
print("  goal (>= 2x closer): |l - l0| %.1fx, |alpha - alpha0| %.1fx: %s"
      % (rl, ra, "met" if rl >= 2 and ra >= 2 else "NOT met"))
PY
  fi
done
exit $status
