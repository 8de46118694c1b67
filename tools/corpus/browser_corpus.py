#!/usr/bin/env python3
"""tools/corpus/browser_corpus.py FOLDER [--tourgen EXE] [-j N] [--timeout S] [--json OUT] [--list-agreeing]

How tourgen reads a folder of VRML97/X3D files written for a browser (e.g. Castle's
demo-models), checked against Castle's own reader. For every .x3d, .x3dv and .wrl under FOLDER:
  * tourgen inspect --json FILE (with --asset-root FOLDER): status, triangles, bounds, first error;
  * tovrmlx3d (Castle) writes the file's twin in the other encoding (.x3d -> classic, .x3dv -> XML,
    .wrl -> X3D XML with --force-x3d), which says whether Castle reads the file (exit 0; "partly"
    when it says it skipped the rest of the file);
  * tourgen inspect --json of the twin, in a scratch tree that mirrors FOLDER with symbolic links
    (the twin sits beside links to its original's files, so relative references resolve).
A model without a surface ("the model has no triangles") counts as loaded with 0 triangles.
Prints a summary: the files, how many both load and agree (same triangles, bounds within 1e-4
of the size), the files tourgen refuses though Castle reads them (with tourgen's first error),
the disagreements (triangles original / twin), and the files Castle itself does not read.
Not run in CI: a survey for the documentation. Each program run is limited to --timeout seconds.

Example (from the repository's top folder, after the build):
  python3 tools/corpus/browser_corpus.py /tmp/s10/demo-models -j 2 --json /tmp/s10/demo-models.json
"""
import argparse, concurrent.futures, json, os, shutil, subprocess, sys, tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from snapshot import bounds_differ, first_error  # noqa: E402

SUFFIXES = (".x3d", ".x3dv", ".wrl")
NO_SURFACE = "the model has no triangles"

def model_files(folder):
    out = []
    for root, dirs, files in os.walk(folder):
        dirs.sort()
        out += [os.path.relpath(os.path.join(root, f), folder) for f in files if f.lower().endswith(SUFFIXES)]
    return sorted(out)

def mirror(folder, scratch):
    """Every folder of FOLDER made in SCRATCH, every file a symbolic link to its original."""
    for root, dirs, files in os.walk(folder):
        to = os.path.join(scratch, os.path.relpath(root, folder))
        os.makedirs(to, exist_ok=True)
        for f in files:
            os.symlink(os.path.join(root, f), os.path.join(to, f))

def inspect(tourgen, asset_root, path, timeout_s):
    """{status: loaded|refused|timeout|exit N, triangles, bounds, error} of one tourgen load."""
    argv = [tourgen, "--asset-root", asset_root, "--load-timeout", str(timeout_s), "inspect", "--json", path]
    rec = {"status": "", "triangles": None, "bounds": None, "error": ""}
    try:
        r = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=timeout_s + 10)
    except subprocess.TimeoutExpired:
        rec.update(status="timeout", error=f"no answer within {timeout_s + 10:g} s")
        return rec
    err = r.stderr.decode(errors="replace")
    if r.returncode == 0:
        try:
            j = json.loads(r.stdout)
            rec.update(status="loaded", triangles=j["triangles"],
                       bounds={"min": j["bounds_m"]["min"], "max": j["bounds_m"]["max"]})
        except (ValueError, KeyError) as e:
            rec.update(status="exit 0, no JSON", error=str(e))
        return rec
    rec["error"] = first_error(err).replace(path, os.path.basename(path))
    if r.returncode == 2 and NO_SURFACE in err:
        rec.update(status="loaded", triangles=0)
    else:
        rec["status"] = "refused" if r.returncode == 2 else f"exit {r.returncode}"
    return rec

def castle_twin(path, twin, timeout_s):
    """Writes the twin; returns (reads: yes|partly|no|timeout, Castle's first warning or error)."""
    is_x3d = path.lower().endswith(".x3d")
    argv = ["tovrmlx3d", path, "--encoding", "classic" if is_x3d else "xml", "--no-x3d-extensions"]
    if path.lower().endswith(".wrl"):
        argv.insert(2, "--force-x3d")
    try:
        with open(twin, "wb") as out:
            r = subprocess.run(argv, stdout=out, stderr=subprocess.PIPE, timeout=timeout_s)
    except subprocess.TimeoutExpired:
        return "timeout", f"no answer within {timeout_s:g} s"
    err = r.stderr.decode(errors="replace")
    lines = [l.strip() for l in err.splitlines() if l.strip()]
    if r.returncode != 0:
        return "no", (lines[-1] if lines else f"exit {r.returncode}")
    partly = [l for l in lines if "will skip the rest" in l]
    return ("partly", partly[0]) if partly else ("yes", lines[0] if lines else "")

def survey(tourgen, folder, scratch, rel, timeout_s):
    path = os.path.join(folder, rel)
    stem = rel + (".twin.x3dv" if rel.lower().endswith(".x3d") else ".twin.x3d")
    twin = os.path.join(scratch, stem)
    rec = {"file": rel, "tourgen": inspect(tourgen, folder, path, timeout_s)}
    rec["castle"], rec["castle_says"] = castle_twin(path, twin, timeout_s)
    rec["twin"] = inspect(tourgen, folder, twin, timeout_s) if rec["castle"] in ("yes", "partly") else None
    return rec

def agree(rec):
    a, b = rec["tourgen"], rec["twin"]
    return (b is not None and a["status"] == "loaded" and b["status"] == "loaded" and a["triangles"] == b["triangles"]
            and (a["triangles"] == 0 or not bounds_differ(a["bounds"], b["bounds"])))

def side(r):
    if r is None:
        return "no twin"
    if r["status"] == "loaded":
        return f"{r['triangles']} triangles"
    return f"{r['status']}: {r['error']}"

def summary(recs, list_agreeing):
    n = len(recs)
    ok = [r for r in recs if agree(r)]
    castle_reads = [r for r in recs if r["castle"] in ("yes", "partly")]
    refused = [r for r in castle_reads if r["tourgen"]["status"] != "loaded"]
    disagree = [r for r in castle_reads if r["tourgen"]["status"] == "loaded" and not agree(r)]
    castle_no = [r for r in recs if r["castle"] not in ("yes", "partly")]
    pct = 100.0 * len(ok) / n if n else 0.0
    print(f"{n} files (.x3d {sum(r['file'].lower().endswith('.x3d') for r in recs)}, "
          f".x3dv {sum(r['file'].lower().endswith('.x3dv') for r in recs)}, "
          f".wrl {sum(r['file'].lower().endswith('.wrl') for r in recs)})")
    print(f"Castle (tovrmlx3d) reads {len(castle_reads)} "
          f"({sum(r['castle'] == 'partly' for r in recs)} only partly: it skipped the rest of the file), "
          f"does not read {len(castle_no)}")
    print(f"both load and agree (triangles and bounds of the file and its twin): {len(ok)} = {pct:.1f} %")
    print(f"tourgen loads: {sum(r['tourgen']['status'] == 'loaded' for r in recs)}, "
          f"refuses though Castle reads: {len(refused)}, loads but its twin disagrees: {len(disagree)}")
    print(f"\ntourgen refuses, Castle reads ({len(refused)}):")
    for r in refused:
        print(f"  {r['file']}: {side(r['tourgen'])}")
    print(f"\ndisagreements, triangles of the file / of its twin ({len(disagree)}):")
    for r in disagree:
        extra = " (Castle read it only partly)" if r["castle"] == "partly" else ""
        same = r["twin"] and r["twin"]["status"] == "loaded" and r["twin"]["triangles"] == r["tourgen"]["triangles"]
        print(f"  {r['file']}: {side(r['tourgen'])} / {side(r['twin'])}{' (bounds differ)' if same else ''}{extra}")
    print(f"\nCastle does not read ({len(castle_no)}):")
    for r in castle_no:
        print(f"  {r['file']}: Castle {r['castle']}: {r['castle_says']}; tourgen: {side(r['tourgen'])}")
    if list_agreeing:
        print(f"\nagreeing ({len(ok)}):")
        for r in ok:
            print(f"  {r['file']}: {side(r['tourgen'])}")

def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[2])
    ap.add_argument("folder")
    ap.add_argument("--tourgen", default="build/release/src/cli/tourgen")
    ap.add_argument("-j", type=int, default=2, help="files surveyed at once (default 2)")
    ap.add_argument("--timeout", type=float, default=60, help="seconds a tourgen or tovrmlx3d run may take (default 60)")
    ap.add_argument("--json", help="also write every file's record here")
    ap.add_argument("--list-agreeing", action="store_true")
    a = ap.parse_args()
    if shutil.which("tovrmlx3d") is None:
        sys.exit("tovrmlx3d is not installed (Debian package view3dscene)")
    folder = os.path.abspath(a.folder)
    tourgen = os.path.abspath(a.tourgen)
    files = model_files(folder)
    scratch = tempfile.mkdtemp(prefix="browser_corpus_")
    try:
        mirror(folder, scratch)
        with concurrent.futures.ThreadPoolExecutor(max_workers=a.j) as pool:
            recs = list(pool.map(lambda rel: survey(tourgen, folder, scratch, rel, a.timeout), files))
    finally:
        shutil.rmtree(scratch)
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(recs, fh, indent=1)
    summary(recs, a.list_agreeing)

if __name__ == "__main__":
    main()
