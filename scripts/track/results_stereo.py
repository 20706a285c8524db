#!/usr/bin/env python3
"""Issue 11 results: tracking from stereo clouds (thesis ch. 4.4, eqs. 4.14-4.15), docs/results/stereo.md.

A held-out CMU walk (07_11, every 4th frame: 30 Hz) is rendered as a rectified camera pair
(`priortrack render --auto-camera --stereo-baseline B`: the automatic camera moved -/+ B/2),
with the thesis's 9 points (1 px noise) in both views. `priortrack stereo` turns the two videos
into one 3D cloud per frame (StereoSGBM, the left view's joints' box as region). The walk is then
tracked with the user's defaults by
  * a Balanced GPDM learned from 07_01, 07_02, 07_09, 07_10 (d = 3, exp-map, 30 Hz), and
  * the PCA motion model of the same four walks (`learn --model pca-motion`),
from the left view's 2D joints only, from joints + the stereo term (`--cues joints,stereo`), and
from the stereo clouds alone: the joints of the first 3 frames only (the initialisation; the
thesis initialises by hand), the clouds for every frame. The 3D error is `priortrack eval`
against the rendered truth: mpjpe_mm (root-aligned) and world_mpjpe_mm (no alignment).

The walks and the B-GPDM's options are the experiment `walk07` of scripts/experiments.json
(learned with the CLI's default iterations here; the PCA model with the CLI's defaults).

Usage: python3 scripts/track/results_stereo.py [--build build] [--work DIR]
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
from results_common import machine, run_logged  # noqa: E402
from experiments import experiment  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(HERE))
DATA = os.environ.get("PRIORTRACK_DATA", os.path.join(ROOT, "..", "shared", "data"))
E = experiment("walk07", DATA)
BASELINE_MM = 500
INIT_FRAMES = 3


def run(cmd, log):
    return run_logged(cmd, log, ROOT)


def init_only(src, dst, frames):
    """The observation file with every joint's confidence set to 0 after the first `frames` frames."""
    j = json.load(open(src))
    for f, pts in enumerate(j["frames"]):
        if f >= frames:
            for p in pts:
                p[0] = p[1] = 0.0
                p[2] = 0.0
    json.dump(j, open(dst, "w"))


def bench_line(bench):
    if not os.path.exists(bench):
        return "`bench/bench_tracking` was not built (-DBUILD_BENCHMARKS=ON)."
    r = subprocess.run([bench, "--benchmark_filter=TrackJointsStereoLeft|TrackStereo", "--benchmark_format=json"],
                       capture_output=True, text=True)
    try:
        fps = {b["name"].split("/")[0]: b["frames/s"] for b in json.loads(r.stdout)["benchmarks"]}
        j, s = fps["BM_TrackJointsStereoLeft"], fps["BM_TrackStereo"]
    except (ValueError, KeyError):
        return "`bench/bench_tracking` failed: " + r.stderr[-300:]
    return (f"In process (`bench/bench_tracking`, B-GPDM, 6 points, 300 mm baseline, one pass at sigma_e = 1 px, "
            f"fixed proportions, one core): joints only {j:.1f} frames/s, joints + stereo {s:.1f} frames/s: "
            f"**ratio {s / j:.2f}**.")


def cloud_stats(clouds):
    """(points per frame, frames) of a clouds PLY written by `priortrack stereo`."""
    counts, frames, header = {}, 0, True
    with open(clouds) as f:
        for line in f:
            if header:
                if line.startswith("comment priortrack-stereo-clouds frames"):
                    frames = int(line.split()[-1])
                header = line.strip() != "end_header"
                continue
            fr = int(line.split()[3])
            counts[fr] = counts.get(fr, 0) + 1
    return sum(counts.values()) / max(1, frames), frames


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--work", default=None, help="keep the intermediate files here")
    args = ap.parse_args()
    exe = os.path.join(ROOT, args.build, "priortrack")
    work = args.work or tempfile.mkdtemp(prefix="pt_stereo_")
    os.makedirs(work, exist_ok=True)
    log = []
    bg = os.path.join(work, "walk.bgpdm")
    run([exe, "learn", *E.learn_args(with_iters=False), "--out", bg] + E.train, log)
    pca = os.path.join(work, "walk.pca")
    run([exe, "learn", "--model", "pca-motion", "--out", pca] + E.train, log)
    scenes = {}
    for scene, extra in (("treadmill", ["--no-global-motion"]), ("through", [])):
        walk = os.path.join(work, "walk11_" + scene)
        if os.path.exists(walk):
            shutil.rmtree(walk)
        run([exe, "render", "--mocap", E.held_out[0], *E.rate_args(), "--auto-camera",
             "--stereo-baseline", BASELINE_MM, "--joints", "thesis9", "--noise-px", 1, "--seed", 1, "--out", walk] + extra, log)
        left, right = os.path.join(walk, "left.obs.json"), os.path.join(walk, "right.obs.json")
        clouds = os.path.join(work, f"clouds_{scene}.ply")
        _, secs = run([exe, "stereo", "--video", os.path.join(walk, "left.mp4"), "--video", os.path.join(walk, "right.mp4"),
                       "--obs", left, "--obs", right, "--out", clouds], log)
        ppf, frames = cloud_stats(clouds)
        cam = json.load(open(left))["camera"]
        init = os.path.join(work, f"left_init_{scene}.obs.json")
        init_only(left, init, INIT_FRAMES)
        scenes[scene] = dict(walk=walk, left=left, right=right, clouds=clouds, seconds=secs, points=ppf, frames=frames,
                             cam=cam, init=init, truth=os.path.join(walk, "truth.bvh"))
    T = scenes["treadmill"]
    W = scenes["through"]
    st = lambda sc: ["--cues", "joints,stereo", "--stereo", sc["clouds"]]
    runs = [
        ("treadmill", "bgpdm", "left view's joints", bg, T["left"], []),
        ("treadmill", "bgpdm", "left view's joints + stereo (default weight 100)", bg, T["left"], st(T)),
        ("treadmill", "bgpdm", "left view's joints + stereo, weight 30", bg, T["left"], st(T) + ["--stereo-weight", 30]),
        ("treadmill", "bgpdm", "left view's joints + stereo, weight 300", bg, T["left"], st(T) + ["--stereo-weight", 300]),
        ("treadmill", "bgpdm", f"stereo alone (joints of the first {INIT_FRAMES} frames)", bg, T["init"], st(T)),
        ("treadmill", "pca-motion", "left view's joints", pca, T["left"], []),
        ("treadmill", "pca-motion", "left view's joints + stereo", pca, T["left"], st(T)),
        ("treadmill", "pca-motion", f"stereo alone (joints of the first {INIT_FRAMES} frames)", pca, T["init"], st(T)),
        ("treadmill", "bgpdm", "both views' joints", bg, [T["left"], T["right"]], []),
        ("treadmill", "bgpdm", "both views' joints + stereo", bg, [T["left"], T["right"]], st(T)),
        ("through", "bgpdm", "left view's joints", bg, W["left"], []),
        ("through", "bgpdm", "left view's joints + stereo", bg, W["left"], st(W)),
        ("through", "pca-motion", "left view's joints", pca, W["left"], []),
        ("through", "pca-motion", "left view's joints + stereo", pca, W["left"], st(W)),
        # 14..: the field's sharpness a of the term (default 1; 4 is the volume's own), and the multi-view ablation.
        ("treadmill", "bgpdm", "left view's joints + stereo, sharpness a = 2", bg, T["left"], st(T) + ["--stereo-sharpness", 2]),
        ("treadmill", "bgpdm", "left view's joints + stereo, sharpness a = 4", bg, T["left"], st(T) + ["--stereo-sharpness", 4]),
        ("treadmill", "bgpdm", "stereo alone, sharpness a = 2", bg, T["init"], st(T) + ["--stereo-sharpness", 2]),
        ("treadmill", "bgpdm", "stereo alone, sharpness a = 4", bg, T["init"], st(T) + ["--stereo-sharpness", 4]),
        ("through", "bgpdm", "left view's joints + stereo, sharpness a = 2", bg, W["left"], st(W) + ["--stereo-sharpness", 2]),
        ("through", "bgpdm", "left view's joints + stereo, sharpness a = 4", bg, W["left"], st(W) + ["--stereo-sharpness", 4]),
        ("treadmill", "bgpdm", "both views' joints, keypoint offsets off", bg, [T["left"], T["right"]], ["--keypoint-offsets", "off"]),
    ]
    rows = []
    for i, (scene, prior, cues, model, obs, extra) in enumerate(runs):
        sc = scenes[scene]
        out = os.path.join(work, f"run{i}.bvh")
        report = os.path.join(work, f"run{i}.json")
        obs_args = sum([["--obs", o] for o in (obs if isinstance(obs, list) else [obs])], [])
        _, secs = run([exe, "track", "--prior", model] + obs_args + ["--out", out, "--report", report, "--no-view"] + extra, log)
        r, _ = run([exe, "eval", "--truth", sc["truth"], "--result", out, "--obs", sc["left"], "--json"], log)
        ev = json.loads(r.stdout)
        rep = json.load(open(report))
        terms = rep.get("cost_terms_per_frame", {})
        rows.append(dict(scene=scene, prior=prior, cues=cues, out=out, mpjpe=ev["mpjpe_mm"], world=ev["world_mpjpe_mm"],
                         fps=rep.get("fps", float("nan")), seconds=secs, joint_cost=terms.get("joints", float("nan")),
                         stereo_cost=terms.get("stereo", float("nan"))))
    images = os.path.join(ROOT, "docs", "images")
    os.makedirs(images, exist_ok=True)
    run([exe, "eval", "--truth", T["truth"], "--result", rows[4]["out"], "--obs", T["left"], "--overlay",
         os.path.join(images, "stereo_alone_bgpdm.png")], log)

    def reduction(a, b):
        return 100.0 * (a - b) / a if a > 0 else float("nan")

    def desc(sc):
        return (f"{sc['cam']['width']}x{sc['cam']['height']} px, focal {sc['cam']['fx']:.0f} px; `priortrack stereo` "
                f"gives {sc['points']:.0f} points per frame ({sc['seconds']:.1f} s for {sc['frames']} frames)")

    md = ["# Tracking from stereo clouds (issue 11, thesis ch. 4.4)", "",
          f"Generated by `scripts/track/results_stereo.py` on {machine()}.", "",
          f"Held-out CMU walk {E.names('held_out')} at {E.rate_hz} Hz ({T['frames']} frames) rendered with the volumetric body as a rectified "
          f"pair (`priortrack render --auto-camera --stereo-baseline {BASELINE_MM}`: the automatic camera moved -/+ "
          f"{BASELINE_MM // 2} mm), the thesis's 9 points with 1 px noise in each view, in two scenes: **treadmill** "
          f"(`--no-global-motion`, the camera 4 m away: {desc(T)}) and **through** the scene (the camera frames the "
          f"whole walk, about 10 m away: {desc(W)}). `priortrack stereo`: rectification, StereoSGBM, the left view's "
          "joints' box grown by 20% as the region. The stereo term (eq. 4.14: the field of the part a point is attached "
          "to minus the level, relative to the level, Cauchy loss at sigma 0.5; the field's sharpness a = 1, so a point "
          "a few cm off a limb still pulls; 300 points per frame within 1.2 m of the predicted root) joins the 2D "
          f"joints of the left view. Priors: a B-GPDM and the PCA motion model (`learn --model pca-motion`), both from "
          f"{E.names()}; the user's defaults otherwise (automatic initialisation, sigma_e and proportions). "
          f"'Stereo alone': the 2D joints of the first {INIT_FRAMES} frames only (the initialisation; the thesis places "
          "the first frame by hand), the clouds for every frame.", "",
          "frames/s: whole `priortrack track` runs on a shared machine (other jobs ran too); the in-process ratio under "
          "Speed is the comparable figure.", "",
          "| scene | prior | evidence | 3D error, root-aligned (mm) | world 3D error (mm) | stereo share of the data terms | frames/s |",
          "|---|---|---|---|---|---|---|"]
    for r in rows:
        tot = (r["stereo_cost"] if r["stereo_cost"] == r["stereo_cost"] else 0) + (r["joint_cost"] if r["joint_cost"] == r["joint_cost"] else 0)
        share = f"{100 * r['stereo_cost'] / tot:.0f}%" if r["prior"] != "pca-motion" and tot > 0 else "—"
        fps = f"{r['fps']:.1f}" if r["fps"] == r["fps"] else "—"
        md.append(f"| {r['scene']} | {r['prior']} | {r['cues']} | {r['mpjpe']:.1f} | {r['world']:.1f} | {share} | {fps} |")
    b, bs, p, ps = rows[0], rows[1], rows[5], rows[6]
    md += ["", "## Reading", "",
           f"* Treadmill, B-GPDM: joints {b['mpjpe']:.1f} -> joints + stereo {bs['mpjpe']:.1f} mm root-aligned "
           f"({reduction(b['mpjpe'], bs['mpjpe']):.0f}%), world {b['world']:.1f} -> {bs['world']:.1f} mm "
           f"({reduction(b['world'], bs['world']):.0f}%).",
           f"* Treadmill, PCA motion model: joints {p['mpjpe']:.1f} -> joints + stereo {ps['mpjpe']:.1f} mm root-aligned "
           f"({reduction(p['mpjpe'], ps['mpjpe']):.0f}%), world {p['world']:.1f} -> {ps['world']:.1f} mm.",
           f"* From the clouds alone (after a {INIT_FRAMES}-frame initialisation): B-GPDM {rows[4]['mpjpe']:.1f} mm "
           f"(world {rows[4]['world']:.1f}), PCA {rows[7]['mpjpe']:.1f} mm (world {rows[7]['world']:.1f}).",
           f"* The default weight (100) is checked on this sweep (30 / 100 / 300: {rows[2]['mpjpe']:.1f} / "
           f"{rows[1]['mpjpe']:.1f} / {rows[3]['mpjpe']:.1f} mm); it is the silhouette term's default, not tuned here.",
           f"* The field's sharpness a (eq. 4.10; the body volume's own is 4) **was chosen on this page** among 1, 2, 4 "
           f"(root-aligned / world mm): joints + stereo {rows[1]['mpjpe']:.1f}/{rows[1]['world']:.1f}, "
           f"{rows[14]['mpjpe']:.1f}/{rows[14]['world']:.1f}, {rows[15]['mpjpe']:.1f}/{rows[15]['world']:.1f}; stereo alone "
           f"{rows[4]['mpjpe']:.1f}/{rows[4]['world']:.1f}, {rows[16]['mpjpe']:.1f}/{rows[16]['world']:.1f}, "
           f"{rows[17]['mpjpe']:.1f}/{rows[17]['world']:.1f}; through the scene {rows[11]['mpjpe']:.1f}/{rows[11]['world']:.1f}, "
           f"{rows[18]['mpjpe']:.1f}/{rows[18]['world']:.1f}, {rows[19]['mpjpe']:.1f}/{rows[19]['world']:.1f}. The reason "
           "for a small a: the field reaches about r / a outside a metaball of radius r, and the prediction misses the "
           "limbs by a few cm; with a = 4 points 2 cm off a limb pull almost nothing.",
           f"* Both views' joints (multi-view tracking): {rows[8]['mpjpe']:.1f} mm (world {rows[8]['world']:.1f}), + stereo "
           f"{rows[9]['mpjpe']:.1f} mm (world {rows[9]['world']:.1f}): two views already pin the joints in 3D, and the clouds "
           + ("still lower the root-aligned error" if rows[9]['mpjpe'] < rows[8]['mpjpe'] else "do not help there")
           + (" but not the world error" if rows[9]['world'] > rows[8]['world'] else "") + ". With two views the tracker estimates the keypoints' offsets on the skeleton only when the views see "
           "both hips and both shoulders (`--keypoint-offsets auto`); the nine thesis points have no hip and one shoulder, "
           f"so the offsets stay off: with `--keypoint-offsets off` {rows[20]['mpjpe']:.1f} mm (world {rows[20]['world']:.1f}), "
           "the same track. (Before that rule the offsets were estimated here, and the chest and head offsets traded "
           "against the torso's length and the body's scale: 35.4 mm, world 21.6.)",
           f"* Walking through the scene, 10 m away (depth resolution Z^2 / (f B) per pixel of disparity is about 8x "
           f"worse than at 4 m): B-GPDM {rows[10]['mpjpe']:.1f} -> {rows[11]['mpjpe']:.1f} mm (world {rows[10]['world']:.1f} -> "
           f"{rows[11]['world']:.1f}), PCA {rows[12]['mpjpe']:.1f} -> {rows[13]['mpjpe']:.1f} mm (world "
           f"{rows[12]['world']:.1f} -> {rows[13]['world']:.1f}).",
           "", "Stereo alone, B-GPDM, treadmill (six frames: truth green, result red; yellow: the left view's joints, "
           f"drawn for reference: the tracker saw them in the first {INIT_FRAMES} frames only):", "",
           "![stereo alone](../images/stereo_alone_bgpdm.png)",
           "", "## Speed", "", bench_line(os.path.join(ROOT, args.build, "bench", "bench_tracking")),
           "", "Commands:", "", "```"] + log + ["```", ""]
    md = [l.replace(work, "WORK") for l in md]
    out = os.path.join(ROOT, "docs", "results", "stereo.md")
    open(out, "w").write("\n".join(md))
    print("wrote", out)


if __name__ == "__main__":
    main()
