#!/usr/bin/env python3
"""Python package and viewer results (issue 13) -> docs/results/python.md.

    /usr/bin/python3 scripts/python/results_python.py [--build build]

The README's example, once through the CLI and once through the Python package (the same
build), on the same data and options: a Balanced GPDM (d = 3, exp-map, 30 Hz, 300 SCG
iterations) from the CMU walks 07_01, 07_02, 07_09 and 07_10; the held-out walk 07_11 as
nine thesis points with 1 px noise and no global motion (seed 1); tracking with sigma_e = 1 px.
Reported: both mean 3D errors and their difference (the issue asks for <= 0.1 mm), the wall
times of each step, and the size of the viewer page of the result and the time to write it.
The model, its options and the files are the experiment `walk07` of scripts/experiments.json.
"""
import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
from results_common import machine  # noqa: E402
from experiments import experiment  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--build", default="build")
args = ap.parse_args()
build = (ROOT / args.build).resolve()
sys.path.insert(0, str(build / "python"))
import priortrack as pt  # noqa: E402

cli = build / "priortrack"
E = experiment("walk07", os.environ.get("PRIORTRACK_DATA", ROOT.parent / "shared" / "data"))
train = [str(pathlib.Path(f)) for f in E.train]
held_out = str(pathlib.Path(E.held_out[0]))
data = pathlib.Path(held_out).parent  # only to shorten the commands printed below
work = pathlib.Path(tempfile.mkdtemp(prefix="priortrack-results-python-"))


def run(*a):
    t0 = time.perf_counter()
    r = subprocess.run([str(cli), *map(str, a)], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"priortrack {' '.join(map(str, a))}: {r.stderr}")
    return r, time.perf_counter() - t0


commands = [
    ["learn", *E.learn_args(), "--out", work / "walk.model", *train],
    ["synth", "--mocap", held_out, "--joints", "thesis9", "--noise-px", 1, "--no-global-motion", *E.rate_args(),
     "--seed", 1, "--out", work / "obs.json", "--truth-out", work / "truth.bvh"],
    ["track", "--prior", work / "walk.model", "--obs", work / "obs.json", "--sigma-e", 1, "--out", work / "tracked.bvh",
     "--latent-csv", work / "latent.csv", "--quiet"],
    ["eval", "--truth", work / "truth.bvh", "--result", work / "tracked.bvh", "--json"],
]
cli_times = []
for c in commands:
    r, s = run(*c)
    cli_times.append(s)
cli_eval = json.loads(r.stdout)

t0 = time.perf_counter()
prior = pt.learn(E.model, [pt.load_motion(f) for f in train], latent_dim=E.latent_dim, param=E.param, subsample=E.subsample,
                 iters=E.iters)
t_learn = time.perf_counter() - t0
t0 = time.perf_counter()
obs, truth = pt.synth(pt.load_motion(held_out), joints="thesis9", noise_px=1.0, no_global_motion=True, subsample=E.subsample,
                      seed=1, with_truth=True)
t_synth = time.perf_counter() - t0
t0 = time.perf_counter()
res = pt.track(prior, obs, sigma_e=1.0)
t_track = time.perf_counter() - t0
py_eval = pt.evaluate(truth, res.motion)
diff = abs(py_eval["mpjpe_mm"] - cli_eval["mpjpe_mm"])

t0 = time.perf_counter()
_, t_view = run("view", "--motion", work / "tracked.bvh", "--truth", work / "truth.bvh", "--obs", work / "obs.json",
                "--model", work / "walk.model", "--latent-csv", work / "latent.csv", "--out", work / "view.html")
page_mb = (work / "view.html").stat().st_size / 1e6

lines = [
    "# Python package and 3D viewer (issue 13)",
    "",
    f"Written by `/usr/bin/python3 scripts/python/results_python.py --build {args.build}` on {time.strftime('%Y-%m-%d')}; "
    f"machine: {machine()} (shared: other jobs ran at the same time, so times vary). priortrack {pt.__version__}, "
    f"NumPy arrays in and out.",
    "",
    "## The README example through the CLI and through Python",
    "",
    f"{E.model_label} (d = {E.latent_dim}, {E.param_label}, {E.rate_hz} Hz, {E.iters} SCG iterations) from {E.names()}; "
    f"the held-out walk {E.names('held_out')}, nine thesis points, 1 px noise, no global motion, seed 1; tracking with sigma_e = 1 px. CLI:",
    "",
    "```",
    *("priortrack " + " ".join(str(x).replace(str(work) + "/", "").replace(str(data) + "/", "") for x in c) for c in commands),
    "```",
    "",
    f"Python: `pt.learn(\"{E.model}\", motions, latent_dim={E.latent_dim}, param=\"{E.param}\", subsample={E.subsample}, "
    f"iters={E.iters})`, "
    f"`pt.synth(m, joints=\"thesis9\", noise_px=1.0, no_global_motion=True, subsample={E.subsample}, seed=1, with_truth=True)`, "
    "`pt.track(prior, obs, sigma_e=1.0)`, `pt.evaluate(truth, res.motion)`.",
    "",
    "| | mean 3D error (mm) | median (mm) | learn (s) | synth (s) | track (s) |",
    "|---|---|---|---|---|---|",
    f"| CLI | {cli_eval['mpjpe_mm']:.3f} | {cli_eval['median_mm']:.3f} | {cli_times[0]:.2f} | {cli_times[1]:.2f} | {cli_times[2]:.2f} |",
    f"| Python | {py_eval['mpjpe_mm']:.3f} | {py_eval['median_mm']:.3f} | {t_learn:.2f} | {t_synth:.2f} | {t_track:.2f} |",
    "",
    f"Difference of the mean 3D errors: **{diff:.4f} mm** (required: at most 0.1 mm; the CLI compares BVH files "
    "written with text precision, Python the motions in memory). CLI times include starting the program and "
    "reading and writing files.",
    "",
    "## Viewer page",
    "",
    f"`priortrack view` of the tracked walk with its truth, the observations, the model's latent space and the "
    f"tracked latent path: {page_mb:.2f} MB of self-contained HTML (three.js inlined as "
    f"base64), written in {t_view:.2f} s. Checked in headless Chromium by `ctest -L viewer`.",
    "",
    "![viewer](../images/viewer.png)",
]
out = ROOT / "docs" / "results" / "python.md"
out.write_text("\n".join(lines) + "\n")
print(f"wrote {out}: CLI {cli_eval['mpjpe_mm']:.3f} mm, Python {py_eval['mpjpe_mm']:.3f} mm, difference {diff:.4f} mm")
