#!/usr/bin/env bash
# tools/bench/plant.sh TOURGEN [DIR]: the plant-scale benchmark (issue 21). Generates the
# 700 m x 700 m plant (tools/bench/make_plant.py, seed 20261218) into DIR (default
# build/bench-plant; made here when absent) and times `tourgen plan` on it: wall time, peak
# memory (GNU time) and each stage's time from report.json. Goal: <= 10 s, <= 2 GB.
set -euo pipefail
tourgen=${1:?usage: plant.sh TOURGEN [DIR]}
dir=${2:-build/bench-plant}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$dir"
python3 "$here/make_plant.py" "$dir" >/dev/null
echo "bench plant: $dir/plant.yaml (700 m x 700 m, 0.1 m cells, 6,000 boxes, 6 stops; seed 20261218)"
/usr/bin/time -f "%e %M" -o "$dir/time.txt" "$tourgen" plan "$dir/plant.yaml" --out "$dir/out" >"$dir/plan.log" 2>&1 ||
  { cat "$dir/plan.log" >&2; exit 1; }
read -r wall_s peak_kb <"$dir/time.txt"
python3 - "$dir/out/report.json" "$wall_s" "$peak_kb" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
wall, peak = float(sys.argv[2]), int(sys.argv[3])
t = r["stage_times_s"]
g = r["grid"] if "grid" in r else {}
print("  tourgen plan: %.1f s wall, %.2f GB peak (goal: <= 10 s, <= 2 GB)" % (wall, peak / 1024 / 1024))
order = ["load", "layout", "guide", "distance_map", "camera", "checks", "files", "map", "total"]
print("  stages [s]: " + ", ".join("%s %.2f" % (k, t[k]) for k in order if k in t))
print("  map tiles: %s" % (" ".join(m["name"] for m in r.get("map_tiles", [])) or "none"))
print("  guide %.0f m in %.0f s, %d steps" % (r["guide"]["length_m"], r["guide"]["duration_s"], r["guide"]["samples"]))
PY
