#!/usr/bin/env python3
"""Issue 11 results: track-video's image cues on the real capture (docs/results/video_cues.md).

Each view of PRIORTRACK_DATA/real/pose2sim-balance is tracked alone by `priortrack track-video`
(MoveNet detections, the Qualisys calibration, --prior none with CMU subject 49's skeleton, the
user's defaults otherwise), once with the joints only and once with `--cues
joints,silhouette,flow` (silhouettes by median background subtraction of the same video, optical
flow on the body); and the camera pairs cam01+cam02, cam03+cam04 with `--cues joints,stereo`.
Errors against the peer's 4-view triangulation (reference/Balancing_for_IK.trc), root-aligned
(mid-hip) and Procrustes-aligned, mean over 16 joints and every frame, in mm (results_video.py's
evaluation); each cue's share of the data terms from the tracker's report.

Usage: /usr/bin/python3 scripts/video/results_video_cues.py [--build build] [--reuse]
(--reuse: keep the tracking outputs of an earlier run in build/results_video_cues and only
re-evaluate them.)
"""
import argparse
import json
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
sys.path.insert(0, HERE)
from results_common import machine, run_logged  # noqa: E402
from results_video import B49, CAPTURE, ROOT, detector_available, errors, read_fk, read_trc  # noqa: E402

VIEWS = ["cam01", "cam02", "cam03", "cam04"]
CASES = [("joints", ["--cues", "joints"]), ("joints + silhouette + flow", ["--cues", "joints,silhouette,flow"])]


def evaluate(cli, bvh, ref, log):
    fk = bvh.replace(".bvh", ".csv")
    run_logged([cli, "fk", bvh, "--out", fk], log, ROOT)
    tracked = read_fk(fk)
    frames = min(len(tracked["head"]), len(ref["Head"]))
    root, pa = errors(tracked, ref, frames)
    return float(np.nanmean(root)), float(np.nanmean(pa))


def shares(report):
    t = report.get("tracker", report)
    terms = t["cost_terms_per_frame"]
    total = sum(terms.values())
    return {k: v / total for k, v in terms.items() if total > 0}


def track(cmd, bvh, report, log, reuse):
    """Runs a track-video command unless --reuse finds its outputs; returns its wall seconds (the
    earlier run's when reused)."""
    timing = bvh.replace(".bvh", ".seconds")  # the run's wall time, kept for --reuse
    if reuse and os.path.exists(bvh) and os.path.exists(report) and os.path.exists(timing):
        log.append(" ".join(os.path.relpath(c, ROOT) if os.path.isabs(c) and c.startswith(ROOT) else c for c in map(str, cmd)))
        return float(open(timing).read())
    sec = run_logged(cmd, log, ROOT)[1]
    open(timing, "w").write(f"{sec}\n")
    return sec


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--reuse", action="store_true")
    args = ap.parse_args()
    if not detector_available():
        sys.exit("results_video_cues: the MoveNet detector is not installed (bash scripts/setup.sh)")
    cli = os.path.join(ROOT, args.build, "priortrack")
    out = os.path.join(ROOT, "build", "results_video_cues")
    os.makedirs(out, exist_ok=True)
    calib = os.path.join(CAPTURE, "calibration", "Calib_qualisys.toml")
    ref = read_trc(os.path.join(CAPTURE, "reference", "Balancing_for_IK.trc"))
    prior = ["--prior", "none", "--skeleton", B49.skeleton]
    log, rows = [], []
    started = time.strftime("%Y-%m-%d %H:%M")
    for view in VIEWS:
        for label, cue_args in CASES:
            tag = f"{view}_{cue_args[1].replace(',', '_')}"
            bvh, report = os.path.join(out, tag + ".bvh"), os.path.join(out, tag + ".json")
            sec = track([cli, "track-video", "--video", os.path.join(CAPTURE, "videos", view + ".mp4"), "--camera", calib,
                         "--camera-name", "cam_0" + view[-1]] + prior + cue_args +
                        ["--out", bvh, "--report", report, "--quiet", "--no-view"], bvh, report, log, args.reuse)
            rep = json.load(open(report))
            sigma_s = rep.get("tracker", rep).get("silhouette_sigma_mm", 0.0)
            rows.append((view, label, *evaluate(cli, bvh, ref, log), rep["mean_reprojection_px"], shares(rep), sec, sigma_s))
    for a, b in [("cam01", "cam02"), ("cam03", "cam04")]:
        tag = f"{a}_{b}_stereo"
        bvh, report = os.path.join(out, tag + ".bvh"), os.path.join(out, tag + ".json")
        sec = track([cli, "track-video", "--video", os.path.join(CAPTURE, "videos", a + ".mp4"), "--video",
                     os.path.join(CAPTURE, "videos", b + ".mp4"), "--camera", calib] + prior +
                    ["--cues", "joints,stereo", "--out", bvh, "--report", report, "--quiet", "--no-view"], bvh, report, log, args.reuse)
        rep = json.load(open(report))
        points = rep["tracker"]["per_frame"]["stereo_points"]
        reproj = float(np.mean([v["mean_reprojection_px"] for v in rep["views"]]))
        rows.append((f"{a}+{b}", f"joints + stereo ({np.mean(points):.0f} cloud points per frame)",
                     *evaluate(cli, bvh, ref, log), reproj, shares(rep), sec, 0.0))

    L = ["# track-video's image cues on the real capture (issue 11)", "",
         f"Generated by `/usr/bin/python3 scripts/video/results_video_cues.py --build {args.build}` on {started} ({machine()}).", "",
         "Pose2Sim's balance capture, each view alone through `priortrack track-video` (MoveNet Thunder, the Qualisys "
         "calibration, `--prior none` with CMU subject 49's skeleton, the user's defaults otherwise), with the joints only and "
         "with `--cues joints,silhouette,flow`; the pairs cam01+cam02 and cam03+cam04 with `--cues joints,stereo`. Errors "
         "against the peer's 4-view triangulation (not ground truth), mean over 16 joints and the 100 frames.", "",
         "The silhouette term's sigma_s is estimated (the default): the first pass at 20 mm, the final pass at the RMS "
         "of the first pass's silhouette residuals (column sigma_s); on the rendered walk of `cues.md` the same rule "
         "gives a few mm.", "",
         "| view | cues | root-aligned mm | Procrustes mm | reprojection px | share of the data terms (joints / silhouette / flow / stereo) | sigma_s (mm) | seconds |",
         "|---|---|---|---|---|---|---|---|"]
    for view, label, root, pa, rp, sh, sec, sig in rows:
        share = " / ".join(f"{100 * sh.get(k, 0):.0f} %" for k in ("joints", "silhouette", "flow", "stereo"))
        L.append(f"| {view} | {label} | {root:.0f} | {pa:.0f} | {rp:.1f} | {share} | {f'{sig:.0f}' if sig > 0 else '-'} | {sec:.0f} |")
    for label, _ in CASES:
        sel = [r for r in rows if r[1] == label]
        L.append(f"| mean of the 4 views | {label} | {np.mean([r[2] for r in sel]):.0f} | {np.mean([r[3] for r in sel]):.0f} | "
                 f"{np.mean([r[4] for r in sel]):.1f} | | | |")
    mono = {label: [r for r in rows if r[1] == label] for label, _ in CASES}
    j, c = mono[CASES[0][0]], mono[CASES[1][0]]
    better_root = sum(cr[2] < jr[2] for jr, cr in zip(j, c))
    better_pa = sum(cr[3] < jr[3] for jr, cr in zip(j, c))
    pairs = [r for r in rows if "stereo" in r[1]]
    L += ["", "Notes:", "",
          f"- Monocular: the silhouette and flow cues lower the root-aligned error in {better_root} of {len(j)} views and the "
          f"Procrustes error in {better_pa} of {len(j)} (means {np.mean([r[2] for r in j]):.0f} -> {np.mean([r[2] for r in c]):.0f} mm "
          f"and {np.mean([r[3] for r in j]):.0f} -> {np.mean([r[3] for r in c]):.0f} mm). A single phone view of this capture "
          "leaves the depth of the body badly constrained, and the joints-only runs themselves range from "
          f"{min(r[4] for r in j):.0f} to {max(r[4] for r in j):.0f} px of reprojection: these rows say that the cues run end "
          "to end on real video and how much they weigh, not that they fix monocular tracking here. Fig. 4.19's measurement "
          "with ground truth is `cues.md`.",
          "- Stereo: " + ("StereoSGBM finds no point on the body in these pairs (the phones stand far apart around the subject; "
                          "without the joints' box `priortrack stereo` on cam01+cam02 returns points tens of metres away), so the "
                          "term is empty and the pair rows are the two views' joints alone; on the rendered rectified pair of "
                          "`stereo.md` the same term works."
                          if all("(0 cloud" in r[1] for r in pairs) else
                          "the pair rows add the clouds of each pair to its two views' joints."), "",
          "Commands:", "", "```"] + log + ["```", ""]
    open(os.path.join(ROOT, "docs", "results", "video_cues.md"), "w").write("\n".join(L))
    print("wrote docs/results/video_cues.md")


if __name__ == "__main__":
    main()
