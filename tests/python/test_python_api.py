"""The Python package priortrack: NumPy round trips, errors, priors saved and pickled, and a
small learn + track that must give the CLI's numbers (same data, options and seed)."""
import json
import pickle

import numpy as np
import pytest

import priortrack as pt

# Small and fast, but the whole pipeline: two walks at 15 Hz, a 3-D Balanced GPDM, 60
# iterations of SCG; the first 2 s of the held-out walk 07_11 with 1 px noise, no global motion.
TRAIN = ("07_01.amc", "07_02.amc")
LEARN = dict(latent_dim=3, param="expmap", subsample=8, iters=60)
HELD_OUT_RANGE = ":0:240"
SYNTH = dict(joints="thesis9", noise_px=1.0, no_global_motion=True, subsample=4, seed=1)
SIGMA_E = 1.0


def test_motion_arrays_round_trip(fixtures, tmp_path):
    m = pt.load_motion(str(fixtures / "bvh" / "cmu_motionbuilder_style.bvh"))
    dofs = m.dofs
    assert dofs.dtype == np.float64 and dofs.shape == (m.frames, len(m.dof_names))
    assert m.fps > 0 and len(m.joint_names) > 10
    X = m.joint_positions("common")
    assert X.shape == (m.frames, len(m.joint_position_names("common")), 3)
    assert np.isfinite(X[:, :5]).all()
    # Changing the DOFs moves the joints; writing and reading keeps them (BVH text: 1e-3 mm).
    shifted = dofs.copy()
    shifted[:, 2] += 100.0  # a root translation channel: every joint moves by 100 mm
    assert m.dof_names[2].endswith("position"), m.dof_names[:6]
    m.dofs = shifted.astype(np.float32)  # other dtypes are converted ...
    assert np.max(np.abs(m.dofs - shifted)) < 1e-3
    m.dofs = np.asfortranarray(shifted)  # ... and non-C-contiguous arrays copied, exactly
    assert np.array_equal(m.dofs, shifted)
    moved = m.joint_positions("all")
    assert np.max(np.abs(np.linalg.norm(moved - pt.load_motion(str(fixtures / "bvh" / "cmu_motionbuilder_style.bvh"))
                                        .joint_positions("all"), axis=2) - 100.0)) < 1e-6
    out = tmp_path / "m.bvh"
    pt.save_motion(str(out), m)
    back = pt.load_motion(str(out))
    assert back.frames == m.frames
    assert np.max(np.abs(back.joint_positions("all") - moved)) < 1e-2
    # Frame ranges as the CLI's FILE:START:END.
    part = pt.load_motion(str(fixtures / "bvh" / "cmu_motionbuilder_style.bvh") + ":1:3")
    assert part.frames == 2


def test_bad_shapes_and_files_raise_with_the_library_message(fixtures, tmp_path):
    m = pt.load_motion(str(fixtures / "bvh" / "cmu_motionbuilder_style.bvh"))
    with pytest.raises(ValueError, match=r"Motion.dofs: expected an array of shape \(frames, %d\)" % m.dofs.shape[1]):
        m.dofs = np.zeros((3, m.dofs.shape[1] + 1))
    with pytest.raises(ValueError, match="expected an array of shape"):
        m.dofs = np.zeros(m.dofs.shape[1])
    with pytest.raises(ValueError, match="non-finite|finite"):
        bad = m.dofs
        bad[0, 0] = np.nan
        m.dofs = bad
    with pytest.raises(pt.IoError):
        pt.load_motion(str(tmp_path / "missing.bvh"))
    broken = tmp_path / "broken.bvh"
    broken.write_text("HIERARCHY\nROOT hip\n{\n  OFFSET 0 0\n")
    with pytest.raises(pt.ParseError, match=r"broken\.bvh:4: expected a number"):
        pt.load_motion(str(broken))
    bad_obs = tmp_path / "obs.json"
    bad_obs.write_text('{"format": "priortrack-observations", "version": 1, "frames": 3}')
    with pytest.raises(pt.Error, match="obs.json"):
        pt.read_observations(str(bad_obs))
    with pytest.raises(ValueError, match="model must be sgplvm, gpdm, bgpdm or pca-motion"):
        pt.learn("nonsense", [m])
    low = pt.learn("bgpdm", [m], iters=3, pose_dims=6)
    assert low.pose_dim == 6, "pose_dims keeps the six entries that vary most"
    with pytest.raises(ValueError, match="pose vector's size limit"):
        pt.learn("bgpdm", [m], iters=3, pose_dims=-1)
    assert issubclass(pt.ParseError, pt.Error) and issubclass(pt.Error, RuntimeError)


def test_observations_round_trip(fixtures, tmp_path):
    m = pt.load_motion(str(fixtures / "bvh" / "cmu_motionbuilder_style.bvh"))
    obs = pt.synth(m, joints="thesis9", noise_px=0.0, seed=3)
    P = obs.points
    assert P.shape == (m.frames, 9, 3) and P.dtype == np.float64
    assert obs.joint_names == list(obs.joint_names) and len(obs.joint_names) == 9
    assert ((P[:, :, 2] == 0) | (P[:, :, 2] == 1)).all()
    path = tmp_path / "obs.json"
    obs.save(str(path))
    back = pt.read_observations(str(path))
    assert np.array_equal(back.points, P)
    # New points in: a copy with a missing joint.
    Q = P.copy()
    Q[0, 0, 2] = 0.0
    back.points = Q
    assert back.points[0, 0, 2] == 0.0
    with pytest.raises(ValueError, match=r"Observations.points: expected an array of shape \(frames, 9, 3\)"):
        back.points = Q[:, :8]
    with pytest.raises(ValueError, match="confidence"):
        Q[1, 1, 2] = 2.0
        back.points = Q
    made = pt.Observations(P, obs.joint_names, obs.fps, joint_set=obs.joint_set,
                           camera_json=json.dumps(obs.camera))
    assert np.array_equal(made.points, P) and made.camera == obs.camera


@pytest.fixture(scope="module")
def learned(cmu07, tmp_path_factory):
    files = [str(cmu07 / f) for f in TRAIN]
    calls = []
    prior = pt.learn("bgpdm", [pt.load_motion(f) for f in files], progress=lambda i, f, g: calls.append((i, f)), **LEARN)
    return prior, files, calls, tmp_path_factory.mktemp("learned")


def test_learn_saves_loads_and_pickles(learned):
    prior, files, calls, folder = learned
    assert prior.type == "bgpdm" and prior.latent_dim == 3
    assert prior.latent.shape == (sum(prior.sequence_lengths), 3)
    assert prior.training_files == files
    assert len(calls) >= LEARN["iters"] // 2 and calls[-1][1] < calls[0][1], "progress sees the objective fall"
    path = folder / "walk.model"
    prior.save(str(path))
    back = pt.load_prior(str(path))
    assert np.array_equal(back.latent, prior.latent)
    assert back.extra["subsample"] == LEARN["subsample"] and back.extra["model"] == "bgpdm"
    clone = pickle.loads(pickle.dumps(prior))
    assert np.array_equal(clone.latent, prior.latent) and clone.pose_dim == prior.pose_dim


def test_learn_and_track_give_the_cli_numbers(learned, cmu07, run_cli):
    prior, files, _, folder = learned
    held_out = str(cmu07 / "07_11.amc") + HELD_OUT_RANGE
    # The CLI, from the same files and options.
    cli_model = folder / "cli.model"
    learn = run_cli("learn", "--model", "bgpdm", "--latent-dim", LEARN["latent_dim"], "--param", LEARN["param"],
                    "--subsample", LEARN["subsample"], "--iters", LEARN["iters"], "--out", cli_model, *files)
    assert "iteration" not in learn.stderr, "no progress when stderr is not a terminal:\n" + learn.stderr
    # Same learning, same latent space: to rounding, not bit for bit (Eigen's vectorised sums
    # group their terms by the address alignment of each heap block, which differs between runs
    # in one Python process; 60 iterations carry such differences to ~1e-7).
    assert np.max(np.abs(pt.load_prior(str(cli_model)).latent - prior.latent)) < 1e-5
    obs_path, truth_path = folder / "obs.json", folder / "truth.bvh"
    run_cli("synth", "--mocap", held_out, "--joints", SYNTH["joints"], "--noise-px", SYNTH["noise_px"],
            "--no-global-motion", "--subsample", SYNTH["subsample"], "--seed", SYNTH["seed"],
            "--out", obs_path, "--truth-out", truth_path)
    tracked_path = folder / "tracked.bvh"
    report_path = folder / "report.json"
    run_cli("track", "--prior", cli_model, "--obs", obs_path, "--sigma-e", SIGMA_E, "--out", tracked_path,
            "--report", report_path, "--quiet")
    cli_report = json.loads(report_path.read_text())
    cli_eval = json.loads(run_cli("eval", "--truth", truth_path, "--result", tracked_path, "--json").stdout)

    obs, truth = pt.synth(pt.load_motion(held_out), with_truth=True, **SYNTH)
    assert np.max(np.abs(obs.points - pt.read_observations(str(obs_path)).points)) < 1e-9, "same synthetic points"
    frames = []
    res = pt.track(prior, obs, sigma_e=SIGMA_E, progress=lambda f, n: frames.append(f))
    assert res.motion.frames == obs.frames and len(frames) > 0
    assert res.report["failed_frames"] == cli_report["failed_frames"]
    assert res.latent.shape == (obs.frames, prior.latent_dim)
    ours = pt.evaluate(truth, res.motion)
    print(f"CLI {cli_eval['mpjpe_mm']:.3f} mm, Python {ours['mpjpe_mm']:.3f} mm")
    assert abs(ours["mpjpe_mm"] - cli_eval["mpjpe_mm"]) <= 0.1, (ours["mpjpe_mm"], cli_eval["mpjpe_mm"])
    assert ours["mpjpe_mm"] < 150, "the prior tracks the walk (the no-prior tracker is ~350 mm off)"
    assert abs(ours["procrustes_mm"] - cli_eval["procrustes_mm"]) <= 0.1, (ours["procrustes_mm"], cli_eval["procrustes_mm"])
    assert ours["depth_mm"] is None, "no camera given: no split along the lines of sight"
    seen = pt.evaluate(truth, res.motion, obs)
    assert seen["depth_mm"] > 0 and seen["image_plane_mm"] > 0, seen
    # Saving the tracked motion gives the CLI's file back to its text precision.
    mine = folder / "mine.bvh"
    pt.save_motion(str(mine), res.motion)
    assert np.nanmax(np.abs(pt.load_motion(str(mine)).joint_positions() - pt.load_motion(str(tracked_path)).joint_positions())) < 0.5


def test_pca_motion_learn_and_track_give_the_cli_numbers(cmu07, run_cli, tmp_path):
    """pt.learn("pca-motion") is `learn --model pca-motion`: the same eigen-motions, and tracking
    with it gives the CLI's error to 0.1 mm."""
    files = [str(cmu07 / f) for f in TRAIN]
    prior = pt.learn("pca-motion", files)
    assert prior.type == "pca-motion" and prior.extra["param"] == "euler" and prior.extra["kind"] == "cyclic"
    assert prior.latent.shape[1] == prior.latent_dim >= 1 and prior.latent.shape[0] >= 2, "one row per gait cycle"
    assert prior.training_files == files
    cli_model = tmp_path / "cli_pca.model"
    run_cli("learn", "--model", "pca-motion", "--out", cli_model, *files)
    cli_prior = pt.load_prior(str(cli_model))
    assert cli_prior.type == "pca-motion" and cli_prior.latent.shape == prior.latent.shape
    # The coefficients of one training set: same up to the sign of each eigen-motion.
    assert np.max(np.abs(np.abs(cli_prior.latent) - np.abs(prior.latent))) < 1e-6
    mine = tmp_path / "py_pca.model"
    prior.save(str(mine))
    assert pt.load_prior(str(mine)).latent.shape == prior.latent.shape
    clone = pickle.loads(pickle.dumps(prior))
    assert np.array_equal(clone.latent, prior.latent)

    held_out = str(cmu07 / "07_11.amc") + HELD_OUT_RANGE
    obs_path, truth_path = tmp_path / "obs.json", tmp_path / "truth.bvh"
    run_cli("synth", "--mocap", held_out, "--joints", SYNTH["joints"], "--noise-px", SYNTH["noise_px"],
            "--no-global-motion", "--subsample", SYNTH["subsample"], "--seed", SYNTH["seed"],
            "--out", obs_path, "--truth-out", truth_path)
    tracked_path = tmp_path / "tracked.bvh"
    run_cli("track", "--prior", cli_model, "--obs", obs_path, "--sigma-e", SIGMA_E, "--out", tracked_path, "--no-view")
    cli_eval = json.loads(run_cli("eval", "--truth", truth_path, "--result", tracked_path, "--json").stdout)
    obs, truth = pt.synth(pt.load_motion(held_out), with_truth=True, **SYNTH)
    res = pt.track(prior, obs, sigma_e=SIGMA_E)
    assert res.motion.frames == obs.frames and res.latent.shape == (obs.frames, prior.latent_dim)
    assert "sigma_e" in res.report
    # The model carries the training root's statistics: the up and turn terms run by default.
    assert res.report["root_up_term"] and res.report["root_turn_term"], res.report
    off = pt.track(prior, obs, sigma_e=SIGMA_E, root_up_weight=0, root_turn_weight=0)
    assert not off.report["root_up_term"] and not off.report["root_turn_term"], off.report
    ours = pt.evaluate(truth, res.motion)
    print(f"pca-motion: CLI {cli_eval['mpjpe_mm']:.3f} mm, Python {ours['mpjpe_mm']:.3f} mm")
    assert abs(ours["mpjpe_mm"] - cli_eval["mpjpe_mm"]) <= 0.1, (ours["mpjpe_mm"], cli_eval["mpjpe_mm"])
    with pytest.raises(TypeError, match="unknown option 'alternations' for a pca-motion prior"):
        pt.track(prior, obs, alternations=2)
    with pytest.raises(ValueError, match="samples"):
        pt.learn("pca-motion", files, samples=1)
    # At least min_dims eigen-motions (5) by default; min_dims=0 is the variance target alone.
    lean = pt.learn("pca-motion", files, min_dims=0)
    assert lean.latent_dim <= prior.latent_dim, (lean.latent_dim, prior.latent_dim)
    with pytest.raises(ValueError, match="min_dims"):
        pt.learn("pca-motion", files, min_dims=-1)

    # The image cues reach the pca-motion tracker: `track --cues joints,silhouette,flow` of a
    # rendered walk gives the CLI's numbers.
    walk = tmp_path / "walk"
    run_cli("render", "--mocap", str(cmu07 / "07_11.amc") + ":0:60", "--subsample", 4, "--auto-camera",
            "--joints", "thesis9", "--noise-px", 1, "--seed", 1, "--out", walk)
    cues_bvh, cues_report = tmp_path / "cues.bvh", tmp_path / "cues.json"
    run_cli("track", "--prior", cli_model, "--obs", walk / "cam.obs.json", "--cues", "joints,silhouette,flow",
            "--silhouettes", walk / "cam_silhouette", "--video", walk / "cam.mp4", "--sigma-e", SIGMA_E,
            "--silhouette-sampling", "uniform", "--out", cues_bvh, "--report", cues_report, "--no-view")
    cli_terms = json.loads(cues_report.read_text())["cost_terms_per_frame"]
    assert cli_terms["silhouette"] > 0 and cli_terms["flow"] > 0, cli_terms
    cued = pt.track(cli_prior, str(walk / "cam.obs.json"), silhouettes=str(walk / "cam_silhouette"),
                    video=str(walk / "cam.mp4"), sigma_e=SIGMA_E, silhouette_sampling="uniform")
    assert cued.report["cost_terms_per_frame"]["silhouette"] > 0 and max(cued.report["flow_points"]) > 0
    # sigma_s estimated by default (the first pass at 20 mm), as the CLI reports it.
    cli_report = json.loads(cues_report.read_text())
    assert cued.report["silhouette_sigma_automatic"] and cued.report["silhouette_sigma_first_pass_mm"] == 20.0
    assert abs(cued.report["silhouette_sigma_mm"] - cli_report["silhouette_sigma_mm"]) < 1e-6, (
        cued.report["silhouette_sigma_mm"], cli_report["silhouette_sigma_mm"])
    diff = np.nanmax(np.abs(cued.motion.joint_positions() - pt.load_motion(str(cues_bvh)).joint_positions()))
    assert diff < 0.5, f"the CLI's motion to its text precision, {diff} mm"
    with pytest.raises(ValueError, match="silhouette_sampling"):
        pt.track(cli_prior, obs, silhouette_sampling="gaussian")
    with pytest.raises(ValueError, match="silhouette_sigma_mm"):
        pt.track(cli_prior, obs, silhouette_sigma_mm=-1.0)


def test_pose_pieces_option_reaches_the_tracker(learned, cmu07):
    """pose_pieces=False solves with the pose as one block: the same problem on the Gaussian pose
    prior (the robust one exists on the pieces only), so the tracks agree to well under a
    millimetre (the default's per-joint blocks are the faster path)."""
    prior = learned[0]
    obs, truth = pt.synth(pt.load_motion(str(cmu07 / "07_11.amc") + HELD_OUT_RANGE), with_truth=True, **SYNTH)
    pieces = pt.track(prior, obs, sigma_e=SIGMA_E, robust_prior_scale=0)
    whole = pt.track(prior, obs, sigma_e=SIGMA_E, pose_pieces=False, robust_prior_scale=0)
    a, b = pt.evaluate(truth, pieces.motion)["mpjpe_mm"], pt.evaluate(truth, whole.motion)["mpjpe_mm"]
    assert abs(a - b) < 0.5, (a, b)


def test_solver_schedule_options_reach_the_tracker(learned, cmu07):
    """alternations=1 (Algorithm 1's latents-only / full alternation) solves the same problems
    more slowly: the errors agree within 1 mm and the default takes fewer solver iterations per
    frame."""
    prior = learned[0]
    obs, truth = pt.synth(pt.load_motion(str(cmu07 / "07_11.amc") + HELD_OUT_RANGE), with_truth=True, **SYNTH)
    fast = pt.track(prior, obs, estimate_proportions=False)
    thesis = pt.track(prior, obs, estimate_proportions=False, alternations=1)
    a, b = pt.evaluate(truth, fast.motion)["mpjpe_mm"], pt.evaluate(truth, thesis.motion)["mpjpe_mm"]
    assert abs(a - b) < 1.0, (a, b)
    assert fast.report["iterations_per_frame"] < thesis.report["iterations_per_frame"], (fast.report, thesis.report)


def test_root_terms_reach_the_tracker(learned, cmu07):
    """A prior learned in Python carries the root statistics (velocity, up, turn); with one view
    the up and turn terms are on by default, the velocity term off, and each option turns its
    term on or off (the report says which ran)."""
    prior = learned[0]
    for key in ("root_velocity", "root_up", "root_turn", "root_up_given_pose"):
        assert key in prior.extra, sorted(prior.extra)
    obs = pt.synth(pt.load_motion(str(cmu07 / "07_11.amc") + HELD_OUT_RANGE), **SYNTH)
    default = pt.track(prior, obs, estimate_proportions=False)
    assert default.report["root_up_term"] and default.report["root_turn_term"], default.report
    assert not default.report["root_velocity_term"], default.report
    switched = pt.track(prior, obs, estimate_proportions=False, root_up_weight=0, root_turn_weight=0, root_velocity_weight=1)
    assert not switched.report["root_up_term"] and not switched.report["root_turn_term"], switched.report
    assert switched.report["root_velocity_term"], "07's walks have a direction of travel"
    one_mean = pt.track(prior, obs, estimate_proportions=False, root_up_given_pose=False)
    assert not np.array_equal(one_mean.motion.dofs, default.motion.dofs), \
        "the up term's mean from the pose regression changes the track"


def test_refine_focal_reaches_the_tracker(learned, cmu07):
    """refine_focal=True runs the focal batch (three passes) and reports each view's focal scale;
    the default does not."""
    prior = learned[0]
    obs = pt.synth(pt.load_motion(str(cmu07 / "07_11.amc") + HELD_OUT_RANGE), **SYNTH)
    refined = pt.track(prior, obs, refine_focal=True, focal_sigma_log=0.2)
    assert refined.report["focal_refined"] is True, refined.report
    assert len(refined.report["focal_scale_per_view"]) == 1, refined.report
    assert 0.5 < refined.report["focal_scale_per_view"][0] < 2.0, refined.report
    assert refined.report["passes"] == 3, refined.report
    plain = pt.track(prior, obs)
    assert plain.report["focal_refined"] is False and plain.report["focal_scale_per_view"] == [], plain.report


def test_track_options_are_checked(learned, fixtures):
    prior = learned[0]
    obs = pt.synth(pt.load_motion(str(fixtures / "bvh" / "cmu_motionbuilder_style.bvh")), joints="thesis9")
    with pytest.raises(TypeError, match="unknown option 'sigma'"):
        pt.track(prior, obs, sigma=1.0)
    with pytest.raises(ValueError, match="window"):
        pt.track(prior, obs, window=0)


def test_ctrl_c_interrupts_learning_and_tracking(cmu07, tmp_path):
    """SIGINT during learn() / track() (GIL released) raises KeyboardInterrupt at the next
    iteration / frame instead of running to the end."""
    import os
    import signal
    import subprocess
    import sys
    import time

    walk = str(cmu07 / "07_01.amc")
    script = tmp_path / "long.py"
    script.write_text(f"""
import sys, priortrack as pt
def started(*args):
    if not started.done:
        print("started", flush=True)
        started.done = True
started.done = False
which = sys.argv[1]
try:
    if which == "learn":
        pt.learn("bgpdm", [{walk!r}], subsample=2, iters=1000000, progress=started)
    else:
        prior = pt.learn("bgpdm", [{walk!r}], subsample=8, iters=5)
        m = pt.load_motion({walk!r})
        obs = pt.synth(m, joints="thesis9")   # 316 frames at 120 Hz
        pt.track(prior, obs, sigma_e=1.0, frame_step=1, init_candidates=10, progress=started)
    print("finished", flush=True)
except KeyboardInterrupt:
    print("interrupted", flush=True)
""")
    for which in ("learn", "track"):
        p = subprocess.Popen([sys.executable, str(script), which], stdout=subprocess.PIPE, text=True, env=os.environ)
        assert p.stdout.readline().strip() == "started", which
        time.sleep(0.3)
        t0 = time.monotonic()
        p.send_signal(signal.SIGINT)
        out, _ = p.communicate(timeout=60)
        assert out.strip() == "interrupted", f"{which}: {out!r}"
        assert time.monotonic() - t0 < 20, f"{which}: took {time.monotonic() - t0:.1f} s to stop"


def test_several_calibrated_views_give_the_cli_numbers(cmu07, run_cli, tmp_path):
    """pt.track(prior, [obs1, obs2]) is `track --obs A --obs B`: two real calibrated views."""
    import os
    data = str(cmu07.parent.parent)  # PRIORTRACK_DATA (the fixture finds it)
    capture = os.path.join(data, "real", "pose2sim-balance")
    skeleton = os.path.join(data, "cmu", "49", "49_18.amc")
    files = []
    for cam in ("01", "03"):
        out = tmp_path / f"cam{cam}.json"
        run_cli("import-openpose", os.path.join(capture, "pose", f"cam{cam}"), "--model", "body25b", "--camera",
                os.path.join(capture, "calibration", "Calib_qualisys.toml"), "--camera-name", f"cam_{cam}", "--fps", "60",
                "--out", out)
        files.append(out)
    bvh = tmp_path / "both.bvh"
    run_cli("track", "--prior", "none", "--skeleton", skeleton, "--obs", files[0], "--obs", files[1], "--out", bvh,
            "--report", tmp_path / "report.json", "--no-view", "--quiet")
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["views"] == 2 and report["keypoint_offsets_mm"], "two views: keypoint offsets estimated"
    prior = pt.none_prior(pt.load_motion(skeleton))
    assert prior.type == "none" and prior.latent.shape[0] == 0 and prior.pose_dim > 0
    res = pt.track(prior, [pt.read_observations(str(f)) for f in files])
    assert res.report["views"] == 2
    cli = pt.load_motion(str(bvh)).joint_positions()
    ours = res.motion.joint_positions()
    assert np.nanmax(np.abs(cli - ours)) < 0.5, "the same motion as the CLI's (to the BVH's text precision)"


def test_stereo_cue_gives_the_cli_numbers(learned, cmu07, run_cli, tmp_path):
    """pt.track(prior, obs, stereo=...) is `track --cues joints,stereo --stereo CLOUDS`, on clouds
    that `priortrack stereo` made from a rendered rectified pair; StereoClouds round-trips NumPy."""
    prior, _, _, folder = learned
    model = folder / "stereo.model"
    prior.save(str(model))
    walk = tmp_path / "walk"
    run_cli("render", "--mocap", str(cmu07 / "07_11.amc") + ":0:60", "--subsample", 4, "--auto-camera",
            "--stereo-baseline", 500, "--joints", "thesis9", "--noise-px", 1, "--seed", 1, "--out", walk)
    clouds_path = tmp_path / "clouds.ply"
    run_cli("stereo", "--video", walk / "left.mp4", "--video", walk / "right.mp4", "--obs", walk / "left.obs.json",
            "--obs", walk / "right.obs.json", "--out", clouds_path)
    clouds = pt.read_stereo_clouds(str(clouds_path))
    obs = pt.read_observations(str(walk / "left.obs.json"))
    mine = pt.stereo_clouds(str(walk / "left.mp4"), str(walk / "right.mp4"), obs,
                            pt.read_observations(str(walk / "right.obs.json")))
    assert mine.frames == clouds.frames
    assert np.max(np.abs(mine.points(5) - clouds.points(5))) < 0.01, "the CLI's clouds (to the PLY's 0.01 mm)"
    assert clouds.frames == obs.frames == 15
    assert clouds.points(0).shape[1] == 3 and clouds.points(0).shape[0] > 50, "SGBM finds the body"
    bvh, report = tmp_path / "cli.bvh", tmp_path / "report.json"
    run_cli("track", "--prior", model, "--obs", walk / "left.obs.json", "--cues", "joints,stereo", "--stereo", clouds_path,
            "--sigma-e", SIGMA_E, "--out", bvh, "--report", report, "--no-view", "--quiet")
    cli_report = json.loads(report.read_text())
    assert cli_report["cost_terms_per_frame"]["stereo"] > 0, "the stereo term took part"
    res = pt.track(pt.load_prior(str(model)), obs, stereo=clouds, sigma_e=SIGMA_E)
    assert res.report["cost_terms_per_frame"]["stereo"] > 0
    assert max(res.report["per_frame"]["stereo_points"]) > 0
    diff = np.nanmax(np.abs(res.motion.joint_positions() - pt.load_motion(str(bvh)).joint_positions()))
    assert diff < 0.5, f"the CLI's motion to its text precision, {diff} mm"
    again = pt.StereoClouds([clouds.points(f) for f in range(clouds.frames)])
    assert again.frames == clouds.frames and np.array_equal(again.points(3), clouds.points(3))
    with pytest.raises(ValueError, match=r"\(points, 3\)"):
        pt.StereoClouds([np.zeros((4, 2))])
    with pytest.raises(ValueError, match="non-finite"):
        pt.StereoClouds([np.full((1, 3), np.nan)])
    with pytest.raises(pt.ParseError, match="bad.ply"):
        (tmp_path / "bad.ply").write_text("ply\nformat binary_little_endian 1.0\nend_header\n")
        pt.read_stereo_clouds(str(tmp_path / "bad.ply"))
    with pytest.raises(ValueError, match="frames"):
        pt.track(prior, obs, stereo=pt.StereoClouds([clouds.points(0)]))


def test_flow_cue_gives_the_cli_numbers(learned, cmu07, run_cli, tmp_path):
    """pt.track(prior, obs, video=...) is `track --cues joints,flow --video V.mp4` on a rendered
    walk; VideoFrames gives the grey frames as NumPy; a video of the wrong size is refused."""
    prior, _, _, folder = learned
    model = folder / "flow.model"
    prior.save(str(model))
    walk = tmp_path / "walk"
    run_cli("render", "--mocap", str(cmu07 / "07_11.amc") + ":0:60", "--subsample", 4, "--auto-camera",
            "--joints", "thesis9", "--noise-px", 1, "--seed", 1, "--out", walk)
    obs = pt.read_observations(str(walk / "cam.obs.json"))
    frames = pt.read_video_frames(str(walk / "cam.mp4"))
    assert frames.frames == obs.frames == 15
    assert frames.frame(0).shape == (480, 640) and frames.frame(0).dtype == np.uint8
    bvh, report = tmp_path / "cli.bvh", tmp_path / "report.json"
    run_cli("track", "--prior", model, "--obs", walk / "cam.obs.json", "--cues", "joints,flow", "--video",
            walk / "cam.mp4", "--sigma-e", SIGMA_E, "--out", bvh, "--report", report, "--no-view", "--quiet")
    cli_report = json.loads(report.read_text())
    assert cli_report["cost_terms_per_frame"]["flow"] > 0, "the flow term took part"
    res = pt.track(pt.load_prior(str(model)), obs, video=str(walk / "cam.mp4"), sigma_e=SIGMA_E)
    assert res.report["cost_terms_per_frame"]["flow"] > 0
    assert max(res.report["per_frame"]["flow_points"]) > 0
    diff = np.nanmax(np.abs(res.motion.joint_positions() - pt.load_motion(str(bvh)).joint_positions()))
    assert diff < 0.5, f"the CLI's motion to its text precision, {diff} mm"
    small = tmp_path / "small"
    run_cli("render", "--mocap", str(cmu07 / "07_11.amc") + ":0:60", "--subsample", 4, "--auto-camera",
            "--width", 80, "--height", 60, "--out", small)
    with pytest.raises(ValueError, match="cam.mp4"):
        pt.track(prior, obs, video=str(small / "cam.mp4"))


def test_learn_closes_complete_cycles_like_the_cli(cmu07, run_cli, tmp_path):
    """close_cycles (``learn --close-cycles``): "auto" loops the dynamics of each complete gait
    cycle (cycles_only keeps whole cycles) back to its start, "never" leaves them open."""
    files = [str(cmu07 / f) for f in TRAIN[:2]]
    kw = dict(latent_dim=3, param="expmap", subsample=8, iters=5, cycles_only=True)
    closed = {}
    for mode in ("auto", "never"):
        prior = pt.learn("bgpdm", files, close_cycles=mode, **kw)
        assert prior.extra["close_cycles"] == mode
        path = tmp_path / f"{mode}.model"
        prior.save(str(path))
        info = json.loads(run_cli("info", str(path), "--json").stdout)
        closed[mode] = sum(info["closed_sequences"])
        assert len(info["closed_sequences"]) == len(prior.sequence_lengths)
    assert closed["never"] == 0
    assert closed["auto"] >= 1, f"complete cycles of {files} are closed: {closed}"
    with pytest.raises(ValueError, match="close_cycles"):
        pt.learn("bgpdm", files, close_cycles="sometimes", **kw)
