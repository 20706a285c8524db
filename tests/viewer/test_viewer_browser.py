"""The 3D viewer page in a real browser: Debian's headless Chromium (SwiftShader WebGL) loads
the page that `priortrack view` writes, from file:// with no network, at two time points
(#t=0.2 and #t=0.8). Asserted: the page reports no error (its hook puts console errors,
exceptions and rejected promises into document.title / #status, read with --dump-dom), the
3D canvas is not blank, and the skeleton pixels move between the two shots.

Chromium missing skips on a developer's machine and fails under CI (scripts/setup.sh installs
it); three.js missing from the build (no `npm ci` in viewer/) fails: `view` must then refuse.
"""
import os
import pathlib
import re
import shutil
import struct
import subprocess
import zlib

import pytest

WIDTH, HEIGHT = 1000, 700
BAR = 64  # the timeline bar at the bottom of the page (viewer/viewer.html)


def read_png(path):
    """(width, height, rows of RGB tuples) of an 8-bit RGB/RGBA, non-interlaced PNG."""
    data = pathlib.Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
    pos, idat, header = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    w, h, depth, color, _, _, interlace = header
    assert depth == 8 and color in (2, 6) and interlace == 0, f"{path}: unsupported PNG {header}"
    bpp = 3 if color == 2 else 4
    raw = zlib.decompress(idat)
    stride = w * bpp
    rows, prev = [], bytearray(stride)
    for y in range(h):
        kind = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            left = line[i - bpp] if i >= bpp else 0
            up, ul = prev[i], (prev[i - bpp] if i >= bpp else 0)
            if kind == 1:
                line[i] = (line[i] + left) & 255
            elif kind == 2:
                line[i] = (line[i] + up) & 255
            elif kind == 3:
                line[i] = (line[i] + (left + up) // 2) & 255
            elif kind == 4:
                p = left + up - ul
                pa, pb, pc = abs(p - left), abs(p - up), abs(p - ul)
                line[i] = (line[i] + (left if pa <= pb and pa <= pc else up if pb <= pc else ul)) & 255
        rows.append([tuple(line[x * bpp:x * bpp + 3]) for x in range(w)])
        prev = line
    return w, h, rows


def hex_rgb(text):
    return tuple(int(text[i:i + 2], 16) for i in (1, 3, 5))


def near(c, ref, tol=40):
    return all(abs(a - b) <= tol for a, b in zip(c, ref))


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name) or (f"/usr/bin/{name}" if os.access(f"/usr/bin/{name}", os.X_OK) else None)
        if path:
            return path
    message = "chromium not found (Debian: apt-get install chromium; scripts/setup.sh installs it)"
    if os.environ.get("CI", "") not in ("", "false", "0"):
        pytest.fail(message)
    pytest.skip(message)


def browser(args, profile, timeout=120):
    cmd = [chromium(), "--headless", "--no-sandbox", "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
           "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run",
           "--disable-default-apps", "--mute-audio", f"--user-data-dir={profile}", f"--window-size={WIDTH},{HEIGHT}",
           "--hide-scrollbars", "--virtual-time-budget=15000", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def page(cmu07, cli, tmp_path_factory):
    d = tmp_path_factory.mktemp("viewer")
    walk = str(cmu07 / "07_11.amc") + ":0:240"

    def run(*args):
        r = subprocess.run([cli, *map(str, args)], capture_output=True, text=True)
        assert r.returncode == 0, f"priortrack {' '.join(map(str, args))}: {r.stderr}"
        return r

    run("synth", "--mocap", walk, "--joints", "thesis9", "--noise-px", "1", "--no-global-motion", "--subsample", "4", "--seed", "1",
        "--out", d / "obs.json", "--truth-out", d / "truth.bvh")
    run("learn", "--model", "bgpdm", "--subsample", "16", "--iters", "10", "--out", d / "walk.model",
        str(cmu07 / "07_01.amc"))
    # A second motion at the truth's rate: the same walk with its global motion (the truth walks on the spot).
    run("synth", "--mocap", walk, "--joints", "thesis9", "--subsample", "4", "--out", d / "obs_walking.json",
        "--truth-out", d / "walking.bvh")
    out = d / "view.html"
    run("view", "--motion", d / "walking.bvh", "--motion", walk, "--truth", d / "truth.bvh", "--obs", d / "obs.json",
        "--model", d / "walk.model", "--side-by-side", "--out", out)
    return out


def test_page_is_self_contained(page):
    html = page.read_text()
    assert not re.search(r"(src|href)=[\"']?(https?:)?//", html), "no CDN: nothing is fetched"
    assert not re.search(r"import[^;]*from\s*[\"'](https?:)?//", html), "no module from the network"
    assert 'id="three-core"' in html and 'id="priortrack-data"' in html


def test_headless_chromium_renders_and_animates(page, tmp_path):
    status = {}
    shots = {}
    for t in ("0.2", "0.8"):
        url = page.resolve().as_uri() + f"#t={t}"
        dom = browser(["--dump-dom", url], tmp_path / f"profile-dom-{t}")
        m = re.search(r'<div id="status">([^<]*)</div>', dom.stdout)
        assert m, f"t={t}: no #status in the DOM (exit {dom.returncode}):\n{dom.stderr[-2000:]}"
        status[t] = m.group(1)
        png = tmp_path / f"shot-{t}.png"
        shot = browser([f"--screenshot={png}", url], tmp_path / f"profile-shot-{t}")
        assert png.is_file(), f"t={t}: no screenshot (exit {shot.returncode}):\n{shot.stderr[-2000:]}"
        shots[t] = read_png(png)
    for t, s in status.items():
        assert s.startswith("priortrack-viewer: ok"), f"t={t}: the page reported {s!r}"
    assert status["0.2"] != status["0.8"], "the two time points show different frames"

    # The motions' colours (src/track/viewer.cpp palette: red, blue; the truth green).
    colours_of_skeletons = [hex_rgb(c) for c in ("#e8453c", "#3b82f6", "#22c55e")]
    masks = {}
    for t, (w, h, rows) in shots.items():
        assert (w, h) == (WIDTH, HEIGHT), f"t={t}: screenshot {w}x{h}"
        view = [row[:] for row in rows[:h - BAR]]
        colours = {c for row in view[::4] for c in row[::4]}
        assert len(colours) > 20, f"t={t}: the canvas looks blank ({len(colours)} colours)"
        # Skeleton pixels of the 3D view: the right 340 px hold the camera view and the latent inset.
        # (below the legend, left of the insets)
        masks[t] = {(x, y) for y in range(80, h - BAR, 2) for x in range(0, w - 340, 2)
                    if any(near(view[y][x], c) for c in colours_of_skeletons)}
        assert len(masks[t]) > 200, f"t={t}: only {len(masks[t])} skeleton pixels"
    moved = len(masks["0.2"] ^ masks["0.8"])
    assert moved > 0.3 * min(len(masks["0.2"]), len(masks["0.8"])), f"skeleton pixels barely move: {moved} differ"
