#!/usr/bin/env python3
"""tourgen serve in a real browser (Debian's chromium through chromium-driver and selenium).

Starts `tourgen serve TOUR --port 0` on a free loopback port, loads the page, adds a stop by
clicking on the map, plans, plays two seconds and checks that frames arrive and change,
drags on the picture with the safe-path executor and checks that the on-line counters and
the executed path change, saves the tour and plans the saved file with `tourgen plan`.
Screenshots go to OUT_DIR. Every wait is bounded; the server is stopped at the end.

With --render (a short tour): saves and clicks "Render video", waits for the progress to end
and checks that tour.mp4, tour.wrl, tour.x3d and map.png are offered and download.

With --heights (a short tour with camera height levels): plays with the safe-path executor and
drags on the picture: a plain vertical drag leaves the camera's height as planned; a Shift +
vertical drag up raises it level by level to the top level and no further (the executor
refuses the push beyond, "out of range"), Shift + down lowers it to the bottom level the same
way (Shift pressed while the mouse is held still); the heights are the frames' (the page's
camera height readout). Then the preferred height
h0 and the fifth weight go from the page to the server and back unchanged through an edit and
a plan, and an h0 outside the levels is refused at its field.

With --hostile: what another site and a second tab can do (docs/reliability.md). Chromium maps
evil.example to 127.0.0.1 (DNS rebinding): the page there is refused, and a WebSocket from it
to the server does not open; the page's own WebSocket sends messages of ill-formed and
multi-byte text and gets a refusal each while the server goes on planning; a second tab saves
under its own name, never over the first tab's tour.

usage: browser_test.py TOURGEN TOUR OUT_DIR [--render | --hostile | --heights]
Exit status 0 pass, 1 fail, 77 skip (no chromium, chromedriver or selenium here).
"""
import json
import os
import re
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time

SKIP = 77


def main():
    if len(sys.argv) not in (4, 5) or (len(sys.argv) == 5 and sys.argv[4] not in ("--render", "--hostile", "--heights")):
        print(__doc__)
        return 2
    tourgen, tour, out_dir = sys.argv[1:4]
    render_only = len(sys.argv) == 5 and sys.argv[4] == "--render"
    hostile_only = len(sys.argv) == 5 and sys.argv[4] == "--hostile"
    heights_only = len(sys.argv) == 5 and sys.argv[4] == "--heights"
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
        from selenium.webdriver.common.action_chains import ActionChains
        from selenium.webdriver.common.by import By
        from selenium.webdriver.common.keys import Keys
        from selenium.webdriver.support.ui import Select
    except ImportError:
        print("SKIP: python3-selenium is not installed (tools/deps/install-debian.sh installs it)")
        return SKIP
    chromium = shutil.which("chromium")
    driver_exe = shutil.which("chromedriver")
    if not chromium or not driver_exe:
        print("SKIP: chromium or chromedriver is not installed (tools/deps/install-debian.sh installs them)")
        return SKIP

    os.makedirs(out_dir, exist_ok=True)
    scratch = tempfile.mkdtemp(prefix="browser-", dir=out_dir)  # made here, removed here
    serve_out = os.path.join(scratch, "serve")
    server = subprocess.Popen([tourgen, "serve", tour, "--port", "0", "--print-port", "--out", serve_out],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    driver = None
    figures = {}
    try:
        port_line = server.stdout.readline().strip()
        if not port_line.isdigit():
            print("FAIL: tourgen serve did not print its port:", port_line, server.stderr.read())
            return 1
        url = "http://127.0.0.1:%s/" % port_line

        opts = webdriver.ChromeOptions()
        opts.binary_location = chromium
        for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                  "--window-size=1500,1100", "--no-first-run", "--disable-extensions",
                  "--disable-background-networking", "--disable-component-update",
                  "--host-resolver-rules=MAP evil.example 127.0.0.1"):
            opts.add_argument(a)
        driver = webdriver.Chrome(service=Service(driver_exe), options=opts)
        driver.set_page_load_timeout(30)
        driver.set_script_timeout(30)
        driver.get(url)

        def js(expr):
            return driver.execute_script("return " + expr)

        def wait_for(expr, seconds, what):
            end = time.time() + seconds
            while time.time() < end:
                if js(expr):
                    return True
                time.sleep(0.05)
            raise AssertionError("timed out after %g s waiting for %s (%s); page errors: %s"
                                 % (seconds, what, expr, js("window.tourgen && window.tourgen.errors")))

        wait_for("window.tourgen && window.tourgen.planned && window.tourgen.view", 60, "the first plan")
        if render_only:
            return render_video(driver, js, wait_for, out_dir, By)
        if hostile_only:
            return hostile_pages(driver, js, wait_for, out_dir, By, port_line, url, serve_out)
        if heights_only:
            return height_drags(driver, js, wait_for, out_dir, By, ActionChains, Keys, Select, tourgen, scratch)
        driver.save_screenshot(os.path.join(out_dir, "serve-1-planned.png"))
        stops_before = js("window.tourgen.planned.stops.length")
        print("planned the tour: %d stops, %.1f s" % (stops_before, js("window.tourgen.planned.duration")))

        # Add a stop by clicking on the map: a point the guide walks through (free floor).
        mid = js("window.tourgen.planned.guide[Math.floor(window.tourgen.planned.guide.length * 0.6)]")
        canvas = driver.find_element(By.ID, "map")
        off = driver.execute_script(
            """const v = window.tourgen.view, c = arguments[0], r = c.getBoundingClientRect();
               const px = v.left + (arguments[1] - v.u0) * v.scale, py = v.top + (v.v_top + arguments[2]) * v.scale;
               return [px * r.width / c.width - r.width / 2, py * r.height / c.height - r.height / 2];""",
            canvas, mid[0], mid[1])
        t_click = time.time()
        ActionChains(driver).move_to_element_with_offset(canvas, int(round(off[0])), int(round(off[1]))).click().perform()
        wait_for("window.tourgen.planned && window.tourgen.planned.stops.length == %d" % (stops_before + 1), 30,
                 "the plan with the added stop")
        figures["replan_after_click_s"] = time.time() - t_click
        print("added a stop at (%.2f, %.2f) by clicking; re-planned in %.2f s (click to paths on the map)"
              % (mid[0], mid[1], figures["replan_after_click_s"]))

        # Play two seconds: frames arrive and change.
        driver.find_element(By.ID, "play").click()
        time.sleep(2.0)
        # A slow machine (a sanitizer build, other tests beside) may need longer for the first
        # frames (the scene goes to the renderer once); the clock runs on regardless.
        wait_for("window.tourgen.framesReceived >= 3", 60, "three frames")
        n = js("window.tourgen.framesReceived")
        sizes = js("window.tourgen.frameSizes")
        last_n = js("window.tourgen.lastFrameN")
        driver.save_screenshot(os.path.join(out_dir, "serve-2-playing.png"))
        # How many arrive depends on the machine (the renderer is at llvmpipe's floor, and
        # ctest runs other tests beside this one); that they arrive, change and follow the
        # tour's clock (frames dropped, not slowed) does not.
        assert len(set(sizes)) > 1, "the frames did not change (all %d bytes)" % sizes[0]
        assert last_n >= 30, "the tour's clock did not keep time: frame %d after 2 s at 30 frames/s" % last_n
        print("played 2 s or more: %d frames arrived, last frame number %d, %d distinct sizes" % (n, last_n, len(set(sizes))))
        driver.find_element(By.ID, "pause").click()

        # Drag with the paper's safe-path executor.
        Select(driver.find_element(By.ID, "online")).select_by_value("safe-path")
        wait_for("window.tourgen.tour && window.tourgen.tour.online == 'safe-path'", 10, "the drag mode")
        driver.find_element(By.ID, "play").click()
        wait_for("window.tourgen.online != null", 20, "on-line counters")
        before = js("JSON.parse(JSON.stringify(window.tourgen.online))")
        executed_before = js("window.tourgen.executed.length")
        picture = driver.find_element(By.ID, "picture-box")
        chain = ActionChains(driver).click_and_hold(picture)
        for k in range(20):  # right and up, held: farther and more alpha, one push per step
            chain = chain.move_by_offset(6, -3).pause(0.05)
        chain.pause(1.0).release().perform()
        for k in range(8):  # short drags, each timed from its first message to its first push
            dx = 60 if k % 2 == 0 else -60
            ActionChains(driver).click_and_hold(picture).move_by_offset(dx, 0).pause(0.4).release().perform()
            time.sleep(0.3)
        time.sleep(0.5)
        after = js("JSON.parse(JSON.stringify(window.tourgen.online))")
        executed_after = js("window.tourgen.executed.length")
        effects = js("window.tourgen.dragEffectMs")
        driver.save_screenshot(os.path.join(out_dir, "serve-3-dragged.png"))
        assert after["pushes"] > before["pushes"], "the drag made no pushes: %s -> %s" % (before, after)
        assert after["accepted"] + after["refused"] > before["accepted"] + before["refused"], \
            "the executor decided no push: %s -> %s" % (before, after)
        assert executed_after > executed_before, "the executed path did not grow"
        print("dragged: pushes %d -> %d, accepted %d, refused %d, executed path %d -> %d points"
              % (before["pushes"], after["pushes"], after["accepted"], after["refused"], executed_before, executed_after))
        if effects:
            figures["drag_effect_ms"] = {"n": len(effects), "median": statistics.median(effects), "max": max(effects)}
            print("a drag's first message to the first frame counting its push: median %.0f ms, max %.0f ms over %d drags"
                  % (statistics.median(effects), max(effects), len(effects)))
        driver.find_element(By.ID, "pause").click()

        # Steer: the arrow keys walk the guide, the receding camera follows.
        driver.find_element(By.ID, "steer").click()
        wait_for("window.tourgen.state && window.tourgen.state.steering && window.tourgen.steer", 20, "steering")
        g0 = js("window.tourgen.steerTrail[window.tourgen.steerTrail.length - 1][0]")
        ActionChains(driver).key_down(Keys.ARROW_UP).pause(1.0).key_down(Keys.ARROW_LEFT).pause(0.8) \
            .key_up(Keys.ARROW_LEFT).pause(0.7).key_up(Keys.ARROW_UP).perform()
        time.sleep(0.3)
        trail = js("window.tourgen.steerTrail.length")
        g1 = js("window.tourgen.steerTrail[window.tourgen.steerTrail.length - 1][0]")
        steer = js("window.tourgen.steer")
        driver.save_screenshot(os.path.join(out_dir, "serve-4-steering.png"))
        moved = ((g1[0] - g0[0]) ** 2 + (g1[1] - g0[1]) ** 2) ** 0.5
        assert trail >= 3, "only %d steering frames" % trail
        assert moved > 0.5, "the arrow keys did not walk the guide (moved %.2f m)" % moved
        print("steered 2.5 s with the arrow keys: the guide walked %.1f m, %d frames, lost sight %d times"
              % (moved, trail, steer["lost_moments"]))
        driver.find_element(By.ID, "steer").click()
        wait_for("window.tourgen.state && !window.tourgen.state.steering", 10, "steering off")

        # Save, then plan the saved file with tourgen plan.
        name = driver.find_element(By.ID, "save-name")
        proposed = name.get_attribute("value")
        assert re.fullmatch(r"[A-Za-z0-9_-]+-[0-9]+", proposed), "the page's own save name, got %r" % proposed
        name.clear()
        name.send_keys("browser_test")
        driver.find_element(By.ID, "save").click()
        wait_for("window.tourgen.saved != null", 20, "the saved tour")
        saved = js("window.tourgen.saved.file")
        plan_out = os.path.join(scratch, "plan")
        r = subprocess.run([tourgen, "plan", saved, "--out", plan_out], capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, "tourgen plan of the saved tour exited %d: %s" % (r.returncode, r.stderr)
        with open(os.path.join(plan_out, "report.json")) as f:
            report = json.load(f)
        planned_stops = report["guide"]["stops"]
        planned_stops = len(planned_stops) if isinstance(planned_stops, list) else planned_stops
        assert planned_stops == stops_before + 1, \
            "tourgen plan of the saved tour has %s stops, the page %d" % (planned_stops, stops_before + 1)
        print("saved %s; tourgen plan of it: exit 0, %d stops" % (saved, planned_stops))
        driver.save_screenshot(os.path.join(out_dir, "serve-5-saved.png"))
        with open(os.path.join(out_dir, "serve-figures.json"), "w") as f:
            json.dump(figures, f, indent=1)
        print("PASS")
        return 0
    except AssertionError as e:
        if driver:
            driver.save_screenshot(os.path.join(out_dir, "serve-failed.png"))
        print("FAIL:", e)
        return 1
    finally:
        if driver:
            driver.quit()
        server.send_signal(signal.SIGINT)
        try:
            server.wait(timeout=20)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()
            print("FAIL: tourgen serve did not stop within 20 s of Ctrl-C")
        shutil.rmtree(scratch, ignore_errors=True)


def render_video(driver, js, wait_for, out_dir, By):
    """Render video: saved first, tourgen run in the background, its files offered."""
    name = driver.find_element(By.ID, "save-name")
    name.clear()
    name.send_keys("render_test")
    driver.find_element(By.ID, "render").click()  # saves first, then renders
    wait_for("window.tourgen.saved != null", 20, "the saved tour")
    wait_for("window.tourgen.render && window.tourgen.render.state != 'running'", 240, "the render to end")
    r = js("window.tourgen.render")
    driver.save_screenshot(os.path.join(out_dir, "serve-render.png"))
    assert r["state"] == "done", "the render ended %s: %s" % (r["state"], r.get("message"))
    names = sorted(f["name"] for f in r["files"])
    assert names == ["map.png", "tour.mp4", "tour.wrl", "tour.x3d"], "offered: %s" % names
    links = js("Array.from(document.querySelectorAll('#downloads a')).map((a) => a.textContent)")
    for n in names:
        assert n in links, "no download link for %s (links: %s)" % (n, links)
    sizes = driver.execute_async_script(
        """const done = arguments[arguments.length - 1];
           Promise.all(window.tourgen.render.files.map((f) => fetch(f.url).then((r) => r.ok ? r.arrayBuffer() : null)))
             .then((bufs) => done(bufs.map((b) => b ? b.byteLength : -1)));""")
    assert all(n > 100 for n in sizes), "downloads: %s bytes" % sizes
    print("rendered the saved tour in the background; offered and downloaded: %s"
          % ", ".join("%s %d bytes" % (f["name"], n) for f, n in zip(r["files"], sizes)))
    print("PASS")
    return 0


def height_drags(driver, js, wait_for, out_dir, By, ActionChains, Keys, Select, tourgen, scratch):
    """Shift + vertical drags change the camera's height level by level, clamped at the levels' ends."""
    levels = js("window.tourgen.tour.camera.height_levels")
    assert levels, "the page was not told the tour's camera height levels: %s" % js("window.tourgen.tour.camera")
    lo, hi, step, neutral = levels["min"], levels["max"], levels["step"], levels["neutral"]
    eps = 1e-3
    Select(driver.find_element(By.ID, "online")).select_by_value("safe-path")
    wait_for("window.tourgen.tour && window.tourgen.tour.online == 'safe-path'", 10, "the drag mode")
    driver.find_element(By.ID, "play").click()
    wait_for("window.tourgen.online != null && window.tourgen.cameraH != null", 20, "frames with on-line counters")
    h_planned = js("window.tourgen.cameraH")
    assert abs(h_planned - neutral) < eps, "the plan's height %.3f m, the tour's neutral level %.3f m" % (h_planned, neutral)
    readout = js("document.getElementById('camera-height').textContent")
    assert "%.2f m" % neutral in readout, "the camera height readout says %r" % readout
    picture = driver.find_element(By.ID, "picture-box")

    def held_drag(dy_px, shift, hold_s, shift_when_still=False):
        """Presses, moves vertically by dy_px in 8 steps, holds; returns the frames' heights and the
        counters from the press to just before the release (the push is held until then).
        shift_when_still: Shift goes down after the moves, while the mouse is held still; the frames
        from then on only are returned, those before checked to keep the height."""
        n0 = js("window.tourgen.lastFrameN")
        before = js("JSON.parse(JSON.stringify(window.tourgen.online))")
        chain = ActionChains(driver, duration=40)  # each pointer move 40 ms (selenium's default: 250)
        if shift and not shift_when_still:
            chain = chain.key_down(Keys.SHIFT)
        chain = chain.click_and_hold(picture)
        for k in range(8):
            chain = chain.move_by_offset(0, dy_px / 8).pause(0.03)
        if shift and shift_when_still:
            chain.pause(0.5).perform()  # the button stays down between the two action lists
            pre = js("window.tourgen.heights.filter((e) => e[0] > %d)" % n0)
            assert len(pre) >= 3 and all(abs(f[1] - pre[0][1]) < eps for f in pre), \
                "a vertical drag before Shift changed the height: %s" % pre
            n0 = pre[-1][0]
            chain = ActionChains(driver).key_down(Keys.SHIFT)
        chain.pause(hold_s).perform()
        frames = js("window.tourgen.heights.filter((e) => e[0] > %d)" % n0)
        held = js("JSON.parse(JSON.stringify(window.tourgen.online))")
        text = js("document.getElementById('camera-height').textContent")
        end = ActionChains(driver).release()
        if shift:
            end = end.key_up(Keys.SHIFT)
        end.perform()
        assert len(frames) >= 5, "only %d frames during a %.1f s drag" % (len(frames), hold_s)
        assert held["pushes"] > before["pushes"], "the drag made no pushes: %s -> %s" % (before, held)
        return frames, before, held, text

    def decided(frames):
        """(decision, height before, height after) of each step seen whole: during a drag frame n
        (one per time step: fps 10, dt 0.1 s) shows step n, and its message the executor's decision
        of step n + 1, which frame n + 1 shows. Pairs with a frame skipped between are left out."""
        out = []
        for a, b in zip(frames, frames[1:]):
            if b[0] == a[0] + 1 and a[2] == a[0] + 1 and b[2] == b[0] + 1:
                out.append(("no push" if a[4] else a[3], a[1], b[1]))
        return out

    # A plain vertical drag pushes alpha: the height stays the planned one.
    frames, before, held, _ = held_drag(-48, False, 1.0)
    heights = [f[1] for f in frames]
    assert all(abs(h - h_planned) < eps for h in heights), "a drag without Shift changed the height: %s" % heights
    assert held["accepted"] > before["accepted"], "the executor accepted no push in alpha: %s -> %s" % (before, held)
    print("plain vertical drag: %d pushes, %d accepted, %d frames, height %.2f m throughout"
          % (held["pushes"] - before["pushes"], held["accepted"] - before["accepted"], len(heights), h_planned))
    time.sleep(0.3)

    # Shift + up: each accepted push one level up, to the top. A push beyond it is refused as out
    # of range and, as the executor does with any refused push, cancelled: that step is the safe
    # path's (a level back towards the plan), and the next push raises it again. Never above.
    # Other refusals (collision, no way back: the hall's overhead beams) follow the safe path too.
    def to_the_end(sign, end, hold_s, shift_when_still=False):
        h_start = js("window.tourgen.cameraH")
        frames, before, held, text = held_drag(-48 * sign, True, hold_s, shift_when_still)
        heights = [f[1] for f in frames]
        steps = decided(frames)
        while shift_when_still and steps and steps[0][0] == "accepted" and abs(steps[0][1] - steps[0][2]) < eps:
            steps.pop(0)  # pushes in alpha decided before the page's message with Shift arrived
        assert all(sign * (h - end) < eps for h in heights), "the camera went beyond the level %.3f m: %s" % (end, heights)
        assert any(abs(h - end) < eps for h in heights), "held long enough, the camera did not reach the level %.3f m: %s" % (end, heights)
        pushed = [(a, b) for d, a, b in steps if d == "accepted"]
        beyond = [(a, b) for d, a, b in steps if d == "out of range"]
        assert pushed and all(abs(b - a - sign * step) < eps for a, b in pushed), \
            "an accepted Shift-drag push did not move the camera one level %s: %s" % ("up" if sign > 0 else "down", steps)
        assert beyond and all(abs(a - end) < eps for a, b in beyond), \
            "the pushes refused as out of range were not those from the level %.3f m: %s" % (end, steps)
        assert all(abs(b - a) < step + eps for d, a, b in steps), "a step moved more than one level: %s" % steps
        assert held["out_of_range"] > before["out_of_range"], (before, held)
        assert re.fullmatch(r"camera height \d+\.\d\d m, level \d+ of %d \(%g\.\.%g m\)" % (round((hi - lo) / step) + 1, lo, hi), text), \
            "the camera height readout says %r" % text
        print("Shift + drag %s: %.2f -> %.2f m; of %d steps seen whole, %d accepted pushes each one level, %d refused "
              "as out of range from %.2f m, %d other; readout %r"
              % ("up" if sign > 0 else "down", h_start, end, len(steps), len(pushed), len(beyond), end,
                 len(steps) - len(pushed) - len(beyond), text))
        return text

    text = to_the_end(+1, hi, 1.2)
    driver.save_screenshot(os.path.join(out_dir, "serve-heights-top.png"))
    time.sleep(0.3)
    # Down, with Shift pressed only once the mouse is held still: the page switches at once.
    to_the_end(-1, lo, 1.4, shift_when_still=True)
    driver.find_element(By.ID, "pause").click()
    driver.save_screenshot(os.path.join(out_dir, "serve-heights.png"))

    # h0 and w5 round trip: an edit sets them, the page's own Plan sends them back unchanged.
    h0 = hi  # neither the neutral level nor a window's default
    driver.execute_script("""const p = window.tourgen.tour.preferences.map((w) => Object.assign({}, w, {h0: arguments[0], w: [1, 1, 1, 1, 2]}));
                             window.tourgen.planned = null; ws.send(JSON.stringify({type: 'edit', preferences: p}));""", h0)
    wait_for("window.tourgen.tour.preferences[0].h0 == %r" % h0, 10, "the edited h0")
    driver.find_element(By.ID, "plan").click()
    wait_for("window.tourgen.planned != null", 30, "the plan after the edit")
    prefs = js("window.tourgen.tour.preferences")
    assert all(abs(p["h0"] - h0) < 1e-9 and p["w"] == [1, 1, 1, 1, 2] for p in prefs), \
        "the page's Plan lost h0 %.2f or w5 2: %s" % (h0, prefs)
    errors = js("window.tourgen.errors.length")
    driver.execute_script("ws.send(JSON.stringify({type: 'edit', preferences: [{from: 0, to: 1000, h0: %r}]}))" % (hi + step))
    wait_for("window.tourgen.errors.length > %d" % errors, 10, "the refusal of an h0 above the levels")
    refusal = js("window.tourgen.errors[window.tourgen.errors.length - 1]")
    assert "preferences[0].h0" in refusal, "the refusal of h0 %.2f m: %r" % (hi + step, refusal)
    print("h0 %.2f m and w5 2 kept through an edit and the page's Plan; h0 %.2f m refused: %r" % (h0, hi + step, refusal))
    # Saved as the page holds it: the file has them, and tourgen plan reads it.
    name = driver.find_element(By.ID, "save-name")
    name.clear()
    name.send_keys("heights_test")
    driver.find_element(By.ID, "save").click()
    wait_for("window.tourgen.saved != null", 20, "the saved tour")
    saved = js("window.tourgen.saved.file")
    with open(saved) as f:
        text = f.read()
    assert re.search(r"h0: %g, w: \[1, 1, 1, 1, 2\]" % h0, text), "the saved tour lost h0 or w5:\n%s" % text
    r = subprocess.run([tourgen, "plan", saved, "--out", os.path.join(scratch, "plan")], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, "tourgen plan of the saved tour exited %d: %s" % (r.returncode, r.stderr)
    print("saved %s with h0 %g and w5 2; tourgen plan of it: exit 0" % (os.path.basename(saved), h0))
    print("PASS")
    return 0


def hostile_pages(driver, js, wait_for, out_dir, By, port, url, serve_out):
    """Another site (DNS rebinding), ill-formed messages from the page, a second tab's save."""
    # The page's own WebSocket: each message gets a refusal, and the server goes on.
    messages = [  # JavaScript expressions of the text sent
        """'{"type":"' + '\\u00e9'.repeat(30) + '"}'""",            # quoted: once cut inside a character
        """'{"type":"hello","' + '\\u00e9'.repeat(30) + '":1}'""",  # an unknown key of 30 x e-acute
        """'{"type":"seek","t":"a' + '\\u20ac'.repeat(20) + '"}'""",  # a value quoted in the refusal
        """'{"type":"save","name":"' + String.fromCharCode(0xD800) + '"}'""",  # a lone surrogate: sent as U+FFFD
    ]
    before = js("window.tourgen.errors.length")
    for m in messages:
        driver.execute_script("ws.send(%s)" % m)
    wait_for("window.tourgen.errors.length >= %d" % (before + len(messages)), 20, "a refusal of each message")
    refusals = js("window.tourgen.errors.slice(%d)" % before)
    driver.execute_script("window.tourgen.planned = null; ws.send(JSON.stringify({type: 'plan'}))")
    wait_for("window.tourgen.planned != null", 60, "a plan after the hostile messages")
    print("%d ill-formed and multi-byte messages refused (e.g. %r); the server planned after them"
          % (len(messages), refusals[0][:60]))

    # A second tab saves under its own name; the first tab's tour is not written over.
    first = driver.current_window_handle
    name_a = js("document.getElementById('save-name').value")
    driver.find_element(By.ID, "save").click()
    wait_for("window.tourgen.saved != null", 20, "the first tab's save")
    saved_a = js("window.tourgen.saved.file")
    driver.switch_to.new_window("tab")
    driver.get(url)
    wait_for("window.tourgen && window.tourgen.planned", 60, "the second tab's plan")
    name_b = js("document.getElementById('save-name').value")
    assert name_a != name_b, "both tabs offer to save as %r" % name_a
    driver.find_element(By.ID, "save").click()
    wait_for("window.tourgen.saved != null", 20, "the second tab's save")
    saved_b = js("window.tourgen.saved.file")
    assert saved_a != saved_b and os.path.isfile(saved_a) and os.path.isfile(saved_b), (saved_a, saved_b)
    # The second tab typing the first tab's name is refused, and the first tab's file stays.
    with open(saved_a) as f:
        text_a = f.read()
    name = driver.find_element(By.ID, "save-name")
    name.clear()
    name.send_keys(name_a)
    errors = js("window.tourgen.errors.length")
    driver.find_element(By.ID, "save").click()
    wait_for("window.tourgen.errors.length > %d" % errors, 20, "the refusal of another tab's name")
    with open(saved_a) as f:
        assert f.read() == text_a, "the first tab's tour was written over"
    print("two tabs saved as %s and %s; the second was refused the first's name: %r"
          % (name_a, name_b, js("window.tourgen.errors[window.tourgen.errors.length - 1]")))
    driver.close()
    driver.switch_to.window(first)

    # DNS rebinding: evil.example resolves to 127.0.0.1 and sends its own name.
    driver.get("http://evil.example:%s/" % port)
    body = js("document.body ? document.body.innerText : ''")
    assert "answers only requests addressed to" in body, "evil.example was served: %r" % body[:200]
    assert not js("document.getElementById('map')"), "the page was served to evil.example"
    opened = driver.execute_async_script(
        """const done = arguments[arguments.length - 1];
           const results = [];
           const urls = ['ws://evil.example:' + arguments[0] + '/ws', 'ws://127.0.0.1:' + arguments[0] + '/ws'];
           let left = urls.length;
           for (const u of urls) {
             const w = new WebSocket(u);
             let settled = false;
             const end = (r) => { if (settled) return; settled = true; results.push(u + ' ' + r); if (--left === 0) done(results); };
             w.onopen = () => { end('opened'); w.close(); };
             w.onerror = () => end('refused');
             w.onclose = () => end('refused');
             setTimeout(() => end('no answer'), 10000);
           }""", port)
    assert all(r.endswith("refused") for r in opened), "WebSockets from evil.example: %s" % opened
    print("evil.example (mapped to 127.0.0.1): page refused (%r), WebSockets from it: %s" % (body.strip()[:60], opened))
    driver.save_screenshot(os.path.join(out_dir, "serve-hostile.png"))
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
