#!/usr/bin/env python3
"""The web application in a real browser: Debian's Chromium, headless, driven by WebDriver
(chromium-driver, python3-selenium). Starts its own `d2m serve`, uploads the demo song through the
page's form, waits for the dance, and checks what a user would see: a figure on the viewer's canvas,
the figure moving while the song plays and changing pose on a seek, the beats on the timeline, and a
BVH download identical to the job's file.  Usage: test_web_app.py D2M_BINARY"""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.request

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import WebDriverWait

# Counts the pixels of the dancer (its orange limbs: red well above green, green above blue; the floor
# grid and the background are grey-blue) and a coarse 48x27 mask of where they are.
FIGURE_PIXELS = """
const c = document.getElementById('viewer');
const g = document.createElement('canvas'); g.width = c.width; g.height = c.height;
const x = g.getContext('2d'); x.drawImage(c, 0, 0);
const d = x.getImageData(0, 0, g.width, g.height).data;
const W = 48, H = 27, mask = new Array(W * H).fill(0);
let n = 0;
for (let i = 0; i < d.length; i += 4) {
  const r = d[i], gg = d[i + 1], b = d[i + 2];
  if (r > 120 && r > gg + 40 && gg > b + 15) {
    ++n;
    const p = i / 4, px = p % g.width, py = Math.floor(p / g.width);
    mask[Math.floor(py * H / g.height) * W + Math.floor(px * W / g.width)] = 1;
  }
}
return [n, mask];
"""


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


def main():
    d2m = sys.argv[1]
    for tool in ("chromium", "chromedriver"):
        if not shutil.which(tool):
            fail(f"{tool} is not installed (scripts/setup.sh installs chromium and chromium-driver)")
    work = tempfile.mkdtemp(prefix="d2m-web-")
    song = os.path.join(work, "demo-song.wav")
    subprocess.run([d2m, "demo-song", "-o", song], check=True, stdout=subprocess.DEVNULL)
    server = subprocess.Popen([d2m, "serve", "--port", "0", "--data", os.path.join(work, "data"), "--workers", "1"],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    driver = None
    try:
        line = server.stdout.readline()
        m = re.search(r"listening on (http://\S+)", line)
        if not m:
            fail("d2m serve did not start: " + line + server.stdout.read())
        base = m.group(1).rstrip("/")
        opts = webdriver.ChromeOptions()
        opts.binary_location = shutil.which("chromium")
        for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--use-gl=angle", "--use-angle=swiftshader",
                  "--enable-unsafe-swiftshader", "--autoplay-policy=no-user-gesture-required", "--window-size=1280,1000",
                  "--mute-audio"):
            opts.add_argument(a)
        driver = webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=opts)
        driver.set_script_timeout(30)
        driver.get(base + "/")
        WebDriverWait(driver, 20).until(lambda d: d.find_elements(By.CSS_SELECTOR, "#motions option"))
        driver.find_element(By.ID, "audio-input").send_keys(song)
        driver.find_element(By.ID, "variations").clear()
        driver.find_element(By.ID, "variations").send_keys("2")
        driver.find_element(By.ID, "submit").click()
        WebDriverWait(driver, 180).until(lambda d: d.execute_script("return document.body.dataset.state") in ("ready", "failed"))
        if driver.execute_script("return document.body.dataset.state") != "ready":
            fail("the page says: " + driver.find_element(By.ID, "error").text)
        job_id = re.search(r"/jobs/([0-9a-f]{32})$", driver.current_url)
        if not job_id:
            fail("the page's address is not the job's: " + driver.current_url)
        job_id = job_id.group(1)
        job = json.load(urllib.request.urlopen(f"{base}/api/jobs/{job_id}"))
        analysis = json.load(urllib.request.urlopen(f"{base}{job['files']['analysis']}"))

        # The timeline shows every beat and downbeat of the analysis.
        beats = int(driver.execute_script("return document.getElementById('timeline').dataset.beats"))
        downs = int(driver.execute_script("return document.getElementById('timeline').dataset.downbeats"))
        if beats != len(analysis["beats"]) or beats < 40:
            fail(f"the timeline shows {beats} beats, the analysis has {len(analysis['beats'])}")
        if downs != len(analysis["downbeats"]):
            fail(f"the timeline shows {downs} downbeats, the analysis has {len(analysis['downbeats'])}")

        # A figure on the canvas (give the renderer a few frames).
        time.sleep(1.0)
        n0, mask0 = driver.execute_script(FIGURE_PIXELS)
        if n0 < 500:
            fail(f"the viewer shows no figure ({n0} figure pixels)")
        # The figure is d2m's default character (the glTF the native viewer draws), dressed over the
        # dance by three.js's GLTFLoader and SkinnedMesh: its clay colour over a good part of the canvas.
        character = driver.execute_script("return document.getElementById('viewer').dataset.character")
        if not character or not character.endswith(".glb"):
            fail(f"the viewer did not load the character (dataset.character {character!r})")
        canvas_px = driver.execute_script("const c = document.getElementById('viewer'); return c.width * c.height")
        share = n0 / canvas_px
        if share < 0.02:
            fail(f"the character covers {100 * share:.1f} % of the canvas, less than 2 %")
        shot = os.path.join(os.environ.get("D2M_SCREENSHOT_DIR", work), "web-character.png")
        driver.save_screenshot(shot)
        print(f"the character {character}: {100 * share:.1f} % of the canvas; screenshot {shot}")

        # Playing the song moves the dancer: the audio clock advances and the pose follows it.
        driver.execute_script("const a = document.getElementById('audio'); a.currentTime = 8; return a.play();")
        time.sleep(0.3)
        t1 = driver.execute_script("return document.getElementById('audio').currentTime")
        _, mask1 = driver.execute_script(FIGURE_PIXELS)
        time.sleep(1.5)
        t2 = driver.execute_script("return document.getElementById('audio').currentTime")
        _, mask2 = driver.execute_script(FIGURE_PIXELS)
        if not t2 > t1 + 0.5:
            fail(f"the song does not play: currentTime {t1:.2f} -> {t2:.2f}")
        moved = sum(a != b for a, b in zip(mask1, mask2))
        if moved < 3:
            fail(f"the figure does not move while the song plays ({moved} cells changed in {t2 - t1:.2f} s)")

        # Seeking while paused changes the pose, and holding still keeps it.
        driver.execute_script("const a = document.getElementById('audio'); a.pause(); a.currentTime = 20.1;")
        time.sleep(0.6)
        _, seek_a = driver.execute_script(FIGURE_PIXELS)
        time.sleep(0.4)
        _, seek_still = driver.execute_script(FIGURE_PIXELS)
        driver.execute_script("document.getElementById('audio').currentTime = 31.7;")
        time.sleep(0.6)
        _, seek_b = driver.execute_script(FIGURE_PIXELS)
        still = sum(a != b for a, b in zip(seek_a, seek_still))
        seeked = sum(a != b for a, b in zip(seek_a, seek_b))
        if still != 0:
            fail(f"paused, the figure still moves ({still} cells)")
        if seeked < 3:
            fail(f"a seek does not change the pose ({seeked} cells)")

        # The BVH download link serves the job's file byte for byte, and it parses as BVH.
        href = driver.find_element(By.ID, "download-bvh").get_attribute("href")
        got = urllib.request.urlopen(href).read()
        on_disk = open(os.path.join(work, "data", "jobs", job_id, "dance-1.bvh"), "rb").read()
        if got != on_disk:
            fail(f"the downloaded BVH ({len(got)} bytes) differs from the job's ({len(on_disk)} bytes)")
        text = got.decode()
        frames = int(re.search(r"Frames:\s*(\d+)", text).group(1))
        if not text.startswith("HIERARCHY") or frames < 100:
            fail("the download is not a dance BVH")

        # The second variation loads and is another dance.
        driver.find_element(By.CSS_SELECTOR, "#variation-buttons button[data-variation='2']").click()
        WebDriverWait(driver, 20).until(lambda d: d.execute_script("return document.getElementById('viewer').dataset.dance").endswith("dance-2.bvh"))
        other = urllib.request.urlopen(driver.find_element(By.ID, "download-bvh").get_attribute("href")).read()
        if other == got:
            fail("variation 2 is the same dance as variation 1")
        driver.save_screenshot(os.path.join(os.environ.get("D2M_SCREENSHOT_DIR", work), "web-app.png"))
        print(f"ok: {beats} beats and {downs} downbeats on the timeline, {n0} figure pixels, "
              f"{moved} cells moved in {t2 - t1:.2f} s of playback, {seeked} on a seek, BVH {len(got)} bytes identical")
    finally:
        if driver:
            driver.quit()
        server.terminate()
        try:
            server.wait(10)
        except subprocess.TimeoutExpired:
            server.kill()
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
