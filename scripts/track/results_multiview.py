#!/usr/bin/env python3
"""Issue 11 results: several calibrated cameras (docs/results/multiview.md).

Real multi-view capture (PRIORTRACK_DATA/real/pose2sim-balance: 4 calibrated phone views, OpenPose
BODY_25B detections, 60 fps, 100 frames). The four views are imported with their calibration
(`import-openpose`, lens distortion removed) and then
  * triangulated linearly (`priortrack triangulate`: DLT with per-view confidences, RANSAC over
    views), the `none` reference;
  * tracked together by the multi-view tracker (`priortrack track --obs cam1 ... --obs cam4`,
    defaults: automatic sigma_e, estimated body proportions) with the `none` prior on CMU
    subject 49's skeleton and with a Balanced GPDM of subject 49's balance trials.
Everything is compared with the peer's 4-view triangulation (reference/Balancing_for_IK.trc,
Pose2Sim's own, TRC (x, y, z) = lab (z, x, y), m): mean 3D distance per joint in the lab frame
(no alignment), reprojection into each view against the OpenPose detections, and bone-length
variation over time.

The balance trials and the B-GPDM's options are the experiment `balance49` of
scripts/experiments.json.

Usage: /usr/bin/python3 scripts/track/results_multiview.py [--build build]
"""
import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
sys.path.insert(0, os.path.join(HERE, "..", "video"))
from results_common import machine, run_logged  # noqa: E402
from experiments import experiment  # noqa: E402
from results_video import JOINTS, read_fk, read_trc  # noqa: E402  (issue 10's readers of the same capture)

ROOT = os.path.dirname(os.path.dirname(HERE))
DATA = os.environ.get("PRIORTRACK_DATA", os.path.join(ROOT, "..", "shared", "data"))
CAPTURE = os.path.join(DATA, "real", "pose2sim-balance")
VIEWS = ["cam01", "cam02", "cam03", "cam04"]
# Bones whose length a skeleton keeps constant (common keypoint pairs).
BONES = [("left_hip", "left_knee"), ("right_hip", "right_knee"), ("left_knee", "left_ankle"),
         ("right_knee", "right_ankle"), ("left_shoulder", "left_elbow"), ("right_shoulder", "right_elbow"),
         ("left_elbow", "left_wrist"), ("right_elbow", "right_wrist")]
TRC_NAME = {kp: n for n, kp in JOINTS}


def run(cmd, log):
    """results_common.run_logged with this script's root."""
    return run_logged(cmd, log, ROOT)


def read_points_csv(path):
    """fk / triangulate CSV -> {name: frames x 3} (NaN where empty)."""
    lines = open(path).read().splitlines()
    head = lines[0].split(",")
    names = [h[:-2] for h in head[2::3]]
    rows = [[float(x) if x else np.nan for x in l.split(",")[2:]] for l in lines[1:] if l.strip()]
    a = np.array(rows).reshape(len(rows), len(names), 3)
    return {n: a[:, i, :] for i, n in enumerate(names)}


# Per-view sigma_e settings of the robustness table: the automatic estimate, then given ones
# around it (the estimate on this capture is about 17 / 11 / 30 / 15 px).
ROBUSTNESS_SIGMAS = ["auto", "17,11.4,24,12", "17,11.4,30,10", "15,10,25,10", "17,11.4,20,15.3"]


def read_obs(path):
    j = json.load(open(path))
    c = j["camera"]
    K = np.array([[c["fx"], 0, c["cx"]], [0, c["fy"], c["cy"]], [0, 0, 1.0]])
    R, t = np.array(c["camera_R_world"]), np.array(c["camera_t_world"])
    names = j["joints"]
    frames = []
    for fr in j["frames"]:
        frames.append([(p if p is not None else [np.nan, np.nan, 0.0]) for p in fr])
    pts = np.array([[(p + [1.0])[:3] if len(p) == 2 else p for p in fr] for fr in frames], dtype=float)
    return {"K": K, "R": R, "t": t, "names": names, "points": pts, "set": j["joint_set"]}


def project(obs, X):
    """World points (n x 3, mm) -> pixels (n x 2)."""
    Xc = X @ obs["R"].T + obs["t"]
    uv = Xc @ obs["K"].T
    return uv[:, :2] / uv[:, 2:3]


def common_columns(obs):
    """Observation column of each JOINTS keypoint in a body25b observation file (import-openpose)."""
    # import-openpose writes the body25b names; map them to the common keypoints used here.
    b25b = {"LHip": "left_hip", "RHip": "right_hip", "LKnee": "left_knee", "RKnee": "right_knee", "LAnkle": "left_ankle",
            "RAnkle": "right_ankle", "LBigToe": "left_toe", "RBigToe": "right_toe", "Neck": "neck", "Head": "head",
            "LShoulder": "left_shoulder", "RShoulder": "right_shoulder", "LElbow": "left_elbow", "RElbow": "right_elbow",
            "LWrist": "left_wrist", "RWrist": "right_wrist"}
    out = {}
    for c, n in enumerate(obs["names"]):
        kp = b25b.get(n, n)
        out[kp] = c
    return out


def residuals(obs, pts3d, frames):
    """Detection-minus-projection vectors (n x 2, px) of the observed points of one view."""
    cols = common_columns(obs)
    res = []
    for _, kp in JOINTS:
        if kp not in pts3d or kp not in cols:
            continue
        P = pts3d[kp][:frames]
        det = obs["points"][:frames, cols[kp], :]
        ok = np.isfinite(P).all(1) & (det[:, 2] > 0)
        if ok.any():
            res.append(det[ok, :2] - project(obs, P[ok]))
    return np.concatenate(res) if res else np.zeros((0, 2))


def reprojection(obs, pts3d, frames):
    """Mean px distance of projected 3D keypoints from the detections, over observed points."""
    r = residuals(obs, pts3d, frames)
    return float(np.linalg.norm(r, axis=1).mean()) if len(r) else float("nan")


def mean_residual(obs, pts3d, frames):
    """Mean detection-minus-projection vector (px) over the observed points of one view."""
    r = residuals(obs, pts3d, frames)
    return r.mean(0) if len(r) else np.array([np.nan, np.nan])


def target_text(rows, peer):
    """Which views meet the per-view reprojection target for the first tracker row (prior none): no worse than
    the DLT triangulation (rows[0]) and the peer's."""
    ours, dlt = rows[1][2], rows[0][2]
    met = [v for v, a, b, c in zip(VIEWS, ours, dlt, peer[2]) if a <= min(b, c)]
    missed = [f"{v} ({a:.1f} against {min(b, c):.1f} px)" for v, a, b, c in zip(VIEWS, ours, dlt, peer[2]) if a > min(b, c)]
    if not missed:
        return "met in every view"
    return ("met in " + (", ".join(met) if met else "no view") + ", not in " + ", ".join(missed))


def distances(pts, ref, frames):
    """Per-joint mean 3D distance (mm) in the lab frame, over frames where both have the joint."""
    out = {}
    for n, kp in JOINTS:
        if kp not in pts:
            continue
        d = np.linalg.norm(pts[kp][:frames] - ref[n][:frames], axis=1)
        d = d[np.isfinite(d)]
        out[kp] = float(d.mean()) if len(d) else float("nan")
    return out


def bone_variation(pts, frames, names=None):
    """Per bone: mean length (mm) and its standard deviation over frames (mm)."""
    out = {}
    for a, b in BONES:
        pa, pb = (pts[names[a]] if names else pts[a]), (pts[names[b]] if names else pts[b])
        L = np.linalg.norm(pa[:frames] - pb[:frames], axis=1)
        L = L[np.isfinite(L)]
        out[f"{a.split('_')[0][0].upper()} {a.split('_', 1)[1]}-{b.split('_', 1)[1]}"] = (float(L.mean()), float(L.std()))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    args = ap.parse_args()
    cli = os.path.join(ROOT, args.build, "priortrack")
    out = os.path.join(ROOT, "build", "results_multiview")
    os.makedirs(out, exist_ok=True)
    calib = os.path.join(CAPTURE, "calibration", "Calib_qualisys.toml")
    ref = read_trc(os.path.join(CAPTURE, "reference", "Balancing_for_IK.trc"))
    B49 = experiment("balance49", DATA)
    log = []
    obs_files = []
    for view in VIEWS:
        obs = os.path.join(out, f"{view}.json")
        run([cli, "import-openpose", os.path.join(CAPTURE, "pose", view), "--model", "body25b", "--camera", calib,
             "--camera-name", "cam_0" + view[-1], "--fps", "60", "--out", obs], log)
        obs_files.append(obs)
    views = [read_obs(f) for f in obs_files]
    frames = min(len(views[0]["points"]), len(ref["Head"]))
    obs_args = [a for f in obs_files for a in ("--obs", f)]

    rows = []  # (label, per-joint distance dict, reprojection per view, bone variation, seconds)
    # 1. the linear triangulation
    tri_csv, tri_report = os.path.join(out, "dlt.csv"), os.path.join(out, "dlt.json")
    _, sec = run([cli, "triangulate"] + obs_args + ["--out", tri_csv, "--report", tri_report], log)
    tri = read_points_csv(tri_csv)
    rows.append(("DLT triangulation (ours, RANSAC over views)", distances(tri, ref, frames),
                 [reprojection(v, tri, frames) for v in views], bone_variation(tri, frames), sec,
                 json.load(open(tri_report))["coverage"], [mean_residual(v, tri, frames) for v in views]))
    # 2. the multi-view tracker
    prior = os.path.join(out, "cmu49_bgpdm.model")
    run([cli, "learn", *B49.learn_args(), "--quiet", "--out", prior, *B49.train], log)
    none = ["--prior", "none", "--skeleton", B49.skeleton]
    for label, prior_args, tag in [("multi-view tracker, prior none (CMU 49 skeleton)", none, "none"),
                                   ("multi-view tracker, B-GPDM CMU 49 balance", ["--prior", prior], "b49"),
                                   ("ablation: prior none, keypoint offsets off", none + ["--keypoint-offsets", "off"], "none_nooff"),
                                   ("ablation: prior none, proportions fixed", none + ["--fixed-proportions"], "none_fixed")]:
        bvh, report = os.path.join(out, f"mv_{tag}.bvh"), os.path.join(out, f"mv_{tag}.report.json")
        _, sec = run([cli, "track"] + prior_args + obs_args + ["--out", bvh, "--report", report, "--quiet", "--no-view"], log)
        fk = os.path.join(out, f"mv_{tag}.csv")
        run([cli, "fk", bvh, "--out", fk], log)
        pts = read_fk(fk)
        rep = json.load(open(report))
        rows.append((label, distances(pts, ref, frames), [reprojection(v, pts, frames) for v in views],
                     bone_variation(pts, frames), sec, 1.0, rep, [mean_residual(v, pts, frames) for v in views]))
    # 3. robustness: the `none` tracker under other per-view noise levels a user could give, with
    # the joint limits as soft walls (the default) and as hard bounds (--joint-limit-sigma 0).
    robust = []  # (setting, walls, mean distance, mean reprojection, worst frame's reprojection, seconds)
    for setting in ROBUSTNESS_SIGMAS:
        for walls, extra in [("soft walls (default)", []), ("hard bounds", ["--joint-limit-sigma", "0"])]:
            tag = "rb_" + setting.replace(",", "_") + ("_hard" if extra else "")
            bvh, report = os.path.join(out, f"{tag}.bvh"), os.path.join(out, f"{tag}.report.json")
            sigma = [] if setting == "auto" else ["--sigma-e", setting]
            _, sec = run([cli, "track"] + none + obs_args + sigma + extra +
                         ["--out", bvh, "--report", report, "--quiet", "--no-view"], log)
            fk = os.path.join(out, f"{tag}.csv")
            run([cli, "fk", bvh, "--out", fk], log)
            pts = read_fk(fk)
            d = [x for x in distances(pts, ref, frames).values() if x == x]
            per_frame = json.load(open(report))["per_frame"]["reprojection_px"]
            robust.append((setting, walls, float(np.mean(d)), float(np.mean([reprojection(v, pts, frames) for v in views])),
                           float(np.max(per_frame)), sec))
    # 4. the peer's triangulation itself
    peer = {kp: ref[n] for n, kp in JOINTS}
    peer_row = ("peer triangulation (Pose2Sim, reference)", None, [reprojection(v, peer, frames) for v in views],
                bone_variation(peer, frames), float("nan"), 1.0, [mean_residual(v, peer, frames) for v in views])
    write_md(rows, peer_row, robust, frames, log, args)


def batch_text(report):
    """The proportion batch of a tracker report (REPORT.json proportions.batch), or nothing."""
    b = report.get("proportions", {}).get("batch")
    if not b or not b.get("frames"):
        return ""
    return (f", proportion batch {b['frames']} frames, cost {b['initial_cost']:.0f} -> {b['final_cost']:.0f} in "
            f"{b['iterations']} iterations" + ("" if b["converged"] else " (iteration limit)"))


def write_md(rows, peer, robust, frames, log, args):
    L = ["# Several calibrated cameras (issue 11)", "",
         f"Generated by `/usr/bin/python3 scripts/track/results_multiview.py --build {args.build}` on "
         f"{time.strftime('%Y-%m-%d')} ({machine()}).", "",
         "Pose2Sim's balance capture (`real/pose2sim-balance`): 4 calibrated phone views (1088x1920, 60 fps, "
         f"{frames} frames) with OpenPose BODY_25B detections, imported with the Qualisys calibration "
         "(`import-openpose --camera Calib_qualisys.toml --camera-name cam_0N`: lens distortion removed, world = the lab "
         "frame in mm). The reference is the peer's own 4-view triangulation (`reference/Balancing_for_IK.trc`), "
         "not ground truth. Distances are in the lab frame, without any alignment, on 16 joints (hips, knees, ankles, "
         "big toes, neck, head top, shoulders, elbows, wrists).", "",
         "## Against the peer's triangulation", "",
         "| method | mean distance to the peer, mm | coverage | seconds |", "|---|---|---|---|"]
    for r in rows:
        d = [x for x in r[1].values() if x == x]
        L.append(f"| {r[0]} | {np.mean(d):.1f} | {100 * r[5]:.0f} % | {r[4]:.1f} |")
    L += ["", "Per joint (mm):", "", "| joint | " + " | ".join(r[0] for r in rows) + " |", "|---|" + "---|" * len(rows)]
    for _, kp in JOINTS:
        L.append(f"| {kp} | " + " | ".join(f"{r[1].get(kp, float('nan')):.1f}" for r in rows) + " |")
    L += ["", "## Reprojection into each view (mean px from the OpenPose detections)", "",
          "| method | " + " | ".join(VIEWS) + " | mean |", "|---|" + "---|" * (len(VIEWS) + 1)]
    for r in rows + [peer]:
        L.append(f"| {r[0]} | " + " | ".join(f"{x:.1f}" for x in r[2]) + f" | {np.mean(r[2]):.1f} |")
    L += ["", "## Bone lengths over time (mean length / standard deviation over the frames, mm)", "",
          "A skeleton keeps its bones constant by construction; triangulations do not.", "",
          "| bone | " + " | ".join(r[0] for r in rows + [peer]) + " |", "|---|" + "---|" * (len(rows) + 1)]
    for b in peer[3]:
        L.append(f"| {b} | " + " | ".join(f"{r[3][b][0]:.0f} / {r[3][b][1]:.1f}" for r in rows + [peer]) + " |")
    L += ["", "Mean 2D residual (detection minus projection, px, x / y) per view: a constant offset that no 3D point "
          "removes is the view's calibration or its detector, not the method.", "",
          "| method | " + " | ".join(VIEWS) + " |", "|---|" + "---|" * len(VIEWS)]
    for r in [rows[0], rows[1], peer]:
        L.append(f"| {r[0]} | " + " | ".join(f"{b[0]:+.1f} / {b[1]:+.1f}" for b in r[-1]) + " |")
    L += ["", "## Robustness: other per-view noise levels", "",
          "The `none` tracker (CMU 49 skeleton, every other default) with per-view sigma_e given "
          "(`--sigma-e A,B,C,D`, px for cam01..04) instead of estimated, with the `none` prior's joint limits as soft "
          "walls (the default, `--joint-limit-sigma 0.02`: 0.02 rad past a limit costs one unit) and as Ceres parameter "
          "bounds (`--joint-limit-sigma 0`, the earlier behaviour; both rows with the final pass started from pass 1). Worst frame: the largest per-frame mean reprojection of the "
          "tracked frames (all views), from the report.", "",
          "| sigma_e per view (px) | joint limits | mean distance to the peer, mm | mean reprojection, px | worst frame, px | seconds |",
          "|---|---|---|---|---|---|"]
    for setting, walls, dist, rep, worst, sec in robust:
        L.append(f"| {setting} | {walls} | {dist:.1f} | {rep:.1f} | {worst:.1f} | {sec:.1f} |")
    L += ["", "With bounds, a window's Levenberg-Marquardt step that pushed a pose out of its box was projected back and "
          "shortened, lowered the cost by less than the solve's function tolerance (1 %), and the solve stopped far "
          "from its minimum: the track drifted for tens of frames (with one setting the cost of a window grew from 51 "
          "to 2792 over 18 frames at 1-2 iterations each), or a start 110 px off took 40 frames to recover. The "
          "walls do not shorten steps. The final pass also starts from pass 1's first-window states now, instead of a "
          "second automatic initialisation whose outcome changed with the new sigma_e "
          "(tests/data/test_multiview_real_data.cpp, EveryFrameTracksUnderOtherPerViewNoiseSettings)."]
    tracked = [r for r in rows if len(r) > 7]  # the tracker rows (with their report)
    if tracked:
        L += ["", "Tracker reports: " + "; ".join(
            f"{r[0]}: sigma_e {r[6]['sigma_e']:.2f} px (per view "
            f"{' / '.join(f'{x:.1f}' for x in r[6].get('sigma_e_per_view', []))}), body scale {r[6]['proportions']['scale']:.3f}, "
            f"{r[6]['failed_frames']} failed frames, {r[6]['iterations_per_frame']:.1f} iterations/frame"
            + batch_text(r[6]) for r in tracked) + "."]
    L += ["", "## Notes", "",
          "- sigma_e is estimated per view (issue 11): each camera's own noise, pass 1 from the larger of the views' "
          "mean track noise and each view's residuals against a triangulation of the views, pass 2 from each view's "
          "residuals. Before, one sigma_e for all views (from the track noise, about 1.4 px here: at 60 fps the "
          "detections barely jitter, their errors are slow) gave 29.4 mm and 20.4 / 13.4 / 26.5 / 14.6 px (cam01..04). "
          "cam03, the least consistent view (its detections sit about 25 px off the other views' triangulation, for "
          "the peer's too), now weighs least (its sigma_e at the sigma_e_max bound), so its reprojection grows while the other three shrink; "
          "the per-view reprojection target (no worse than the triangulation in every view) is " + target_text(rows, peer) + ".",
          "- Defaults: automatic sigma_e (two passes), body proportions (global scale + 9 segments) and, with two or more "
          "views that see both hips and both shoulders (as here), keypoint offsets: a 3D correction of where the hip, shoulder, neck, head and chest keypoints sit on the "
          "skeleton (prior sd 25 mm), estimated with the proportions in the calibration batch. An OpenPose hip is not a "
          "mocap hip centre; the ablation rows show what each adds.",
          "- The DLT rows and the peer's reprojection are the triangulations' own consistency with the detections; the "
          "tracker's skeleton keeps its bones constant, so it cannot follow the detections' frame-to-frame jitter and "
          "reprojects a few pixels worse.",
          "- The B-GPDM is learned from CMU subject 49's balance trials (another person, other balance poses); the `none` "
          "prior (joint limits and smoothness) does better with four views, as the views leave the pose little freedom.",
          ]
    L += ["", "Commands:", "", "```"] + log + ["```", ""]
    path = os.path.join(ROOT, "docs", "results", "multiview.md")
    open(path, "w").write("\n".join(L))
    print("wrote", path)


if __name__ == "__main__":
    main()
