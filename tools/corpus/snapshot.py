#!/usr/bin/env python3
"""tools/corpus/snapshot.py TOURGEN OUT.json [--corpus DIR] [--compare OLD.json] [--explained FILE]

What `tourgen inspect --json` says of every model file of the third-party corpus
(../shared/models-external by default): VRML97 (.wrl .wrz .vrml, .wrl.gz), X3D (.x3d .x3dz .x3dv
.x3dvz, .gz of either) and the assimp formats inspect reads (.dae .stl .glb .gltf .ifc .obj
.fbx .ply .3ds). Each file is inspected alone with a time limit, with --asset-root set to the
corpus folder it came from (its first-level folder, one source repository: the assembled
scenes take their textures from ../models). Per file OUT.json records: status ("loaded",
"refused" (exit 2), "timeout", or "exit N" for anything else, e.g. a crash), exit code,
triangles, bounds (min, max in metres, Y up), warning count and the first error line.

With --compare OLD.json (a snapshot of another build, e.g. the one before a change), prints
every file whose status, triangles or bounds changed (bounds: by more than 1e-4 of the box's
largest size), and the files on one side only; exits 1 if any file loads worse: loaded
before and not now, or fewer triangles, unless --explained FILE names it (lines
"relative/path<TAB>why", # comments) as an expected change.

Run from the repository's top folder:
  python3 tools/corpus/snapshot.py build/release/src/cli/tourgen /tmp/corpus-before.json
  ... change, build ...
  python3 tools/corpus/snapshot.py build/release/src/cli/tourgen /tmp/corpus-after.json \\
      --compare /tmp/corpus-before.json
"""
import argparse, concurrent.futures, json, os, subprocess, sys, time

MODEL_SUFFIXES = (".wrl", ".wrz", ".vrml", ".wrl.gz", ".x3d", ".x3dz", ".x3dv", ".x3dvz", ".x3d.gz",
                  ".x3dv.gz", ".dae", ".stl", ".glb", ".gltf", ".ifc", ".obj", ".fbx", ".ply", ".3ds")
BOUNDS_REL_TOL = 1e-4  # as the corpus's twin tests: 1e-4 of the largest size of the box

def model_files(corpus):
    """The corpus's model files, as paths relative to it, sorted."""
    out = []
    for root, dirs, files in os.walk(corpus):
        dirs.sort()
        for f in files:
            if f.lower().endswith(MODEL_SUFFIXES):
                out.append(os.path.relpath(os.path.join(root, f), corpus))
    return sorted(out)

def first_error(stderr):
    lines = [l.strip() for l in stderr.splitlines() if l.strip()]
    for l in lines:
        if "error" in l.lower():
            return l
    return lines[0] if lines else ""

def inspect(tourgen, corpus, rel, timeout_s):
    """One file's record (see the module's comment)."""
    asset_root = os.path.join(corpus, rel.split(os.sep)[0])
    argv = [tourgen, "--asset-root", asset_root, "inspect", "--json", os.path.join(corpus, rel)]
    rec = {"status": "", "exit": None, "triangles": None, "bounds": None, "warnings": None, "first_error": ""}
    t0 = time.monotonic()
    try:
        r = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=timeout_s)
    except subprocess.TimeoutExpired:
        rec["status"] = "timeout"
        rec["first_error"] = f"no answer within {timeout_s:g} s"
        return rec
    rec["seconds"] = round(time.monotonic() - t0, 2)
    rec["exit"] = r.returncode
    err = r.stderr.decode(errors="replace")
    rec["first_error"] = first_error(err) if r.returncode != 0 else ""
    if r.returncode == 0:
        try:
            j = json.loads(r.stdout)
        except ValueError as e:
            rec["status"] = "exit 0, no JSON"
            rec["first_error"] = str(e)
            return rec
        rec["status"] = "loaded"
        rec["triangles"] = j["triangles"]
        rec["bounds"] = {"min": j["bounds_m"]["min"], "max": j["bounds_m"]["max"]}
        rec["warnings"] = len(j["warnings"])
    else:
        rec["status"] = "refused" if r.returncode == 2 else f"exit {r.returncode}"
    return rec

def bounds_differ(a, b):
    if a is None or b is None:
        return a is not b
    size = max(max(hi - lo for lo, hi in zip(x["min"], x["max"])) for x in (a, b))
    tol = BOUNDS_REL_TOL * max(size, 1e-9)
    return any(abs(p - q) > tol for k in ("min", "max") for p, q in zip(a[k], b[k]))

def read_explained(path):
    out = {}
    if not path:
        return out
    with open(path) as fh:
        for line in fh:
            line = line.rstrip("\n")
            if not line.strip() or line.lstrip().startswith("#"):
                continue
            rel, _, why = line.partition("\t")
            out[rel.strip()] = why.strip()
    return out

def describe(rec):
    if rec["status"] == "loaded":
        return f"loaded, {rec['triangles']} triangles, {rec['warnings']} warnings"
    return f"{rec['status']}: {rec['first_error']}"

def compare(old, new, explained):
    """Prints the differences; returns how many files load worse without an explanation."""
    worse = 0
    for rel in sorted(set(old) | set(new)):
        if rel not in new or rel not in old:
            print(f"only in the {'old' if rel in old else 'new'} snapshot: {rel}")
            continue
        a, b = old[rel], new[rel]
        changed = a["status"] != b["status"] or a["triangles"] != b["triangles"] or bounds_differ(a["bounds"], b["bounds"])
        if not changed:
            continue
        loses = (a["status"] == "loaded" and b["status"] != "loaded") or (
            a["status"] == "loaded" and b["status"] == "loaded" and b["triangles"] < a["triangles"])
        tag = "changed"
        if loses:
            tag = f"worse, explained ({explained[rel]})" if rel in explained else "WORSE"
            worse += rel not in explained
        elif a["status"] != "loaded" and b["status"] == "loaded":
            tag = "better"
        print(f"{tag}: {rel}\n    was {describe(a)}\n    now {describe(b)}")
        if a["bounds"] != b["bounds"] and a["bounds"] and b["bounds"]:
            print(f"    bounds were {a['bounds']['min']} .. {a['bounds']['max']}\n"
                  f"    bounds now  {b['bounds']['min']} .. {b['bounds']['max']}")
    return worse

def summary(files):
    by = {}
    for rec in files.values():
        by[rec["status"]] = by.get(rec["status"], 0) + 1
    return {"files": len(files), "by_status": by,
            "triangles_loaded": sum(r["triangles"] or 0 for r in files.values())}

def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("tourgen")
    ap.add_argument("out", help="the JSON file to write")
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--corpus", default=os.path.normpath(os.path.join(here, "..", "..", "..", "shared", "models-external")))
    ap.add_argument("--compare", default="", help="an earlier snapshot to compare with")
    ap.add_argument("--explained", default="", help="files whose loss is expected: relative/path<TAB>why per line")
    ap.add_argument("--timeout", type=float, default=120.0, help="seconds per file (default 120)")
    ap.add_argument("-j", "--jobs", type=int, default=2, help="files inspected at once (default 2)")
    a = ap.parse_args()
    tourgen = os.path.abspath(a.tourgen)
    corpus = os.path.abspath(a.corpus)
    if not os.path.isdir(corpus):
        sys.exit(f"{corpus}: no such folder (give --corpus DIR)")
    rels = model_files(corpus)
    if not rels:
        sys.exit(f"{corpus}: no model files")
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, a.jobs)) as pool:
        recs = dict(zip(rels, pool.map(lambda r: inspect(tourgen, corpus, r, a.timeout), rels)))
    snap = {"tourgen": tourgen, "corpus": corpus, "summary": summary(recs), "files": recs}
    with open(a.out, "w") as fh:
        json.dump(snap, fh, indent=1, sort_keys=True)
        fh.write("\n")
    s = snap["summary"]
    print(f"{s['files']} files: " + ", ".join(f"{n} {k}" for k, n in sorted(s["by_status"].items())) +
          f"; {s['triangles_loaded']} triangles in the loaded ones; written to {a.out}")
    if a.compare:
        with open(a.compare) as fh:
            old = json.load(fh)["files"]
        worse = compare(old, recs, read_explained(a.explained))
        print(f"{worse} file{'s' if worse != 1 else ''} load{'' if worse != 1 else 's'} worse than in {a.compare}" if worse else f"no file loads worse than in {a.compare}")
        sys.exit(1 if worse else 0)

if __name__ == "__main__":
    main()
