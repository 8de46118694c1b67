#!/usr/bin/env python3
"""tools/hostile/run.py TOURGEN [--timeout S] [--only NAME,...] [--keep DIR]

Writes the hostile inputs of docs/reliability.md ("A hostile run") into a scratch folder,
runs tourgen on each, and prints one Markdown row per case: the exit status, the wall time,
the peak memory of tourgen and its children (wait4's ru_maxrss) and the first error or
warning tourgen printed (else its first line). Each case is stopped after --timeout seconds
(default 120; "timeout" in the table).
Nothing here is a test: the tests of each case are named in docs/reliability.md.
"""
import argparse, os, shutil, signal, struct, subprocess, sys, tempfile, time, zlib

HALL = """#VRML V2.0 utf8
Transform { translation 0 -0.05 0 children Shape { geometry Box { size 20 0.1 20 } } }
Transform { translation 6 1 6 children Shape { geometry Box { size 2 2 2 } } }
"""

def tour(model, extra="", stops="    - {position: [5, 0], dwell: 1}\n", planner="best-first"):
    return f"""model: {model}
time_step: 0.1
guide:
  start: {{position: [-5, 0], heading: 0}}
  stops:
{stops}planner: {planner}
{extra}"""

def png(path, w, h):
    """A w x h RGB PNG of zeros, written row by row (a 16384² one is 783 kB)."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    comp, row, parts = zlib.compressobj(9), b"\0" * (1 + 3 * w), []
    for _ in range(h):
        parts.append(comp.compress(row))
    parts.append(comp.flush())
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)))
        f.write(chunk(b"IDAT", b"".join(parts)) + chunk(b"IEND", b""))

def write(d, name, text):
    p = os.path.join(d, name)
    os.makedirs(os.path.dirname(p), exist_ok=True)
    with open(p, "w") as f:
        f.write(text)
    return p

def cases(d, big_line_mb):
    """(name, what it is, argv after tourgen, the setup that writes the inputs)."""
    c = []
    def add(name, what, argv, setup=lambda: None):
        c.append((name, what, argv, setup))

    def proto_bomb():
        levels = ["PROTO P0 [] { Shape { geometry Sphere {} } }"]
        for i in range(1, 10):
            levels.append(f"PROTO P{i} [] {{ Group {{ children [ " + " ".join([f"P{i-1} {{}}"] * 10) + " ] } }")
        write(d, "proto_bomb.wrl", "#VRML V2.0 utf8\n" + "\n".join(levels) + "\nP9 {}\n")
    add("proto-bomb", "VRML97 PROTO nested 9 levels, 10 instances each (10⁹ spheres)",
        ["inspect", f"{d}/proto_bomb.wrl"], proto_bomb)

    def x3d_proto_bomb():
        body = ['<ProtoDeclare name="P0"><ProtoBody><Shape><Sphere/></Shape></ProtoBody></ProtoDeclare>']
        for i in range(1, 10):
            body.append(f'<ProtoDeclare name="P{i}"><ProtoBody><Group>' +
                        f'<ProtoInstance name="P{i-1}"/>' * 10 + '</Group></ProtoBody></ProtoDeclare>')
        write(d, "proto_bomb.x3d", '<?xml version="1.0"?>\n<X3D profile="Immersive" version="3.3"><Scene>' +
              "".join(body) + '<ProtoInstance name="P9"/></Scene></X3D>\n')
    add("x3d-proto-bomb", "its X3D ProtoInstance twin", ["inspect", f"{d}/proto_bomb.x3d"], x3d_proto_bomb)

    def inline_dag():
        for i in range(14):
            kids = " ".join([f'Inline {{ url "dag{i+1}.wrl" }}'] * 4) if i < 13 else "Shape { geometry Box {} }"
            write(d, f"dag/dag{i}.wrl", f"#VRML V2.0 utf8\nGroup {{ children [ {kids} ] }}\n")
    add("inline-dag", "14 files, each inlining the next 4 times (4¹³ uses, no cycle)",
        ["inspect", f"{d}/dag/dag0.wrl"], inline_dag)

    add("text-2mb", "a Text string of 2 MB", ["inspect", f"{d}/text.wrl"],
        lambda: write(d, "text.wrl", '#VRML V2.0 utf8\nShape { geometry Text { string "' + "x" * (2 << 20) + '" } }\n'))

    def inventor_fifo():
        os.makedirs(f"{d}/iv", exist_ok=True)
        if not os.path.exists(f"{d}/iv/pipe"):
            os.mkfifo(f"{d}/iv/pipe")
        write(d, "iv/file_fifo.iv", '#Inventor V2.1 ascii\nSeparator { Cube {} File { name "pipe" } }\n')
        write(d, "iv/file_zero.iv", '#Inventor V2.1 ascii\nSeparator { Cube {} File { name "/dev/zero" } }\n')
    add("inventor-file-fifo", "an Inventor File naming a FIFO in the model's folder",
        ["inspect", f"{d}/iv/file_fifo.iv"], inventor_fifo)
    add("inventor-file-dev-zero", 'an Inventor File { name "/dev/zero" }', ["inspect", f"{d}/iv/file_zero.iv"],
        inventor_fifo)

    def texture_fifo():
        os.makedirs(f"{d}/tex", exist_ok=True)
        if not os.path.exists(f"{d}/tex/pipe.png"):
            os.mkfifo(f"{d}/tex/pipe.png")
        write(d, "tex/fifo.wrl", HALL + 'Shape { appearance Appearance { texture ImageTexture { url "pipe.png" } }'
              ' geometry Box {} }\n')
    add("texture-fifo", "an ImageTexture naming a FIFO in the model's folder", ["inspect", f"{d}/tex/fifo.wrl"],
        texture_fifo)

    def texture_16k():
        os.makedirs(f"{d}/tex", exist_ok=True)
        if not os.path.exists(f"{d}/tex/big.png"):
            png(f"{d}/tex/big.png", 16384, 16384)
        write(d, "tex/big.wrl", HALL + 'Transform { translation 0 1 3 children Shape { appearance Appearance {'
              ' texture ImageTexture { url "big.png" } } geometry Box {} } }\n')
        write(d, "tex/big.yaml", tour("big.wrl"))
    add("texture-16k", "a 16,384² PNG texture (783 kB), one frame rendered",
        ["--max-memory", "1G", "render", f"{d}/tex/big.yaml", "--out", f"{d}/out-tex", "--size", "64x36",
         "--frames", "0:1"], texture_16k)

    def render_8k():
        write(d, "hall.wrl", HALL)
        write(d, "render8k.yaml", tour("hall.wrl", "render: {size: [8192, 8192], samples: 8}\n"))
    add("render-8k-8-samples", "render.size [8192, 8192] with 8 samples",
        ["--max-memory", "1G", "render", f"{d}/render8k.yaml", "--out", f"{d}/out-8k", "--frames", "0:1"], render_8k)

    def diff_16k():
        os.makedirs(f"{d}/diff-a", exist_ok=True)
        os.makedirs(f"{d}/diff-b", exist_ok=True)
        if not os.path.exists(f"{d}/diff-a/frame_00000.png"):
            png(f"{d}/diff-a/frame_00000.png", 16384, 16384)
            shutil.copy(f"{d}/diff-a/frame_00000.png", f"{d}/diff-b/frame_00000.png")
    add("diff-16k", "diff of two 16,384² PNGs",
        ["--max-memory", "1G", "diff", f"{d}/diff-a/frame_00000.png", f"{d}/diff-b/frame_00000.png",
         "--out", f"{d}/out-diff"], diff_16k)

    def diff_fifo():
        if not os.path.exists(f"{d}/fifo.png"):
            os.mkfifo(f"{d}/fifo.png")
        png(f"{d}/small.png", 4, 4)
    add("diff-fifo", "diff whose first side is a FIFO", ["diff", f"{d}/fifo.png", f"{d}/small.png",
                                                          "--out", f"{d}/out-fifo"], diff_fifo)

    def long_line():
        write(d, "hall.wrl", HALL)
        write(d, "hall.yaml", tour("hall.wrl", "online: {mode: safe-path}\n"))
        with open(f"{d}/long.csv", "w") as f:
            f.write("t,dl,dalpha\n0,")
            block = "1" * (1 << 20)
            for _ in range(big_line_mb):
                f.write(block)
            f.write(",0\n")
    add("commands-long-line", f"a --commands file whose second line is {big_line_mb} MB",
        ["--max-memory", "1G", "plan", f"{d}/hall.yaml", "--commands", f"{d}/long.csv", "--out", f"{d}/out-long"],
        long_line)

    def many_stops():
        write(d, "hall.wrl", HALL)
        stops = ("    - &s {position: [5, 0], dwell: 1}\n    - &t {position: [-5, 0], dwell: 1}\n" +
                 "    - *s\n    - *t\n" * 49999)
        write(d, "stops.yaml", tour("hall.wrl", stops=stops))
        write(d, "stops_dwell.yaml", tour("hall.wrl", stops=stops.replace("dwell: 1", "dwell: 3600")))
    add("100k-stops", "a tour of 100,000 stops (YAML aliases)", ["plan", f"{d}/stops.yaml", "--out", f"{d}/out-s"],
        many_stops)
    add("100k-stops-dwell", "the same with dwell 3600", ["plan", f"{d}/stops_dwell.yaml", "--out", f"{d}/out-sd"])

    for name, idx in [("face-two-indices", "0 1 -1"), ("face-only-ends", "-1 -1 -1"),
                      ("index-4294967295", "0 1 4294967295"), ("index-4294967298", "0 1 4294967298"),
                      ("index-99999999999", "0 1 99999999999")]:
        add(name, f"IndexedFaceSet coordIndex [ {idx} ] on 3 points", ["inspect", f"{d}/{name}.wrl"],
            lambda name=name, idx=idx: write(d, f"{name}.wrl", "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet {"
                                              " coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] }"
                                              f" coordIndex [ {idx} ] }} }}\n"))

    def receding_box():
        write(d, "hall.wrl", HALL)
        # The camera starts 3 m behind the guide at (-8, 0); the box appears over it at t = 0.5 s.
        write(d, "receding_box.yaml", tour("hall.wrl", "online:\n  edits:\n    - {at: 0.5, box: [-9, -1, -7, 1]}\n",
                                           planner="receding"))
    add("receding-box-over-camera", "planner: receding, a box appearing over the camera",
        ["plan", f"{d}/receding_box.yaml", "--out", f"{d}/out-rb"], receding_box)

    hall = lambda: (write(d, "hall.wrl", HALL), write(d, "plain.yaml", tour("hall.wrl")))
    add("size-wraps", "--size 4294967297x1", ["run", f"{d}/plain.yaml", "--size", "4294967297x1", "--out", f"{d}/o1"],
        hall)
    add("frames-wrap", "--frames 4294967296:4294967298",
        ["render", f"{d}/plain.yaml", "--frames", "4294967296:4294967298", "--out", f"{d}/o2"], hall)
    return c

def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("tourgen")
    ap.add_argument("--timeout", type=float, default=120)
    ap.add_argument("--only", default="")
    ap.add_argument("--keep", default="", help="write the inputs here and keep them (default: a temporary folder)")
    ap.add_argument("--line-mb", type=int, default=300, help="the long --commands line, in MB (the issue's: 1500)")
    a = ap.parse_args()
    tourgen = os.path.abspath(a.tourgen)
    d = os.path.abspath(a.keep) if a.keep else tempfile.mkdtemp(prefix="tourgen-hostile-")
    os.makedirs(d, exist_ok=True)
    only = set(filter(None, a.only.split(",")))
    print(f"tourgen hostile run: {tourgen}, timeout {a.timeout:g} s, inputs in {d}\n")
    print("| case | input | exit | s | peak MB | first line |\n|---|---|---|---|---|---|")
    for name, what, argv, setup in cases(d, a.line_mb):
        if only and name not in only:
            continue
        setup()
        status, secs, peak_mb, out = measure(tourgen, argv, a.timeout)
        lines = [l for l in out.splitlines() if l.strip()]
        first = next((l for l in lines if "error:" in l or "warning:" in l), lines[0] if lines else "")
        first = first.replace("|", "\\|").replace(d, "…")
        print(f"| {name} | {what} | {status} | {secs:.2f} | {peak_mb:.0f} | {first[:160]} |", flush=True)
    if not a.keep:
        shutil.rmtree(d, ignore_errors=True)

def measure(tourgen, argv, timeout_s):
    """Runs tourgen in its own process group; returns (exit status or "timeout", wall s, peak MB, output)."""
    t0 = time.monotonic()
    with tempfile.TemporaryFile() as out:
        pid = os.fork()
        if pid == 0:
            os.setsid()
            os.dup2(out.fileno(), 1), os.dup2(out.fileno(), 2)
            fd = os.open(os.devnull, os.O_RDONLY)
            os.dup2(fd, 0)
            try:
                os.execv(tourgen, [tourgen] + argv)
            finally:
                os._exit(127)
        status = None
        while True:
            wpid, st, ru = os.wait4(pid, os.WNOHANG)
            if wpid == pid:
                break
            if time.monotonic() - t0 > timeout_s:
                os.killpg(pid, signal.SIGKILL)
                wpid, st, ru = os.wait4(pid, 0)
                status = "timeout"
                break
            time.sleep(0.02)
        secs = time.monotonic() - t0
        try:
            os.killpg(pid, signal.SIGKILL)  # a child the load left behind
        except ProcessLookupError:
            pass
        if status is None:
            status = os.waitstatus_to_exitcode(st)
            if status < 0:
                status = f"signal {-status}"
        out.seek(0)
        return status, secs, ru.ru_maxrss / 1024, out.read().decode("utf-8", "replace")

if __name__ == "__main__":
    main()
