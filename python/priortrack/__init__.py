"""priortrack: learned priors of human pose and motion, and 3D tracking from 2D joints.

Python front end of the priortrack C++ library (R. Urtasun, *Motion Models for Robust 3D Human
Body Tracking*, EPFL 2006): Scaled GPLVM (ch. 5), GPDM and Balanced GPDM (ch. 6) priors learned
from motion capture, and sliding-window MAP tracking from 2D joint observations (ch. 5.2, 6.2).

Units are the library's: millimetres, radians, pixels. Arrays are float64 NumPy arrays; inputs
are converted (copied when not C-contiguous float64) and their shapes checked (ValueError).
Library errors keep their message, which names the file, the line and what was expected:
``priortrack.ParseError`` / ``priortrack.IoError`` (both ``priortrack.Error``, a RuntimeError);
invalid arguments raise ValueError. Learning and tracking release the GIL and stop with
KeyboardInterrupt on Ctrl-C.

    import priortrack as pt
    m = pt.load_motion("07_11.amc")
    prior = pt.learn("bgpdm", [pt.load_motion(f) for f in files], latent_dim=3, subsample=4)
    obs = pt.synth(m, joints="thesis9", noise_px=1.0, seed=1)
    res = pt.track(prior, obs, sigma_e=1.0)
    pt.evaluate(m, res.motion)["mpjpe_mm"]
"""
from __future__ import annotations

import os as _os
from typing import Callable, Iterable, Optional, Sequence, Union

from ._priortrack import (  # noqa: F401  (re-exported)
    Error,
    IoError,
    Motion,
    Observations,
    ParseError,
    Prior,
    Silhouettes,
    StereoClouds,
    TrackResult,
    VideoFrames,
    evaluate,
    load_motion,
    load_prior,
    none_prior,
    read_observations,
    read_silhouettes,
    read_stereo_clouds,
    read_video_frames,
    save_motion,
    stereo_clouds,
    synth,
    viewer_available,
)
from . import _priortrack

__version__ = "0.1.0"
__all__ = [
    "Error", "IoError", "ParseError", "Motion", "Observations", "Prior", "TrackResult",
    "load_motion", "save_motion", "read_observations", "synth", "learn", "load_prior", "none_prior", "track",
    "evaluate", "write_viewer", "viewer_available", "Silhouettes", "StereoClouds", "read_silhouettes",
    "read_stereo_clouds", "stereo_clouds", "VideoFrames", "read_video_frames",
]

MotionLike = Union[Motion, str, "_os.PathLike[str]"]


def _as_motion(m: MotionLike) -> Motion:
    return m if isinstance(m, Motion) else load_motion(_os.fspath(m))


def learn(model: str, motions: Iterable[MotionLike], latent_dim: int = 3, param: Optional[str] = None,
          subsample: int = 1, iters: int = 1000, init: str = "pca", optimizer: str = "scg",
          active_set: int = 0, replicate_first: bool = False, cycles_only: bool = False,
          names: Optional[Sequence[str]] = None,
          progress: Optional[Callable[[int, float, float], None]] = None,
          samples: int = 33, variance: float = 0.9, dims: int = 0, min_dims: int = 5,
          close_cycles: str = "auto", pose_dims: int = 0) -> Prior:
    """Learns a prior as ``priortrack learn`` does from motion files.

    model: "sgplvm" (ch. 5.1), "gpdm" or "bgpdm" (Balanced GPDM, eq. 6.13), or "pca-motion"
    (the PCA motion model of ch. 4.1: every gait cycle, or each whole motion when none has a
    cycle, resampled to ``samples`` poses; ``dims`` eigen-motions, 0 = the fewest that keep
    ``variance`` of the database, eq. 4.5, and at least ``min_dims`` (5, the thesis's walking
    models; 0: the variance alone) when the cycles give that many; param defaults to "euler", the thesis's joint
    angles, and latent_dim, subsample, iters, init, optimizer, active_set, replicate_first,
    cycles_only do not apply). For the GP models param defaults to "expmap".
    motions: Motion objects (or paths, loaded with load_motion), one training sequence each
    (with cycles_only: each run of complete gait cycles). Every motion's root is canonicalised,
    motions on another skeleton with the same joint names are transferred onto the first one's,
    and all must have the same frame rate. subsample k keeps every k-th frame; the pose
    vector (param: expmap, quat, euler, cossin, position) drops the entries that never vary.
    iters: optimiser iterations (optimizer "scg", the default, or "lbfgs"); init: latent
    initialisation (pca, isomap, lle, laplacian, circle); active_set: sgplvm active-set size
    (0 = every pose); replicate_first: gpdm/bgpdm, append each sequence's first pose (cyclic
    motions, ch. 6.1.3); close_cycles: gpdm/bgpdm, "auto" (default) loops the dynamics of a
    sequence that is one complete cycle back to its start, "always" every sequence, "never"
    none (``priortrack learn --close-cycles``). pose_dims > 0: a lower-dimensional pose vector (thesis sec.
    7.2.2, its 20D models): the pose_dims rotation entries of largest training variance, the others held at
    their training mean (``priortrack learn --pose-dims``; 0, the default: every varying entry). names: the training file names stored in the model (default: each
    motion's source). progress(iteration, objective, gradient_norm) is called after every
    iteration. The GIL is released; Ctrl-C raises KeyboardInterrupt.
    """
    ms = [_as_motion(m) for m in motions]
    given = list(names) if names is not None else [m.source for m in ms]
    if param is None:
        param = "euler" if model == "pca-motion" else "expmap"
    return _priortrack._learn(model, ms, given, latent_dim, param, subsample, iters, init, optimizer,
                              active_set, replicate_first, cycles_only, samples, variance, dims, min_dims,
                              progress, close_cycles, pose_dims)


def track(prior: Prior, observations: Union[Observations, str, "_os.PathLike[str]"],
          progress: Optional[Callable[[int, int], None]] = None, silhouettes=None, stereo=None, video=None,
          **options) -> TrackResult:
    """Tracks 3D motion from 2D joint observations with a learned prior (thesis ch. 5.2, 6.2;
    a pca-motion prior: ch. 4.2, as ``priortrack track`` with such a model).

    observations: an Observations object or the path of an observation JSON file; a list of
    them tracks several calibrated cameras together (one world frame, same frames and rate).
    silhouettes: image cue O^fg/bg (ch. 4.3.2): one Silhouettes (or mask folder path) per view.
    stereo: image cue O^stereo (ch. 4.4.1): a StereoClouds (or clouds PLY path), or a list of
    them (several rigs), one cloud per frame in the cameras' world frame (mm).
    video: image cue O^corr (ch. 4.3.3, optical flow): one VideoFrames (or video / image-folder
    path) per view, frame f = observation frame f, of the camera's size.
    options: TrackerOptions fields (track/tracker.h; for pca-motion the PcaTrackerOptions fields
    sigma_e, window, mode, robust, robust_scale_px, sigma_z, sigma_o, max_iterations,
    initial_motion, root_up_weight, root_up_given_pose, root_turn_weight, stereo_*, silhouette_*,
    flow_*; one view): sigma_e (px, default automatic; with several views estimated
    per view, report["sigma_e_per_view"]), sigma_e_per_view (px, a list: one fixed noise per
    view, replacing sigma_e), window (tau + 1,
    default 3), mode ("full" / "mean-pose"), robust ("none" / "huber" / "cauchy"),
    robust_scale_px, dynamics_lambda, dynamics_step_ratio, sigma_z, sigma_o, sigma_y,
    alternations (default 0: one solve of the window's whole state; k: Algorithm 1's
    latents-only / full alternation k times), pose_pieces (True: the pose as one solver block per joint; False: one
    block, the earlier solver), max_solver_iterations, function_tolerance, joint_limits, joint_limit_sigma (radians
    past a `none` joint limit that cost one unit, default 0.02; 0: hard bounds), frame_step,
    init_candidates, initial_motion (a Motion), estimate_proportions, estimate_style,
    refine_focal (each camera's focal length refined with the proportions,
    report["focal_scale_per_view"]), focal_sigma_log, robust_prior_scale (Cauchy scale of each
    joint's pose-prior residuals; 0: Gaussian; default -1: 3 with GPDM / B-GPDM priors, 0 with SGPLVM), root_velocity_weight
    (the root-velocity term of priors learned from a walk or a run; default 0: off), root_up_weight (the
    upright term of priors learned from motions; default -1: 1 with one view, 0 with several),
    root_turn_weight (their angular-velocity term; the same default), proportion_sigma_scale, proportion_sigma_segment, proportion_frames, keypoint_offsets
    ("auto" / "on" / "off"), keypoint_offset_sigma_mm, silhouette_weight, silhouette_sigma_mm (0, the default:
    estimated from the first pass, report["silhouette_sigma_mm"]),
    silhouette_samples, silhouette_background_samples, silhouette_sampling ("thickness" / "uniform"),
    stereo_weight, stereo_sigma,
    stereo_points, stereo_gate_mm, stereo_sharpness, flow_weight, flow_sigma_px, flow_points, flow_window_px (0, the
    default: a body part's radius at the body's depth, 5 to 21 px),
    flow_levels, flow_max_forward_backward_px. progress(frame, frames) is called after every
    tracked frame. Returns a TrackResult: .motion (Motion), .latent (ndarray frames x d) and
    .report (dict, as REPORT.json). The GIL is released; Ctrl-C raises KeyboardInterrupt.
    """
    obs_list = list(observations) if isinstance(observations, (list, tuple)) else [observations]
    views = [o if isinstance(o, Observations) else read_observations(_os.fspath(o)) for o in obs_list]
    sil = [] if silhouettes is None else [
        s if isinstance(s, Silhouettes) else read_silhouettes(_os.fspath(s))
        for s in (silhouettes if isinstance(silhouettes, (list, tuple)) else [silhouettes])]
    clouds = [] if stereo is None else [
        c if isinstance(c, StereoClouds) else read_stereo_clouds(_os.fspath(c))
        for c in (stereo if isinstance(stereo, (list, tuple)) else [stereo])]
    frames = [] if video is None else [
        v if isinstance(v, VideoFrames) else read_video_frames(_os.fspath(v), views[min(i, len(views) - 1)].frames)
        for i, v in enumerate(video if isinstance(video, (list, tuple)) else [video])]
    return _priortrack._track(prior, views, sil, clouds, frames, progress, **options)


def write_viewer(path, motions: Sequence[Motion], labels: Sequence[str] = (), observations=None,
                 prior: Optional[Prior] = None, latent=None, video: str = "", truth: int = -1) -> None:
    """Writes the self-contained 3D viewer page (as ``priortrack view``): the motions' skeletons,
    a timeline, the observations in the camera view, the prior's latent space (and the tracked
    ``latent`` path), and the per-frame error against ``motions[truth]``."""
    _priortrack.write_viewer(_os.fspath(path), list(motions), list(labels), observations, prior, latent,
                             _os.fspath(video) if video else "", truth)
