"""Notebook-style example: learn a Balanced GPDM from four CMU walks, track a held-out walk from
noisy 2D joints, and plot the latent space, the per-frame error and one tracked pose.

    /usr/bin/python3 examples/learn_track_plot.py [OUT_DIR]

Data: $PRIORTRACK_DATA/cmu/07 (default ../shared/data). The plots need matplotlib (Debian:
python3-matplotlib); without it the example still learns, tracks and prints the errors.
Writes OUT_DIR/example.png, OUT_DIR/tracked.bvh and OUT_DIR/view.html (default out/example).
"""
import os
import pathlib
import sys

import numpy as np

import priortrack as pt

# %% The data: four walks of subject 07 to learn from, a fifth one to track.
root = pathlib.Path(os.environ.get("PRIORTRACK_DATA", pathlib.Path(__file__).resolve().parents[2] / "shared" / "data"))
walks = root / "cmu" / "07"
if not (walks / "07_11.amc").is_file():
    print(f"{walks}/07_11.amc not found: set PRIORTRACK_DATA to the folder holding cmu/", file=sys.stderr)
    sys.exit(1 if os.environ.get("CI", "") not in ("", "false", "0") else 77)  # 77: CTest's skip
out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out/example")
out.mkdir(parents=True, exist_ok=True)
train = [pt.load_motion(str(walks / f"07_{n}.amc")) for n in ("01", "02", "09", "10")]
held_out = pt.load_motion(str(walks / "07_11.amc"))
print(held_out)

# %% Learn the prior: 3-D latent space, exp-map poses, 30 Hz (as the README's CLI example).
prior = pt.learn("bgpdm", train, latent_dim=3, param="expmap", subsample=4, iters=300)
print(prior, prior.learn_summary["message"])

# %% Synthesise 2D joint tracks of the held-out walk (9 points, 1 px noise) and track them.
obs, truth = pt.synth(held_out, joints="thesis9", noise_px=1.0, no_global_motion=True, subsample=4, seed=1,
                      with_truth=True)
result = pt.track(prior, obs, sigma_e=1.0)
errors = pt.evaluate(truth, result.motion, obs)
print(f"mean 3D error {errors['mpjpe_mm']:.1f} mm, 2D {errors['reproj_px']:.2f} px, "
      f"{result.report['tracked_fps']:.0f} frames/s")
pt.save_motion(str(out / "tracked.bvh"), result.motion)
if pt.viewer_available():
    pt.write_viewer(out / "view.html", [result.motion, truth], labels=["tracked", "truth"], observations=obs,
                    prior=prior, latent=result.latent, truth=1)

# %% Plots (optional: matplotlib).
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib not installed: no plots")
    sys.exit(0)
fig, ax = plt.subplots(1, 3, figsize=(15, 4.5))
X = prior.latent
start = 0
for n in prior.sequence_lengths:
    ax[0].plot(X[start:start + n, 0], X[start:start + n, 1], ".-", lw=0.8, ms=3)
    start += n
ax[0].plot(result.latent[:, 0], result.latent[:, 1], "k-", lw=2, label="tracked")
ax[0].set(title="latent space (x1, x2)", xlabel="x1", ylabel="x2")
ax[0].legend()
per_frame = [f["mpjpe_mm"] for f in errors.get("per_frame", [])] if "per_frame" in errors else None
if per_frame is None:  # per-frame errors from the joint positions
    names = truth.joint_position_names("common")
    pelvis = names.index("pelvis") if "pelvis" in names else 0
    a, b = truth.joint_positions("common"), result.motion.joint_positions("common")
    a, b = a - a[:, pelvis:pelvis + 1], b - b[:, pelvis:pelvis + 1]
    per_frame = np.nanmean(np.linalg.norm(a - b, axis=2), axis=1)
ax[1].plot(per_frame)
ax[1].set(title=f"3D error per frame (mean {errors['mpjpe_mm']:.1f} mm)", xlabel="frame", ylabel="mm")
f = obs.frames // 2
for motion, colour, label in ((truth, "tab:green", "truth"), (result.motion, "tab:red", "tracked")):
    P = motion.joint_positions("all")[f]
    ax[2].plot(P[:, 0], P[:, 1], "o", color=colour, ms=3, label=label)
ax[2].set(title=f"frame {f}: joints (x, y in mm)", aspect="equal")
ax[2].legend()
fig.tight_layout()
fig.savefig(out / "example.png", dpi=90)
print(f"wrote {out / 'example.png'}")
