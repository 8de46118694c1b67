#!/bin/sh
# The image-diff workflow on the demo factory, as `make demo` runs it:
#   1. a copy of models/factory.wrl with one machine changed (Press_2's frame repainted red),
#      and a copy of the demo tour that uses it, in OUT/changed-model/;
#   2. both models rendered from the demo plan's own guide and camera (render --camera
#      PLAN), the frames at the press line only, with their ID passes (--ids);
#   3. tourgen diff of the two: it should name Press_2 and nothing else (OUT/report/report.html).
# Usage: tools/diff/changed_machine_demo.sh TOURGEN PLAN_DIR OUT_DIR [SIZE] [FRAMES]
#   PLAN_DIR: a plan or run of tours/factory-demo.yaml (guide.csv, camera.csv)
#   OUT_DIR:  made by this script (the changed model) and by tourgen (renders, report)
set -eu
tourgen=$1 plan=$2 out=$3 size=${4:-640x360} frames=${5:-2650:2830}
root=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p "$out/changed-model"
# The one change: Press_2's HydraulicPress frameColor (the line right after its DEF).
sed '/DEF Press_2 Transform/{n;s/frameColor 0.18 0.42 0.30/frameColor 0.60 0.20 0.15/}' \
  "$root/models/factory.wrl" > "$out/changed-model/factory.wrl"
if cmp -s "$root/models/factory.wrl" "$out/changed-model/factory.wrl"; then
  echo "changed_machine_demo.sh: Press_2 not found in models/factory.wrl; nothing was changed" >&2
  exit 2
fi
sed 's|^model: .*|model: factory.wrl|' "$root/tours/factory-demo.yaml" > "$out/changed-model/factory-demo.yaml"
"$tourgen" render "$root/tours/factory-demo.yaml" --camera "$plan" --out "$out/before" \
  --size "$size" --frames "$frames" --ids --quiet
"$tourgen" render "$out/changed-model/factory-demo.yaml" --camera "$plan" --out "$out/after" \
  --size "$size" --frames "$frames" --ids --quiet
# Exit 1 is the expected answer here (frames changed); anything else stops the demo.
status=0
"$tourgen" diff "$out/before/frames" "$out/after/frames" --out "$out/report" > "$out/diff.txt" || status=$?
[ "$status" -eq 1 ] || { cat "$out/diff.txt"; echo "changed_machine_demo.sh: tourgen diff exited $status, expected 1" >&2; exit 2; }
sed -n '/^objects that changed\|^no object changed/,$p' "$out/diff.txt"
