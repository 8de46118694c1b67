#!/usr/bin/env python3
"""tools/identity/snapshot.py TOURGEN OUT [--compare OTHER]

The outputs a refactoring must leave byte-identical: plans of the demo tour (best-first,
optimal, with the recorded drag), the receding camera's tour, the forklift tour (a box that
appears), the paper scenario and the 700 m plant, and four frames of the demo with their ID
pass (the plant's model is made in build/identity-plant). Each goes into OUT/<case>/ as tourgen writes it; then report.json is rewritten without
its timings (every key that holds a wall time) and online.csv without its microsecond
columns, so that two snapshots differ only where behaviour differs.

With --compare OTHER (a snapshot made the same way, e.g. by the build before a change), lists
every file that differs or exists on one side only and exits 1 if any does.

Run from the repository's top folder:
  python3 tools/identity/snapshot.py build/release/src/cli/tourgen build/identity-before
  ... change, build ...
  python3 tools/identity/snapshot.py build/release/src/cli/tourgen build/identity-after \\
      --compare build/identity-before
"""
import argparse, csv, filecmp, io, json, os, re, shutil, subprocess, sys

# Keys of report.json that hold wall times (seconds or microseconds), not behaviour.
TIMING_KEY = re.compile(r"^(seconds|stage_times_s|.*_build_s|plan_s|precompute_s|.*micro.*|.*_us|.*_ms|"
                        r"us_per_step.*|.*_seconds|frames_per_s|.*wall.*|replan_.*_s)$")
TIMING_COLUMN = re.compile(r".*micro.*|.*_us$")
# Counters that vary from run to run of the same build (not behaviour): the optimal planner's
# threads share one ray cache, so how many exact rays are cast depends on which thread asks
# first.
NONDETERMINISTIC_KEY = re.compile(r"^exact_segment_tests$")

def cases(out):
    plant = "build/identity-plant"  # one path for every snapshot: the plan's files name it
    return [
        ("demo", ["plan", "tours/factory-demo.yaml"], None),
        ("demo-optimal", ["plan", "tours/factory-demo.yaml", "--planner", "optimal"], None),
        ("demo-drag", ["plan", "tours/factory-demo.yaml", "--commands", "tours/factory-demo-drag.csv"], None),
        ("unknown-guide", ["plan", "tours/factory-unknown-guide.yaml"], None),
        ("forklift", ["plan", "tours/factory-forklift.yaml"], None),
        ("paper", ["plan", "tours/paper-scenario.yaml"], None),
        ("plant", ["plan", os.path.join(plant, "plant.yaml")],
         ["python3", "tools/bench/make_plant.py", plant]),
        ("demo-frames", ["render", "tours/factory-demo.yaml", "--frames", "0:4", "--size", "160x90", "--ids",
                         "--quiet"], None),
    ]

def strip_timings(o):
    if isinstance(o, dict):
        return {k: strip_timings(v) for k, v in o.items() if not TIMING_KEY.match(k) and not NONDETERMINISTIC_KEY.match(k)}
    if isinstance(o, list):
        return [strip_timings(v) for v in o]
    return o

def normalise(folder):
    for root, _, files in os.walk(folder):
        for f in files:
            p = os.path.join(root, f)
            if f.endswith(".json"):
                with open(p) as fh:
                    data = json.load(fh)
                with open(p, "w") as fh:
                    json.dump(strip_timings(data), fh, indent=1, sort_keys=True)
                    fh.write("\n")
            elif f == ".tourgen-output":  # its command line names the snapshot's folder
                with open(p) as fh:
                    lines = [l for l in fh if not l.startswith("command: ")]
                with open(p, "w") as fh:
                    fh.writelines(lines)
            elif f == "online.csv":
                with open(p, newline="") as fh:
                    rows = list(csv.reader(fh))
                keep = [i for i, h in enumerate(rows[0]) if not TIMING_COLUMN.match(h)] if rows else []
                with open(p, "w", newline="") as fh:
                    csv.writer(fh, lineterminator="\n").writerows([[r[i] for i in keep if i < len(r)] for r in rows])

def compare(a, b):
    differ = []
    def walk(rel):
        pa, pb = os.path.join(a, rel), os.path.join(b, rel)
        names = sorted(set(os.listdir(pa) if os.path.isdir(pa) else []) | set(os.listdir(pb) if os.path.isdir(pb) else []))
        for n in names:
            r = os.path.join(rel, n)
            fa, fb = os.path.join(a, r), os.path.join(b, r)
            if os.path.isdir(fa) and os.path.isdir(fb):
                walk(r)
            elif not os.path.exists(fa) or not os.path.exists(fb):
                differ.append(f"only in {'the new' if os.path.exists(fb) else 'the other'} snapshot: {r}")
            elif os.path.isdir(fa) != os.path.isdir(fb) or not filecmp.cmp(fa, fb, shallow=False):
                differ.append(f"differs: {r}")
    walk("")
    return differ

def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("tourgen")
    ap.add_argument("out")
    ap.add_argument("--compare", default="")
    a = ap.parse_args()
    tourgen = os.path.abspath(a.tourgen)
    if os.path.exists(a.out):
        if not os.path.exists(os.path.join(a.out, ".identity-snapshot")):
            sys.exit(f"{a.out}: exists and is not a snapshot of this script; give a new folder")
        shutil.rmtree(a.out)
    os.makedirs(a.out)
    open(os.path.join(a.out, ".identity-snapshot"), "w").close()
    for name, argv, setup in cases(a.out):
        if setup:
            subprocess.run(setup, check=True, stdout=subprocess.DEVNULL)
        dest = os.path.join(a.out, name)
        r = subprocess.run([tourgen] + argv + ["--out", dest], stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        if r.returncode != 0:
            sys.exit(f"{name}: tourgen {' '.join(argv)} exited {r.returncode}:\n{r.stdout.decode(errors='replace')}")
        normalise(dest)
        print(f"{name}: {sum(len(f) for _, _, f in os.walk(dest))} files", flush=True)
    if a.compare:
        differ = compare(a.compare, a.out)
        for d in differ:
            print(d)
        print(f"{len(differ)} files differ from {a.compare}" if differ else f"identical to {a.compare}")
        sys.exit(1 if differ else 0)

if __name__ == "__main__":
    main()
