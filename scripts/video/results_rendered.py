#!/usr/bin/env python3
"""Issue 10 results: a rendered video with ground truth, pixels to BVH (docs/results/video_rendered.md).

The held-out CMU walk 07_11 (30 Hz) is drawn by `priortrack render` (the volumetric body of issue
11, shaded and textured) over a real background, the first frame of one of the bundled Pose2Sim
phone videos (a lab with a person standing in it, so the detector sees two people and must follow
the right one: `--person-box` around the rendered walker's first-frame joints), and over a plain
generated background. Then the whole pipeline runs from the pixels: `track-video` (MoveNet
Thunder, the tracker's defaults) with a Balanced GPDM of subject 07's other walks and with `none`.
Beside it: the same tracker on the noise-free synthetic 2D of the same walk and camera (every
common keypoint, and the thesis's 9), so the difference is what the 2D front end costs.

The walks and the B-GPDM's options are the experiment `walk07` of scripts/experiments.json.

Usage: /usr/bin/python3 scripts/video/results_rendered.py [--build build]
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
from results_common import machine, run_logged  # noqa: E402
from experiments import experiment  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(HERE))
DATA = os.environ.get("PRIORTRACK_DATA", os.path.join(ROOT, "..", "shared", "data"))


def run(cmd, log):
    """results_common.run_logged with this script's root."""
    return run_logged(cmd, log, ROOT)[0]


def evaluate(cli, truth, result, log):
    j = json.loads(run([cli, "eval", "--truth", truth, "--result", result, "--json"], log).stdout)
    return j["mpjpe_mm"], j["world_mpjpe_mm"]


def detections_vs_truth(det_path, obs_path):
    """2D distance (px) of the detected keypoints from the true projections, common names only."""
    d, c = json.load(open(det_path)), json.load(open(obs_path))
    # The detections are COCO-17 names; the truth file holds common keypoint names.
    coco = {"left_shoulder": "left_shoulder", "right_shoulder": "right_shoulder", "left_elbow": "left_elbow",
            "right_elbow": "right_elbow", "left_wrist": "left_wrist", "right_wrist": "right_wrist", "left_hip": "left_hip",
            "right_hip": "right_hip", "left_knee": "left_knee", "right_knee": "right_knee", "left_ankle": "left_ankle",
            "right_ankle": "right_ankle"}
    errs, seen, total = [], 0, 0
    for name, common in coco.items():
        if name not in d["joints"] or common not in c["joints"]:
            continue
        i, k = d["joints"].index(name), c["joints"].index(common)
        for fd, fc in zip(d["frames"], c["clean"]):
            total += 1
            p, q = fd[i], fc[k]
            if p is None or q is None or (len(p) > 2 and p[2] <= 0):
                continue
            seen += 1
            errs.append(np.hypot(p[0] - q[0], p[1] - q[1]))
    return float(np.median(errs)) if errs else float("nan"), float(np.mean(errs)) if errs else float("nan"), seen / max(total, 1)


def input_label(cued):
    """The 2D-input column of a track-video row."""
    return ("pixels (MoveNet Thunder) + silhouette + flow from the video (`--cues joints,silhouette,flow`: median "
            "background subtraction, Lucas-Kanade)") if cued else "pixels (MoveNet Thunder)"


def person_box(obs_path, margin=0.35):
    j = json.load(open(obs_path))
    pts = [p for p in j["clean"][0] if p is not None]
    us, vs = [p[0] for p in pts], [p[1] for p in pts]
    w, h = max(us) - min(us), max(vs) - min(vs)
    m = margin * max(w, h)
    return f"{int(min(us) - m)},{int(min(vs) - m)},{int(w + 2 * m)},{int(h + 2 * m)}"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    args = ap.parse_args()
    cli = os.path.join(ROOT, args.build, "priortrack")
    out = os.path.join(ROOT, "build", "results_rendered")
    os.makedirs(out, exist_ok=True)
    log = []
    E = experiment("walk07", DATA)
    train = E.train
    prior = os.path.join(out, "walk07.model")
    run([cli, "learn", *E.learn_args(), "--quiet", "--out", prior] + train, log)
    E_PCA = experiment("walk07_pca", DATA)
    pca_prior = os.path.join(out, "walk07_pca.model")
    run([cli, "learn", *E_PCA.learn_args(), "--out", pca_prior] + E_PCA.train, log)
    walk = E.held_out[0]
    real_bg = os.path.join(DATA, "real", "pose2sim-balance", "videos", "cam02.mp4")
    plain_bg = os.path.join(out, "plain.png")
    from PIL import Image  # Debian python3-pil
    h, w = 960, 1280
    y = np.linspace(0, 1, h)[:, None, None]
    img = np.broadcast_to((0.75 - 0.2 * y) * np.array([200, 195, 185]), (h, w, 3)).copy()
    img[int(h * 0.62):] = [120, 110, 100]
    Image.fromarray(np.clip(img, 0, 255).astype(np.uint8)).save(plain_bg)
    rows = []
    for bg_label, bg in [("real (first frame of Pose2Sim cam02.mp4: a lab, a person in it)", real_bg),
                         ("plain (generated wall and floor)", plain_bg)]:
        tag = "real" if bg == real_bg else "plain"
        d = os.path.join(out, tag)
        run([cli, "render", "--mocap", walk, *E.rate_args(), "--auto-camera", "--width", w, "--height", h, "--background", bg,
             "--joints", "all", "--noise-px", "0", "--seed", "1", "--out", d], log)
        obs = os.path.join(d, "cam.obs.json")
        cam = os.path.join(d, "camera.json")
        json.dump(json.load(open(obs))["camera"], open(cam, "w"))
        truth = os.path.join(d, "truth.bvh")
        box = person_box(obs)
        for prior_label, prior_args, ptag in [("B-GPDM, 07's other walks", ["--prior", prior], "b07"),
                                              ("none", ["--prior", "none", "--skeleton", E.skeleton], "none"),
                                              ("PCA motion model (pca-motion), 07's other walks", ["--prior", pca_prior], "pca"),
                                              ("B-GPDM, 07's other walks", ["--prior", prior], "b07_cues"),
                                              ("PCA motion model (pca-motion), 07's other walks", ["--prior", pca_prior], "pca_cues")]:
            cued = ptag.endswith("_cues")
            cue_args = ["--cues", "joints,silhouette,flow"] if cued else []
            bvh = os.path.join(d, f"video_{ptag}.bvh")
            det = os.path.join(d, f"video_{ptag}.det.json")
            report = os.path.join(d, f"video_{ptag}.report.json")
            png = None if cued else os.path.join(ROOT, "docs", "images", f"rendered_{tag}_{ptag}.png")
            if tag == "plain" and not cued:  # the same walk and camera for both backgrounds: the baseline once
                for joints in ("all", "thesis9"):
                    sobs = os.path.join(d, f"synth_{joints}.json")
                    run([cli, "synth", "--mocap", walk, *E.rate_args(), "--camera", cam, "--joints", joints, "--noise-px", "0",
                         "--out", sobs], log)
                    sb = os.path.join(d, f"synth_{joints}_{ptag}.bvh")
                    run([cli, "track"] + prior_args + ["--obs", sobs, "--out", sb, "--no-view", "--quiet"], log)
                    r2, w2 = evaluate(cli, truth, sb, log)
                    rows.append(("(same walk and camera)", prior_label, f"noise-free synthetic 2D, {joints}", r2, w2, "", None))
            try:
                run([cli, "track-video", "--video", os.path.join(d, "cam.mp4"), "--camera", cam, "--person-box", box] + prior_args +
                    cue_args + ["--out", bvh, "--keypoints-out", det, "--report", report] +
                    (["--overlay-png", png] if png else []) + ["--no-view", "--quiet"], log)
            except RuntimeError as e:
                rows.append((bg_label, prior_label, input_label(cued), None, None, str(e).splitlines()[-1], None))
                continue
            med, mean, rate = detections_vs_truth(det, obs)
            rep = json.load(open(report))
            r, wd = evaluate(cli, truth, bvh, log)
            rows.append((bg_label, prior_label, input_label(cued), r, wd,
                         f"detector vs true 2D: median {med:.1f} px, mean {mean:.1f} px, {100 * rate:.0f} % of the limb points found; "
                         f"{rep['detector_fps']:.1f} detector frames/s", png))
    crowd = crowd_and_focal(cli, out, walk, prior, plain_bg, w, h, E, log)
    write_md(rows, log, args, E, crowd)


def follow_check(det_path, obs_path, names=("left_shoulder", "right_shoulder", "left_hip", "right_hip", "left_knee",
                                             "right_knee", "left_ankle", "right_ankle")):
    """Per frame, the median distance (px) of the detections from the main person's true 2D."""
    d, c = json.load(open(det_path)), json.load(open(obs_path))
    out = []
    for fd, fc in zip(d["frames"], c["clean"]):
        e = []
        for n in names:
            if n not in d["joints"] or n not in c["joints"]:
                continue
            p, q = fd[d["joints"].index(n)], fc[c["joints"].index(n)]
            if p is None or q is None or (len(p) > 2 and p[2] <= 0):
                continue
            e.append(np.hypot(p[0] - q[0], p[1] - q[1]))
        out.append(float(np.median(e)) if e else float("nan"))
    return np.array(out)


def camera_frame_errors(cli, truth_bvh, result_bvh, cam, result_in_world, log):
    """Root-aligned (pelvis) and unaligned mean joint errors (mm) in the camera's frame: the truth
    (world) moved into it by the camera; the result too when it is in the calibration's world
    (tracked with `--camera`), as it is when tracked with a guessed camera (its world is the
    guessed camera's frame)."""
    R, t = np.array(cam["camera_R_world"]), np.array(cam["camera_t_world"])
    def joints(bvh, to_camera):
        csv_path = bvh + ".fk.csv"
        run([cli, "fk", bvh, "--out", csv_path], log)
        rows = list(csv.DictReader(open(csv_path)))
        names = [k[:-2] for k in rows[0] if k.endswith("_x")]
        P = np.array([[[float(r[f"{n}_{c}"]) for c in "xyz"] for n in names] for r in rows])
        return names, (P @ R.T + t if to_camera else P)
    tn, T = joints(truth_bvh, True)
    rn, P = joints(result_bvh, result_in_world)
    common = [n for n in tn if n in rn]
    T = T[:, [tn.index(n) for n in common]]
    P = P[:len(T), [rn.index(n) for n in common]]
    T = T[:len(P)]
    root = common.index("pelvis")
    aligned = np.linalg.norm((P - P[:, root:root + 1]) - (T - T[:, root:root + 1]), axis=2).mean()
    return float(aligned), float(np.linalg.norm(P - T, axis=2).mean())


def crowd_and_focal(cli, out, walk, prior, plain_bg, w, h, E, log):
    """Two more cases on the plain background: a passer-by (another subject, CMU 35_01) who enters
    at frame 10 ahead of the walker, 1 m nearer the camera, and walks the other way across it; and
    the walk without its camera (guessed from the image size), with and without --refine-focal."""
    res = {}
    plain = os.path.join(out, "plain")
    cam = json.load(open(os.path.join(plain, "camera.json")))
    R = np.array(cam["camera_R_world"])
    view, across = R[2], R[0]  # the camera's viewing direction and image x axis, world
    truth_obs = json.load(open(os.path.join(plain, "cam.obs.json")))
    us = [f[0][0] for f in truth_obs["clean"] if f[0] is not None]
    ahead = across * (1.0 if us[-1] > us[0] else -1.0)  # the walker's direction across the image
    offset = -1000.0 * view + 3000.0 * ahead
    other = os.path.join(DATA, "cmu", "35", "35_01.amc")
    d = os.path.join(out, "crowd")
    run([cli, "render", "--mocap", walk, *E.rate_args(), "--camera", os.path.join(plain, "camera.json"), "--background",
         plain_bg, "--joints", "all", "--noise-px", "0", "--seed", "1", "--out", d, "--other", other,
         "--other-offset", ",".join(f"{x:.0f}" for x in offset), "--other-turn", "180", "--other-start", "10"], log)
    obs = os.path.join(d, "cam.obs.json")
    truth = os.path.join(d, "truth.bvh")
    cases = {"alone": (os.path.join(plain, "cam.mp4"), os.path.join(plain, "cam.obs.json"), os.path.join(plain, "truth.bvh")),
             "crowd": (os.path.join(d, "cam.mp4"), obs, truth)}
    for tag, (video, tobs, ttruth) in cases.items():
        bvh, det = os.path.join(d, f"{tag}.bvh"), os.path.join(d, f"{tag}.det.json")
        png = os.path.join(ROOT, "docs", "images", "rendered_crowd.png") if tag == "crowd" else None
        cmd = [cli, "track-video", "--video", video, "--camera", os.path.join(plain, "camera.json"), "--prior", prior,
               "--out", bvh, "--keypoints-out", det, "--no-view", "--quiet"]
        if png:
            cmd += ["--overlay-png", png]
        run(cmd, log)
        per_frame = follow_check(det, tobs)
        r, wd = evaluate(cli, ttruth, bvh, log)
        err_csv = bvh + ".err.csv"
        run([cli, "eval", "--truth", ttruth, "--result", bvh, "--csv", err_csv], log)
        per_frame_mm = np.array([float(row["mpjpe_mm"]) for row in csv.DictReader(open(err_csv))])
        res[tag] = dict(err=r, world=wd, per_frame=per_frame, per_frame_mm=per_frame_mm, png=png)
    plain_truth = os.path.join(plain, "truth.bvh")
    r, wd = camera_frame_errors(cli, plain_truth, os.path.join(d, "alone.bvh"), cam, True, log)
    res["true_camera"] = dict(err=r, world=wd, focal=cam["fx"])
    for tag, extra in [("guessed", []), ("guessed_refined", ["--refine-focal"])]:
        bvh, rep = os.path.join(d, f"{tag}.bvh"), os.path.join(d, f"{tag}.report.json")
        run([cli, "track-video", "--video", os.path.join(plain, "cam.mp4"), "--prior", prior, "--out", bvh, "--report", rep,
             "--no-view", "--quiet"] + extra, log)
        r, wd = camera_frame_errors(cli, plain_truth, bvh, cam, False, log)
        res[tag] = dict(err=r, world=wd, focal=json.load(open(rep))["focal_px"][0])
    res["true_focal"] = cam["fx"]
    res["offset"] = offset
    return res


def write_md(rows, log, args, E, crowd):
    L = ["# A rendered video with ground truth: pixels to BVH (issue 10)", "",
         f"Generated by `/usr/bin/python3 scripts/video/results_rendered.py --build {args.build}` on {time.strftime('%Y-%m-%d')} "
         f"({machine()}).", "",
         f"The held-out CMU walk {E.names('held_out')} ({E.rate_hz} Hz, 79 frames) drawn by `priortrack render` (volumetric body, shaded, per-part colours, "
         "texture) at 1280x960 with the automatic camera, over a real background (the first frame of a bundled Pose2Sim video: "
         "a lab with a real person standing in it, so two people are in view and the rendered walker is picked with "
         "`--person-box` around its first-frame joints) and over a plain one. `track-video` then runs the whole pipeline from the "
         "pixels with the defaults (MoveNet Thunder, automatic sigma_e, estimated proportions). Errors against the rendered "
         "truth: root-aligned mean per-joint error and world error (no alignment: the depth of one camera), mm.", "",
         "| background | prior | 2D input | root-aligned mm | world mm | notes |", "|---|---|---|---|---|---|"]
    for bg, pr, inp, r, wd, note, _ in rows:
        if r is None:
            L.append(f"| {bg} | {pr} | {inp} | failed | — | {note} |")
        else:
            L.append(f"| {bg} | {pr} | {inp} | {r:.1f} | {wd:.0f} | {note} |")
    pics = [(bg, pr, p) for bg, pr, _, r, _, _, p in rows if p]
    if pics:
        L += ["", "Overlays of the middle frame (detections yellow, tracked skeleton red):", ""]
        for bg, pr, p in pics:
            L.append(f"* {bg.split(' (')[0]} background, {pr}: ![{bg} {pr}](../images/{os.path.basename(p)})")
    L += ["", "Reading: the gap between the pixel rows and the synthetic-2D rows is what the 2D front end costs. On the plain "
          "background MoveNet finds the rendered walker's limbs within a few pixels in almost every frame, yet the 3D error "
          "grows several-fold: its keypoints are not the skeleton's joint centres (a detector's hip is not a mocap hip; the "
          "multi-view tracker estimates that offset, one view cannot), it misses or swaps limbs in some frames, and one view "
          "does not undo that in depth. On the real lab frame MoveNet does not find the small rendered walker beside the real "
          "person standing there; the person follower then refuses the real person that only reaches into the given box "
          "(it used to take any overlap), so the run stops with a clear error instead of tracking the wrong person.", ""]
    def plain(prior_start, cued):
        return next((r for bg, pr, inp, r, _, _, _ in rows
                     if bg.startswith("plain") and pr.startswith(prior_start) and inp == input_label(cued) and r is not None), None)
    b, bc, pc, pcc = plain("B-GPDM", False), plain("B-GPDM", True), plain("PCA", False), plain("PCA", True)
    if None not in (b, bc, pc, pcc):
        L += [f"From the pixels of the plain-background walk, the PCA motion model of the same four walks gives {pc:.1f} mm "
              f"against the B-GPDM's {b:.1f} mm: it holds the whole cycle to a few coefficients and a phase, so the "
              "detector's misplaced or swapped limbs in a frame move it less. The silhouette and flow cues, taken from the same "
              f"video, cut the PCA track to {pcc:.1f} mm ({100 * (pc - pcc) / pc:.0f}%) and the B-GPDM's to {bc:.1f} mm "
              f"({100 * (b - bc) / b:.0f}%).", ""]
    a, c = crowd["alone"], crowd["crowd"]
    off = (c["per_frame"] > 30).sum()
    worst = np.nanmax(c["per_frame"])
    bad = [int(i) for i in np.where(c["per_frame"] > 30)[0]]
    L += ["## Several people: a passer-by crosses in front", "",
          "The same walk and camera on the plain background with a second person (`render --other`: CMU 35_01, another "
          "subject, tinted) who enters at frame 10 three metres ahead of the walker and one metre nearer the camera, turned "
          "to walk the other way (`--other-turn 180`), so the two cross and the passer-by hides the walker for a few frames. "
          "`track-video` with the defaults (the largest person of the first frame, followed by keypoint proximity) and the "
          "B-GPDM; the detections are compared per frame with the walker's true 2D (median over shoulders, hips, knees, ankles).", "",
          "| video | root-aligned mm | world mm | frames whose detections are > 30 px from the walker | worst frame px | frames with 3D error > 150 mm |", "|---|---|---|---|---|---|",
          f"| the walker alone | {a['err']:.1f} | {a['world']:.0f} | {(a['per_frame'] > 30).sum()} of {len(a['per_frame'])} | {np.nanmax(a['per_frame']):.1f} | {[int(i) for i in np.where(a['per_frame_mm'] > 150)[0]]} |",
          f"| with the passer-by | {c['err']:.1f} | {c['world']:.0f} | {off} of {len(c['per_frame'])} (frames {bad}) | {worst:.1f} | {[int(i) for i in np.where(c['per_frame_mm'] > 150)[0]]} |", "",
          "Reading: the follower never moves to the passer-by for good: after the crossing the detections are back on the walker "
          "within a few pixels. During the crossing the single-person crop sees mostly the nearer person, so the listed frames' "
          "limb keypoints lie on the passer-by instead of being missing. The torso-colour check (video/appearance.h), which "
          "refuses a differently dressed person taken whole, does not catch them: the shoulders and hips stay on the walker. "
          "The 3D track goes wrong through the crossing and for some frames after it (last column), and the first pass's noise "
          "and proportion estimates see those frames too. A robust loss on the keypoints (`--robust huber|cauchy`) made both "
          "videos worse when tried by hand. Per-keypoint identity (which limb belongs to whom) is what is missing.", ""]
    if c.get("png"):
        L += [f"Overlay of the middle frame: ![crowd](../images/{os.path.basename(c['png'])})", ""]
    g, gr = crowd["guessed"], crowd["guessed_refined"]
    L += ["## Without a calibration: the guessed camera and --refine-focal", "",
          "The plain-background walk tracked without `--camera`: the camera is guessed from the image size (65 degrees "
          "diagonal field of view, calibration.h), then with `--refine-focal` (the focal length estimated in the calibration "
          "batch, tracker.h). The true focal length of the rendering camera is "
          f"{crowd['true_focal']:.0f} px.", "",
          "Errors in the camera's frame (the truth moved into it by the true camera; a track with a guessed camera is in "
          "the guessed camera's frame), over every joint both skeletons have: root-aligned (pelvis) and unaligned, mm.", "",
          "| camera | focal px | root-aligned mm | unaligned (camera frame) mm |", "|---|---|---|---|",
          f"| the true camera (`--camera`) | {crowd['true_focal']:.0f} | {crowd['true_camera']['err']:.1f} | {crowd['true_camera']['world']:.0f} |",
          f"| guessed from the image size | {g['focal']:.0f} | {g['err']:.1f} | {g['world']:.0f} |",
          f"| guessed, `--refine-focal` | {gr['focal']:.0f} | {gr['err']:.1f} | {gr['world']:.0f} |", "",
          "Reading: with one view the focal length trades against the person's distance, so only perspective (the body's depth "
          "extent against its distance) and the prior's bone lengths pin it. "
          + ("Here the refinement moved toward the true focal length. " if abs(np.log(gr['focal'] / crowd['true_focal'])) <
             abs(np.log(g['focal'] / crowd['true_focal'])) else
             "Here it did not move toward the true focal length: MoveNet's keypoints are not the skeleton's joint centres "
             "(a detector's hip is not a mocap hip), which biases that weak cue. ")
          + "With exact 2D joints the test `TrackerDefaults.RefinedFocalLengthMovesTowardTheTrueCamera` requires it to "
          "remove at least half of a 25% (or 20%) focal error, in log. It is off by default; a "
          "calibration is always better.", "",
          "Commands:", "", "```"] + log + ["```", ""]
    path = os.path.join(ROOT, "docs", "results", "video_rendered.md")
    open(path, "w").write("\n".join(L))
    print("wrote", path)


if __name__ == "__main__":
    main()
