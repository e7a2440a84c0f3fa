#!/usr/bin/env python3
"""The web application in a real browser: Debian's Chromium, headless, driven by WebDriver
(chromium-driver, python3-selenium). Starts its own `d2m serve`, uploads the demo song through the
page's form, waits for the dance, and checks what a user would see: a figure on the viewer's canvas,
the figure moving while the song plays and changing pose on a seek, the beats on the timeline, and a
BVH download identical to the job's file. Then the user's own avatars (made by make_test_avatar.py, read in
the browser through the file input): files that are not avatars are refused with the reason and the
default character stays; a VRM 0.x (through three-vrm), a VRM 1.0 and a Mixamo-named glTF rig, each resting
in an A-pose, dance the same pose as the default character (their bones point the same ways), in their
own colour, moving with the song; a troupe of three in formation, on the job's variations or in unison;
and without three-vrm on the server the avatar input is off.  Usage: test_web_app.py D2M_BINARY"""
import json
import math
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
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.support.ui import Select, WebDriverWait

# Counts the pixels of the dancer (its orange limbs: red well above green, green above blue; the floor
# grid and the background are grey-blue) and a coarse 48x27 mask of where they are. With arguments[0]
# 'green', the test avatars' pixels instead.
FIGURE_PIXELS = """
const green = arguments[0] === 'green';
const c = document.getElementById('viewer');
const g = document.createElement('canvas'); g.width = c.width; g.height = c.height;
const x = g.getContext('2d'); x.drawImage(c, 0, 0);
const d = x.getImageData(0, 0, g.width, g.height).data;
const W = 48, H = 27, mask = new Array(W * H).fill(0);
let n = 0;
for (let i = 0; i < d.length; i += 4) {
  const r = d[i], gg = d[i + 1], b = d[i + 2];
  if (green ? gg > 90 && gg > r + 40 && gg > b + 40 : r > 120 && r > gg + 40 && gg > b + 15) {
    ++n;
    const p = i / 4, px = p % g.width, py = Math.floor(p / g.width);
    mask[Math.floor(py * H / g.height) * W + Math.floor(px * W / g.width)] = 1;
  }
}
return [n, mask];
"""


# The directions of a few bones of the lead dancer (unit vectors from a joint to the next), where the
# page's stage has posed them.
BONE_DIRECTIONS = """
const b = window.d2mStage.bones(arguments[0] || 0);
const out = {};
for (const [p, c] of [['LeftUpperArm', 'LeftLowerArm'], ['LeftLowerArm', 'LeftHand'], ['RightUpperArm', 'RightLowerArm'],
                      ['RightLowerArm', 'RightHand'], ['LeftUpperLeg', 'LeftLowerLeg'], ['RightLowerLeg', 'RightFoot'],
                      ['Spine', 'Neck'], ['LeftShoulder', 'RightShoulder']]) {
  const v = b[c].map((x, i) => x - b[p][i]);
  const n = Math.hypot(...v);
  out[p + '>' + c] = v.map((x) => x / n);
}
return out;
"""
MAKE_AVATAR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "make_test_avatar.py")


def worst_angle(a, b):
    """The largest angle in degrees between the same bones' directions in two BONE_DIRECTIONS results."""
    worst, which = 0.0, ""
    for k in a:
        dot = max(-1.0, min(1.0, sum(x * y for x, y in zip(a[k], b[k]))))
        ang = math.degrees(math.acos(dot))
        if ang > worst:
            worst, which = ang, k
    return worst, which


def figure_groups(mask, w=48, h=27):
    """How many separate groups of mask columns hold figure cells (figures side by side)."""
    cols = [any(mask[y * w + x] for y in range(h)) for x in range(w)]
    return sum(1 for x in range(w) if cols[x] and (x == 0 or not cols[x - 1]))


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
    server, base, notes = start_server(d2m, os.path.join(work, "data"))
    if "three-vrm" in notes:
        fail("d2m serve found no three-vrm (scripts/setup.sh installs @pixiv/three-vrm): " + notes)
    driver = None
    servers = [server]
    try:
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

        check_avatars(driver, work, canvas_px)
        check_troupe(driver, work, job)
        check_no_three_vrm(driver, d2m, work, servers)
    finally:
        if driver:
            driver.quit()
        for s in servers:
            s.terminate()
            try:
                s.wait(10)
            except subprocess.TimeoutExpired:
                s.kill()
        shutil.rmtree(work, ignore_errors=True)


def start_server(d2m, data, *extra):
    """A d2m serve on a free port: the process, its address, and the notes it printed before listening."""
    server = subprocess.Popen([d2m, "serve", "--port", "0", "--data", data, "--workers", "1", *extra],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    notes = ""
    for _ in range(20):
        line = server.stdout.readline()
        m = re.search(r"listening on (http://\S+)", line)
        if m:
            return server, m.group(1).rstrip("/"), notes
        notes += line
        if not line:
            break
    server.kill()
    fail("d2m serve did not start: " + notes)


def stage_shot(driver, path):
    """A screenshot with the stage in view."""
    driver.execute_script("document.getElementById('stage').scrollIntoView()")
    driver.save_screenshot(path)


def viewer_data(driver, key):
    return driver.execute_script(f"return document.getElementById('viewer').dataset.{key} || ''")


def pause_at(driver, t):
    driver.execute_script(f"const a = document.getElementById('audio'); a.pause(); a.currentTime = {t};")
    time.sleep(0.6)


def upload_avatar(driver, path):
    """Picks a file in the avatar input as a user would; returns (loaded, the page's status line)."""
    name = os.path.basename(path)
    driver.find_element(By.ID, "avatar-input").send_keys(path)
    WebDriverWait(driver, 30).until(lambda d: viewer_data(d, "character") == name or name in viewer_data(d, "avatarError"))
    time.sleep(0.5)  # a few frames on the new character
    return viewer_data(driver, "character") == name, driver.find_element(By.ID, "avatar-status").text


def check_avatars(driver, work, canvas_px):
    shots = os.environ.get("D2M_SCREENSHOT_DIR", work)
    folder = os.path.join(work, "avatars")
    os.makedirs(folder, exist_ok=True)
    files = {}
    for kind, name in (("vrm0", "test-avatar.vrm"), ("vrm1", "test-avatar-1.vrm"), ("gltf", "mixamo-rig.glb"), ("nobones", "no-bones.glb")):
        files[kind] = os.path.join(folder, name)
        subprocess.run([sys.executable, MAKE_AVATAR, kind, files[kind]], check=True)
    files["text"] = os.path.join(folder, "not-an-avatar.vrm")
    with open(files["text"], "w") as f:
        f.write("this is not an avatar\n")

    # The default character's pose at one moment: every avatar must point its bones the same ways there.
    default = viewer_data(driver, "character")
    pause_at(driver, 12.3)
    reference = driver.execute_script(BONE_DIRECTIONS)

    # Files that are not avatars: the reason on the page, and the default character stays.
    for kind, why in (("text", "not a glTF 2.0 or VRM file"), ("nobones", "no humanoid bones")):
        loaded, status = upload_avatar(driver, files[kind])
        if loaded or why not in status:
            fail(f"{os.path.basename(files[kind])}: the page says {status!r}, not that it is {why!r}")
        if viewer_data(driver, "character") != default:
            fail(f"after a refused avatar the character is {viewer_data(driver, 'character')!r}, not the default {default!r}")
        n, _ = driver.execute_script(FIGURE_PIXELS)
        if n < 500:
            fail(f"after a refused avatar the default character is gone ({n} of its pixels)")
    print(f"ok: a text file and a glTF without humanoid bones are refused with their reasons; the default stays")

    for kind, source in (("vrm0", "VRM 0.x humanoid"), ("vrm1", "VRM 1.0 humanoid"), ("gltf", "node names")):
        name = os.path.basename(files[kind])
        loaded, status = upload_avatar(driver, files[kind])
        if not loaded:
            fail(f"{name} did not load: {status}")
        bones = viewer_data(driver, "avatarBones")
        if bones != "22" or viewer_data(driver, "avatarSource") != source:
            fail(f"{name}: {bones} humanoid bones from its {viewer_data(driver, 'avatarSource')!r}, not 22 from its {source}")
        # Its colour, not the default's.
        pause_at(driver, 12.3)
        green, gmask = driver.execute_script(FIGURE_PIXELS, "green")
        orange, _ = driver.execute_script(FIGURE_PIXELS)
        if green / canvas_px < 0.01 or orange > 100:
            fail(f"{name}: {100 * green / canvas_px:.2f} % of the canvas in its green, {orange} pixels in the default's orange")
        # Retargeted, not drawn from its rest: an A-pose (and VRM 0.x's -Z facing) left alone would point
        # the arms 40 degrees off and the body the other way.
        worst, which = worst_angle(reference, driver.execute_script(BONE_DIRECTIONS))
        if worst > 3:
            fail(f"{name}: its {which} points {worst:.1f} degrees away from the default character's")
        # Dancing with the song.
        driver.execute_script("const a = document.getElementById('audio'); a.currentTime = 8; return a.play();")
        time.sleep(0.3)
        _, m1 = driver.execute_script(FIGURE_PIXELS, "green")
        time.sleep(1.2)
        _, m2 = driver.execute_script(FIGURE_PIXELS, "green")
        moved = sum(a != b for a, b in zip(m1, m2))
        if moved < 3:
            fail(f"{name} does not move while the song plays ({moved} cells changed)")
        stage_shot(driver, os.path.join(shots, f"web-avatar-{kind}.png"))
        print(f"ok: {name}: 22 bones from its {source}, {100 * green / canvas_px:.1f} % of the canvas in its colour, "
              f"bones within {worst:.2f} degrees of the default character's pose, {moved} cells moved in playback")


def check_troupe(driver, work, job):
    shots = os.environ.get("D2M_SCREENSHOT_DIR", work)
    Select(driver.find_element(By.ID, "avatar-pick")).select_by_visible_text("test-avatar.vrm")
    WebDriverWait(driver, 20).until(lambda d: viewer_data(d, "character") == "test-avatar.vrm")
    if not driver.find_element(By.ID, "avatar-status").text.startswith("test-avatar.vrm: 22 humanoid bones"):
        fail("picked from the list, the avatar's line says " + repr(driver.find_element(By.ID, "avatar-status").text))
    pause_at(driver, 12.3)
    one, mask1 = driver.execute_script(FIGURE_PIXELS, "green")
    meshes1 = int(viewer_data(driver, "skinnedMeshes"))
    lead = int(re.search(r"dance-(\d+)\.bvh$", viewer_data(driver, "dance")).group(1))
    field = driver.find_element(By.ID, "dancers")
    field.clear()
    field.send_keys("3", Keys.TAB)
    WebDriverWait(driver, 20).until(lambda d: viewer_data(d, "figures") == "3")
    pause_at(driver, 12.3)
    three, mask3 = driver.execute_script(FIGURE_PIXELS, "green")
    meshes3 = int(viewer_data(driver, "skinnedMeshes"))
    if meshes3 != 3 * meshes1:
        fail(f"3 dancers draw {meshes3} skinned meshes, one draws {meshes1}")
    groups = figure_groups(mask3)
    # (the camera pulls back to fit the formation, so three cover less than three times one)
    if groups < 3 or three < 1.25 * one:
        fail(f"3 dancers: {groups} figures side by side on the canvas, {three} pixels against one dancer's {one}")
    # Each on its own variation in turn (the chosen one leads), as the native viewer's --dancers.
    other = 2 if lead == 1 else 1
    want = f"{lead},{other},{lead}"
    if viewer_data(driver, "dancerVariations") != want:
        fail(f"the dancers dance variations {viewer_data(driver, 'dancerVariations')}, not {want}")
    worst, _ = worst_angle(driver.execute_script(BONE_DIRECTIONS, 0), driver.execute_script(BONE_DIRECTIONS, 1))
    if worst < 10:
        fail(f"dancers 1 and 2 dance different variations but their poses are within {worst:.1f} degrees")
    stage_shot(driver, os.path.join(shots, "web-troupe.png"))
    driver.find_element(By.ID, "unison").click()
    WebDriverWait(driver, 20).until(lambda d: viewer_data(d, "dancerVariations") == f"{lead},{lead},{lead}")
    pause_at(driver, 12.3)
    poses = [driver.execute_script(BONE_DIRECTIONS, i) for i in range(3)]
    apart = max(worst_angle(poses[0], p)[0] for p in poses[1:])
    if apart > 1:
        fail(f"in unison the dancers' poses are up to {apart:.1f} degrees apart")
    stage_shot(driver, os.path.join(shots, "web-troupe-unison.png"))
    print(f"ok: 3 dancers: {meshes3} skinned meshes, {groups} figures side by side, {three} pixels against one's {one}; "
          f"variations {want}, in unison all {lead} (poses within {apart:.2f} degrees)")


def check_no_three_vrm(driver, d2m, work, servers):
    server, base, notes = start_server(d2m, os.path.join(work, "data2"), "--three-vrm", os.path.join(work, "nowhere"))
    servers.append(server)
    if "no three-vrm" not in notes:
        fail(f"d2m serve without three-vrm said nothing about it: {notes!r}")
    driver.get(base + "/")
    WebDriverWait(driver, 20).until(lambda d: d.find_elements(By.CSS_SELECTOR, "#motions option"))
    if not driver.execute_script("return document.getElementById('avatar-input').disabled"):
        fail("without three-vrm on the server the avatar input is still on")
    print("ok: without three-vrm, d2m serve says so and the page's avatar input is off")


if __name__ == "__main__":
    main()
