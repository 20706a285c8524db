#!/usr/bin/env python3
"""Issue 11 results: image cues, thesis Fig. 4.19 as a measurement (docs/results/cues.md).

A held-out CMU walk (07_11, every 4th frame: 30 Hz) is rendered with the volumetric body
(`priortrack render --auto-camera`), keeping only 6 tracked points as for the golf swing of
ch. 4.3.4.2 (knees, ankles, head, left wrist; 1 px noise) and the true silhouettes. It is
tracked with
  * a Balanced GPDM learned from 07_01, 07_02, 07_09, 07_10 (d = 3, exp-map, 30 Hz), automatic
    initialisation, the user's defaults (automatic sigma_e, estimated proportions);
  * the `none` prior (skeleton and first pose of 07_01), started from the truth's first frames
    (--init-motion: the thesis initialises its monocular experiments by hand);
each with the 2D joints only and with joints + the foreground/background term (O^fg/bg, ch.
4.3.2, `--cues joints,silhouette`) at its default weight and stronger ones. The 3D error is
`priortrack eval`: mpjpe_mm (root-aligned) and world_mpjpe_mm (no alignment).

Usage: python3 scripts/track/results_cues.py [--build build]
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
from results_common import machine, run_logged  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(HERE))
DATA = os.environ.get("PRIORTRACK_DATA", os.path.join(ROOT, "..", "shared", "data"))
CMU = os.path.join(DATA, "cmu", "07")
JOINTS = "left_knee,right_knee,left_ankle,right_ankle,head,left_wrist"


def run(cmd, log):
    """results_common.run_logged with this script's root."""
    return run_logged(cmd, log, ROOT)


def bench_line(bench):
    """frames/s of BM_TrackJointsRendered and BM_TrackSilhouette (one pass, sigma_e 1 px, fixed proportions)."""
    if not os.path.exists(bench):
        return "`bench/bench_tracking` (BM_TrackJointsRendered vs BM_TrackSilhouette) was not built (-DBUILD_BENCHMARKS=ON)."
    r = subprocess.run([bench, "--benchmark_filter=TrackJointsRendered|TrackSilhouette", "--benchmark_format=json"],
                       capture_output=True, text=True)
    try:
        fps = {b["name"].split("/")[0]: b["frames/s"] for b in json.loads(r.stdout)["benchmarks"]}
        j, s = fps["BM_TrackJointsRendered"], fps["BM_TrackSilhouette"]
    except (ValueError, KeyError):
        return "`bench/bench_tracking` failed: " + r.stderr[-300:]
    return (f"In process (`bench/bench_tracking`, one pass at sigma_e = 1 px, fixed proportions, one core): joints only "
            f"{j:.1f} frames/s, joints + silhouette {s:.1f} frames/s: **ratio {s / j:.2f}** (the term costs "
            f"{j / s:.1f}x the joints-only time: 250 rays per frame, each tested against every metaball, with its gradient).")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--work", default=None, help="keep the intermediate files here")
    args = ap.parse_args()
    exe = os.path.join(ROOT, args.build, "priortrack")
    work = args.work or tempfile.mkdtemp(prefix="pt_cues_")
    os.makedirs(work, exist_ok=True)
    log = []
    walk = os.path.join(work, "walk11")
    if os.path.exists(walk):
        shutil.rmtree(walk)
    run([exe, "render", "--mocap", os.path.join(CMU, "07_11.amc"), "--subsample", 4, "--auto-camera", "--joints", JOINTS,
         "--noise-px", 1, "--seed", 1, "--out", walk], log)
    model = os.path.join(work, "walk.model")
    run([exe, "learn", "--model", "bgpdm", "--latent-dim", 3, "--param", "expmap", "--subsample", 4, "--out", model] +
        [os.path.join(CMU, f"07_{n}.amc") for n in ("01", "02", "09", "10")], log)
    obs = os.path.join(walk, "cam.obs.json")
    truth = os.path.join(walk, "truth.bvh")
    sil = ["--cues", "joints,silhouette", "--silhouettes", os.path.join(walk, "cam_silhouette")]
    bg = ["--prior", model]
    none = ["--prior", "none", "--skeleton", os.path.join(CMU, "07_01.amc"), "--init-motion", truth]
    runs = [
        ("bgpdm", "joints", bg, []),
        ("bgpdm", "joints + silhouette (default weight 100)", bg, sil),
        ("bgpdm", "joints + silhouette, weight 20", bg, sil + ["--silhouette-weight", 20]),
        ("bgpdm", "joints + silhouette, weight 300, 600 samples", bg, sil + ["--silhouette-weight", 300, "--silhouette-samples", 600]),
        ("bgpdm", "joints + silhouette, weight 1000, 600 samples", bg, sil + ["--silhouette-weight", 1000, "--silhouette-samples", 600]),
        ("bgpdm", "joints + silhouette from the video (median background subtraction, noisy masks)", bg,
         ["--cues", "joints,silhouette", "--silhouettes", os.path.join(walk, "cam.mp4"), "--background", "median"]),
        ("none", "joints", none, []),
        ("none", "joints + silhouette (default weight 100)", none, sil),
        ("none", "joints + silhouette, weight 20", none, sil + ["--silhouette-weight", 20]),
    ]
    rows = []
    for i, (prior, cues, p_args, c_args) in enumerate(runs):
        out = os.path.join(work, f"run{i}.bvh")
        report = os.path.join(work, f"run{i}.json")
        _, secs = run([exe, "track", "--obs", obs, "--out", out, "--report", report, "--no-view"] + p_args + c_args, log)
        r, _ = run([exe, "eval", "--truth", truth, "--result", out, "--obs", obs, "--json"], log)
        ev = json.loads(r.stdout)
        rep = json.load(open(report))
        terms = rep.get("cost_terms_per_frame", {})
        rows.append(dict(prior=prior, cues=cues, out=out, mpjpe=ev["mpjpe_mm"], world=ev["world_mpjpe_mm"],
                         reproj=ev.get("reproj_px", float("nan")), fps=rep["fps"], seconds=secs,
                         joint_cost=terms.get("joints", 0.0), sil_cost=terms.get("silhouette", 0.0),
                         per_joint=dict(zip(ev["joints"], ev["per_joint_mm"]))))
    images = os.path.join(ROOT, "docs", "images")
    os.makedirs(images, exist_ok=True)
    overlays = [("cues_joints.png", rows[0]), ("cues_silhouette.png", rows[1])]
    for name, row in overlays:
        run([exe, "eval", "--truth", truth, "--result", row["out"], "--obs", obs, "--overlay", os.path.join(images, name)], log)

    def reduction(a, b):
        return 100.0 * (a - b) / a if a > 0 else float("nan")

    md = ["# Image cues: thesis Fig. 4.19 as a measurement (issue 11)", "",
          f"Generated by `scripts/track/results_cues.py` on {machine()}.", "",
          "Held-out CMU walk 07_11 at 30 Hz (79 frames), rendered with the volumetric body by `priortrack render "
          "--auto-camera`; only **6 tracked points** (knees, ankles, head, left wrist; 1 px noise), as for the golf swing "
          "of ch. 4.3.4.2, plus the true silhouettes (`cam_silhouette/`). Tracked with the 2D joints only and with "
          "joints + the foreground/background term O^fg/bg (ch. 4.3.2, `--cues joints,silhouette`: 150 foreground and "
          "100 nearby background pixels per frame, line-of-sight distance to the body / depth into it, Cauchy loss, "
          "sigma 20 mm). B-GPDM: learned from 07_01, 07_02, 07_09, 07_10 (d = 3, exp-map), automatic initialisation, "
          "the user's defaults. `none`: skeleton of 07_01, started from the truth's first frames (`--init-motion`, the "
          "thesis initialises by hand). Flow (O^corr) is not implemented yet, so 'image cues' here is the silhouette only.",
          "", "| prior | cues | 3D error, root-aligned (mm) | world 3D error (mm) | reprojection (px) | silhouette share of F_t | frames/s |",
          "|---|---|---|---|---|---|---|"]
    for r in rows:
        share = r["sil_cost"] / (r["sil_cost"] + r["joint_cost"]) if r["sil_cost"] + r["joint_cost"] > 0 else 0.0
        md.append(f"| {r['prior']} | {r['cues']} | {r['mpjpe']:.1f} | {r['world']:.1f} | {r['reproj']:.2f} | "
                  f"{100 * share:.0f}% of data terms | {r['fps']:.1f} |")
    base, best_default = rows[0], rows[1]
    best = min(rows[1:5], key=lambda r: r["mpjpe"])
    md += ["", "## Against the target",
           "", f"Target: the image cues cut the 3D error by at least 25%. Measured with the B-GPDM: "
           f"{base['mpjpe']:.1f} -> {best_default['mpjpe']:.1f} mm at the default weight (100) "
           f"({reduction(base['mpjpe'], best_default['mpjpe']):.0f}%), best of the weights tried "
           f"{best['mpjpe']:.1f} mm ({reduction(base['mpjpe'], best['mpjpe']):.0f}%; world error "
           f"{base['world']:.1f} -> {best['world']:.1f} mm, {reduction(base['world'], best['world']):.0f}%). "
           f"Masks from the video by background subtraction instead of the true ones: {rows[5]['mpjpe']:.1f} mm "
           f"({reduction(base['mpjpe'], rows[5]['mpjpe']):.0f}%). "
           f"With the `none` prior: {rows[6]['mpjpe']:.1f} -> {rows[7]['mpjpe']:.1f} mm "
           f"({reduction(rows[6]['mpjpe'], rows[7]['mpjpe']):.0f}%). "
           + ("**The target is met.**" if reduction(base["mpjpe"], best["mpjpe"]) >= 25 else
              "**The target is not met** by the silhouette term alone."),
           "", "Per joint (mm, B-GPDM, joints only vs joints + silhouette at the default weight):", "",
           "| joint | joints only | + silhouette |", "|---|---|---|"]
    for j, e in base["per_joint"].items():
        md.append(f"| {j} | {e:.0f} | {best_default['per_joint'].get(j, float('nan')):.0f} |")
    md += ["", "Reading: the 2D joints are fitted to about their noise in every run (reprojection column), so what "
           "remains is depth: which leg is in front, how far the unobserved arm swings towards the camera. A side "
           "view's silhouette of a walk is nearly the same for those alternatives, so the term adds little there; it "
           "does pin the width of the limbs' outlines and the unobserved hips, shoulders, elbows and right wrist. "
           "Without a motion prior (`none`) six points leave the pose free and the tracker drifts whatever the cue; "
           "the silhouette term does not rescue it (the samples are drawn once per frame and a body far from its "
           "silhouette has a flat, robustified cost). The automatic camera frames the whole walk, so the body is small "
           "in the image (see the overlays: limbs a few pixels wide), which limits what a mask can tell. A strong "
           "weight (1000) overrides the joints and drifts. Correspondences (O^corr, 4.3.3) are not implemented; the "
           "thesis's Fig. 4.19 combines both.",
           "", "Overlays (six frames: observations, truth green, result red):", "",
           "* joints only: ![joints only](../images/cues_joints.png)",
           "* joints + silhouette: ![joints + silhouette](../images/cues_silhouette.png)",
           "", "## Speed", "",
           f"Whole-run frames/s of `priortrack track` (two passes, same machine): joints only {base['fps']:.1f}, "
           f"with the silhouette term {best_default['fps']:.1f} (ratio {best_default['fps'] / base['fps']:.2f}). "
           + bench_line(os.path.join(ROOT, args.build, "bench", "bench_tracking")),
           "", "Commands:", "", "```"] + log + ["```", ""]
    md = [l.replace(work, "WORK") for l in md]
    out = os.path.join(ROOT, "docs", "results", "cues.md")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    open(out, "w").write("\n".join(md))
    print("wrote", out)


if __name__ == "__main__":
    main()
