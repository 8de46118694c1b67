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
A VRML 1.0 (or Inventor) .wrl gets no twin (tovrmlx3d writes no X3D of it): only whether both
read it. A model without a surface ("the model has no triangles") counts as loaded with 0 triangles.
Prints a summary: the files, how many both load and agree (same triangles, bounds within 1e-4
of the size), the files tourgen refuses though Castle reads them fully (with tourgen's first
error), the disagreements (triangles original / twin), each list also grouped by message, the
files Castle reads only partly (it stops at an error: its twin is part of the scene) and the
files Castle does not read.
Not run in CI: a survey for the documentation. Each program run is limited to --timeout seconds.

Example (from the repository's top folder, after the build):
  python3 tools/corpus/browser_corpus.py /tmp/s10/demo-models -j 2 --json /tmp/s10/demo-models.json
"""
import argparse, concurrent.futures, json, os, re, shutil, subprocess, sys, tempfile, time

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
            b = j["bounds_m"]  # null for a model of no triangles
            rec.update(status="loaded", triangles=j["triangles"], bounds=b and {"min": b["min"], "max": b["max"]})
        except (ValueError, KeyError, TypeError) as e:
            rec.update(status="exit 0, no JSON", error=str(e))
        return rec
    rec["error"] = first_error(err).replace(path, os.path.basename(path))
    if r.returncode == 2 and NO_SURFACE in err:
        rec.update(status="loaded", triangles=0)
    else:
        rec["status"] = "refused" if r.returncode == 2 else f"exit {r.returncode}"
    return rec

def vrml1(path):
    """True for a VRML 1.0 or Inventor file: tovrmlx3d writes no valid X3D of those (its --help)."""
    with open(path, "rb") as fh:
        head = fh.read(32)
    return head.startswith(b"#VRML V1.0") or head.startswith(b"#Inventor")

def run_castle(argv, out_path, timeout_s):
    """(exit status or None on timeout, stderr lines); up to two retries, 2 s apart, when it could
    not open the file ("Try again": seen on grass_flowers.x3d of demo-models within a survey, never
    when run alone)."""
    for attempt in (1, 2, 3):
        if attempt > 1:
            time.sleep(2)
        try:
            with open(out_path, "wb") as out:
                r = subprocess.run(argv, stdout=out, stderr=subprocess.PIPE, timeout=timeout_s)
        except subprocess.TimeoutExpired:
            return None, [f"no answer within {timeout_s:g} s"]
        lines = [l.strip() for l in r.stderr.decode(errors="replace").splitlines() if l.strip()]
        if r.returncode == 0 or attempt == 3 or not any("Try again" in l for l in lines):
            return r.returncode, lines

def castle_twin(path, twin, timeout_s):
    """Writes the twin (none for VRML 1.0: Castle reads it and writes VRML 1.0, discarded);
    returns (reads: yes|partly|no|timeout, Castle's first warning, or its error)."""
    low = path.lower()
    argv = ["tovrmlx3d", path, "--encoding", "classic" if low.endswith(".x3d") else "xml", "--no-x3d-extensions"]
    old = low.endswith(".wrl") and vrml1(path)
    if low.endswith(".wrl"):
        argv = ["tovrmlx3d", path] if old else argv[:2] + ["--force-x3d"] + argv[2:]
    status, lines = run_castle(argv, os.devnull if old else twin, timeout_s)
    if status is None:
        return "timeout", lines[0]
    if status != 0:
        return "no", (lines[-1] if lines else f"exit {status}")
    partly = [l for l in lines if "will skip the rest" in l]
    return ("partly", partly[0]) if partly else ("yes", lines[0] if lines else "")

def survey(tourgen, folder, scratch, rel, timeout_s):
    path = os.path.join(folder, rel)
    twin = os.path.join(scratch, rel + (".twin.x3dv" if rel.lower().endswith(".x3d") else ".twin.x3d"))
    rec = {"file": rel, "tourgen": inspect(tourgen, folder, path, timeout_s), "vrml1": rel.lower().endswith(".wrl") and vrml1(path)}
    rec["castle"], rec["castle_says"] = castle_twin(path, twin, timeout_s)
    has_twin = rec["castle"] in ("yes", "partly") and not rec["vrml1"]
    # The twin's asset root holds both trees: its links resolve into FOLDER, and a file it names
    # that exists nowhere must be as missing for it as for the original (not outside its root).
    rec["twin"] = inspect(tourgen, os.path.commonpath([folder, scratch]), twin, timeout_s) if has_twin else None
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

def message_kind(rec, r):
    """A refusal's message without its file, line and numbers (to group alike refusals); an
    error in another file than the one surveyed (an Inline's) says so."""
    m = re.match(r"^(.*?):(\d+:)? ?error: (.*)$", r["error"])
    if not m:
        return r["error"]
    where = "" if os.path.basename(m.group(1)).startswith(os.path.basename(rec["file"])) else "[in an inlined file] "
    return where + re.sub(r"(?<![\w.])\d+(\.\d+)?(?![\w.])", "N", m.group(3))

def print_groups(title, recs, key):
    groups = {}
    for r in recs:
        groups.setdefault(key(r), []).append(r["file"])
    print(f"\n{title}, grouped ({len(groups)} kinds):")
    for k, files in sorted(groups.items(), key=lambda kv: (-len(kv[1]), kv[0])):
        print(f"  {len(files):3d}  {k[:220]}\n         e.g. {files[0]}")

def summary(recs, list_agreeing):
    n = len(recs)
    ok = [r for r in recs if agree(r)]
    full = [r for r in recs if r["castle"] == "yes"]
    partly = [r for r in recs if r["castle"] == "partly"]
    castle_no = [r for r in recs if r["castle"] not in ("yes", "partly")]
    twins = [r for r in recs if r["twin"] is not None]
    refused = [r for r in full if r["tourgen"]["status"] != "loaded"]
    disagree = [r for r in full if r["tourgen"]["status"] == "loaded" and r["twin"] is not None and not agree(r)]
    v1 = [r for r in recs if r["vrml1"]]
    ext = lambda e: sum(r["file"].lower().endswith(e) for r in recs)
    print(f"{n} files (.x3d {ext('.x3d')}, .x3dv {ext('.x3dv')}, .wrl {ext('.wrl')}, of which VRML 1.0 {len(v1)}: "
          "no twin, tovrmlx3d writes no X3D of VRML 1.0)")
    print(f"Castle (tovrmlx3d) reads {len(full)} fully, {len(partly)} only partly (it stops at an error and "
          f"skips the rest of the file), not at all {len(castle_no)}")
    print(f"tourgen loads {sum(r['tourgen']['status'] == 'loaded' for r in recs)}, refuses "
          f"{sum(r['tourgen']['status'] != 'loaded' for r in recs)}")
    pct = lambda a, b: f"{100.0 * a / b:.1f} %" if b else "-"
    print(f"both load and agree (the file and its twin: triangles, bounds within 1e-4 of the size): {len(ok)} "
          f"of {len(twins)} files with a twin = {pct(len(ok), len(twins))} ({pct(len(ok), n)} of all files)")
    print(f"tourgen refuses though Castle reads it fully: {len(refused)}; tourgen loads but the twin disagrees: "
          f"{len(disagree)} (Castle reads fully)")
    print(f"\ntourgen refuses, Castle reads fully ({len(refused)}):")
    for r in refused:
        print(f"  {r['file']}: {side(r['tourgen'])}")
    print_groups("tourgen refuses, Castle reads fully", refused, lambda r: message_kind(r, r["tourgen"]))
    print(f"\ndisagreements (Castle reads fully), triangles of the file / of its twin ({len(disagree)}):")
    for r in disagree:
        same = r["twin"]["status"] == "loaded" and r["twin"]["triangles"] == r["tourgen"]["triangles"]
        print(f"  {r['file']}: {side(r['tourgen'])} / {side(r['twin'])}{' (bounds differ)' if same else ''}")
    print_groups("disagreements", disagree, lambda r: "twin " + (message_kind(r, r["twin"]) if r["twin"]["status"] != "loaded"
                 else f"loads, {'same' if r['twin']['triangles'] == r['tourgen']['triangles'] else 'other'} triangles"))
    print(f"\nCastle reads only partly ({len(partly)}): Castle's error; tourgen; its load of Castle's partial twin")
    for r in partly:
        says = re.sub(r"^tovrmlx3d: Warning: VRML/X3D: Error when reading, will skip the rest of X3D file: ", "", r["castle_says"])
        print(f"  {r['file']}: Castle: {says[:200]}; tourgen: {side(r['tourgen'])}; twin: {side(r['twin'])}")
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
