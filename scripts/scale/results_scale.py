#!/usr/bin/python3
"""Scale and speed results (issue 14) -> docs/results/scale.md (+ docs/results/scale_*.csv).

  /usr/bin/python3 scripts/scale/results_scale.py --build build [--quick]

1. Dense speed: bench_gp's objective (1 and 2 threads), the legacy objective of the same binary
   (the fixed baseline), the dense LLT+solve+GEMM baseline, and 1000 SCG iterations on
   walk0701_Y.txt with 1 and 2 threads, against J. Wang's Octave code (42 ms per iteration,
   issue 14). Run once with the run-time choice of kernels and once forced to the baseline build
   (PRIORTRACK_GP_ISA=baseline: the portable SSE2 code).
2. Scaling curve: learning time per iteration and peak memory (max RSS of the process) against N
   for the full and the sparse B-GPDM on the iClone motions (N set by --subsample).
3. Large N: a sparse B-GPDM from every iClone motion at 60 Hz except three held-out files, and a
   full B-GPDM from a ~1000-pose subset of the same files (every 6th frame), the same iteration
   count; held-out reconstruction error by eval-prior; tracking speed of the sparse prior.
4. track-many on 8 sequences with 1 and 2 threads; the Slurm recipe.
5. Tracking speed: bench_tracking on one core (taskset): the default solver against the earlier
   solver and the one-block baseline in the same process, for the 07 B-GPDM and a large sparse
   iClone prior, and the user's defaults (--tracking-only reruns this section alone).
"""
import argparse
import csv
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from results_common import machine  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.environ.get("PRIORTRACK_DATA", os.path.join(os.path.dirname(ROOT), "shared", "data"))
ICLONE = os.path.join(DATA, "cmu-bvh-iclone")
HELD_OUT = ["02/002_03.bvh", "05/005_11.bvh", "07/007_11.bvh"]
WANG_MS_PER_ITERATION = 42.0


def run(cmd, **kw):
    print("+", " ".join(cmd), file=sys.stderr, flush=True)
    return subprocess.run(cmd, check=True, capture_output=True, text=True, **kw)


CPU_SECONDS = {}


def timed(cmd, work):
    """Runs cmd under /usr/bin/time; returns (wall seconds, max RSS MiB); CPU seconds (user +
    system) of the last call in CPU_SECONDS["last"]."""
    tfile = os.path.join(work, "time.txt")
    t0 = time.time()
    run(["/usr/bin/time", "-f", "%M %U %S", "-o", tfile] + cmd)
    wall = time.time() - t0
    rss_kb, user, system = open(tfile).read().split()[-3:]
    CPU_SECONDS["last"] = float(user) + float(system)
    return wall, int(rss_kb) / 1024.0


def bench(build, filt, isa=None):
    env = dict(os.environ, PRIORTRACK_DATA=DATA)
    if isa:
        env["PRIORTRACK_GP_ISA"] = isa
    out = run([os.path.join(build, "bench", "bench_gp"), f"--benchmark_filter={filt}", "--benchmark_format=json"],
              env=env).stdout
    return {b["name"]: b for b in json.loads(out)["benchmarks"]}


def tracking_speed(build):
    """Section 5: bench_tracking's frames/s, pinned to one core when taskset is there."""
    filt = ("BM_TrackBalancedGpdm/|BM_TrackBalancedGpdmWholeBlock|BM_TrackBalancedGpdmEarlierSolver|"
            "BM_TrackBalancedGpdmDefaults|BM_TrackNone|BM_TrackLargeSparsePrior/|BM_TrackLargeSparsePriorWholeBlock")
    cmd = [os.path.join(build, "bench", "bench_tracking"), f"--benchmark_filter={filt}", "--benchmark_format=json"]
    pinned = shutil.which("taskset") is not None
    if pinned:
        cmd = ["taskset", "-c", "0"] + cmd
    out = run(cmd, env=dict(os.environ, PRIORTRACK_DATA=DATA)).stdout
    b = {x["name"].split("/")[0]: x for x in json.loads(out)["benchmarks"]}
    fps = {k: v["frames/s"] for k, v in b.items()}
    it = {k: v["iterations/frame"] for k, v in b.items()}
    walk = "B-GPDM of 4 subject-07 walks (315 poses, 56-D), 07_11 at 30 Hz"
    large = (f"sparse B-GPDM of every iClone motion but 007_11 ({b['BM_TrackLargeSparsePrior'].get('training_poses', 0):.0f} "
             "poses, 150 inducing points, 202-D), 007_11 at 60 Hz")
    rows = [(walk, "default solver", "BM_TrackBalancedGpdm"),
            (walk, "one pose block (`--whole-pose-block`)", "BM_TrackBalancedGpdmWholeBlock"),
            (walk, "earlier solver: one pose block and Algorithm 1's alternation (`--whole-pose-block --alternations 1`)",
             "BM_TrackBalancedGpdmEarlierSolver"),
            (walk, "the user's defaults: calibration pass, proportion batch, style, final pass", "BM_TrackBalancedGpdmDefaults"),
            ("`none` prior, same input", "default solver", "BM_TrackNone"),
            (large, "default solver", "BM_TrackLargeSparsePrior"),
            (large, "one pose block (first 30 frames)", "BM_TrackLargeSparsePriorWholeBlock")]
    lines = ["## Tracking speed: `bench_tracking`, one core" + (" (taskset -c 0)" if pinned else ""), "",
             f"Run on {time.strftime('%Y-%m-%d %H:%M')} ({machine()}). thesis9 points, 1 px noise. All rows but the "
             "defaults' run one pass of the sliding-window tracker at sigma_e = 1 px on the prior's skeleton and mean "
             "pose (`--sigma-e 1 --fixed-proportions --fixed-style`: the tracker's own work). The default solver: the "
             "pose as one Ceres parameter block per joint with a sparse Cholesky (`track/pose_pieces.h`), one solve of "
             "the whole window state per frame (`alternations = 0`). Every row is run in the same process; the ratio "
             "column divides by the earlier solver's frames/s (walk) or the one-block run's (large prior).", "",
             "| prior, sequence | solver | frames/s | iterations/frame | ratio |", "|---|---|---|---|---|"]
    base = {walk: fps["BM_TrackBalancedGpdmEarlierSolver"], large: fps["BM_TrackLargeSparsePriorWholeBlock"]}
    for label, solver, name in rows:
        # The defaults' row runs more than one pass: no ratio against the one-pass baseline.
        ratio = f"{fps[name] / base[label]:.1f}x" if label in base and name != "BM_TrackBalancedGpdmDefaults" else ""
        lines.append(f"| {label} | {solver} | {fps[name]:.0f} | {it[name]:.2f} | {ratio} |")
    lines += ["",
              "Before this section was rerun (2026-12-22) the one-pass benchmarks ran two passes: style "
              "estimation, a default since issue 9, had added a calibration pass to them, so their earlier figure "
              "(154 frames/s) was two passes. *iterations/frame* is the final pass's.", "",
              f"Targets (issue 14): B-GPDM thesis9 at the prior's rate >= 500 frames/s: "
              f"{fps['BM_TrackBalancedGpdm']:.0f} ({'met' if fps['BM_TrackBalancedGpdm'] >= 500 else 'not met'}; "
              f"{fps['BM_TrackBalancedGpdm'] / fps['BM_TrackBalancedGpdmEarlierSolver']:.1f}x the earlier solver in the "
              f"same run; with the user's defaults {fps['BM_TrackBalancedGpdmDefaults']:.0f}); tracking with the large "
              f"sparse prior >= 100 frames/s: {fps['BM_TrackLargeSparsePrior']:.0f} "
              f"({'met' if fps['BM_TrackLargeSparsePrior'] >= 100 else 'not met'}).", ""]
    return lines


def training_files():
    files = []
    for subject in sorted(os.listdir(ICLONE)):
        for f in sorted(os.listdir(os.path.join(ICLONE, subject))):
            rel = f"{subject}/{f}"
            if f.endswith(".bvh") and rel not in HELD_OUT:
                files.append(os.path.join(ICLONE, rel))
    return files


def learn(cli, files, out, report, work, iters, sparse=0, subsample=1, threads=2):
    cmd = [cli, "learn", "--model", "bgpdm", "--iters", str(iters), "--subsample", str(subsample), "--threads",
           str(threads), "--out", out, "--report", report]
    if sparse:
        cmd += ["--sparse", str(sparse)]
    wall, rss = timed(cmd + files, work)
    return json.load(open(report)), wall, rss


def training_poses(report):
    """N of a learn report: the sparse summary names it ('M inducing points of N'), else N."""
    m = re.search(r"inducing points of (\d+)", report.get("message", ""))
    return int(m.group(1)) if m else report["N"]


def plot_curve(csv_path, png_path):
    """Log-log plot of ms/iteration and peak memory against N (matplotlib, Agg)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = list(csv.DictReader(open(csv_path)))
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for kind, style in (("full", "o-"), ("sparse", "s-")):
        pts = sorted((int(r["N"]), float(r["ms_per_iteration"]), float(r["max_rss_mib"])) for r in rows if r["kind"] == kind)
        if not pts:
            continue
        axes[0].plot([p[0] for p in pts], [p[1] for p in pts], style, label=kind)
        axes[1].plot([p[0] for p in pts], [p[2] for p in pts], style, label=kind)
    for ax, ylabel in zip(axes, ("ms per SCG iteration", "peak memory (MiB)")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("training poses N")
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    axes[0].set_title("B-GPDM learning time")
    axes[1].set_title("memory of the learn process")
    fig.tight_layout()
    fig.savefig(png_path, dpi=100)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--quick", action="store_true", help="fewer iterations and curve points")
    ap.add_argument("--inducing", type=int, default=150)
    ap.add_argument("--iters", type=int, default=200)
    ap.add_argument("--plot-only", action="store_true", help="redraw docs/images/scale_curve.png from the CSV")
    ap.add_argument("--tracking-only", action="store_true",
                    help="rerun section 5 (bench_tracking) only and replace it in docs/results/scale.md")
    args = ap.parse_args()
    if args.tracking_only:
        os.chdir(ROOT)
        path = os.path.join("docs", "results", "scale.md")
        text = open(path).read()
        start = text.index("## Tracking speed")
        nxt = text.find("\n## ", start + 1)
        section = "\n".join(tracking_speed(os.path.abspath(args.build)))
        text = text[:start] + section + ("\n" + text[nxt + 1:] if nxt >= 0 else "\n")
        with open(path + ".tmp", "w") as f:
            f.write(text)
        os.replace(path + ".tmp", path)
        return
    if args.plot_only:
        os.chdir(ROOT)
        plot_curve(os.path.join("docs", "results", "scale_curve.csv"), os.path.join("docs", "images", "scale_curve.png"))
        return
    build = os.path.abspath(args.build)
    cli = os.path.join(build, "priortrack")
    os.chdir(ROOT)
    work = tempfile.mkdtemp(prefix="priortrack_scale_")
    lines = ["# Scale and speed (issue 14)", "",
             f"Written by `/usr/bin/python3 scripts/scale/results_scale.py --build {args.build}` on "
             f"{time.strftime('%Y-%m-%d %H:%M')} ({machine()}; load average at the start "
             f"{os.getloadavg()[0]:.1f}: the machine is shared, so wall-clock figures vary; ratios are "
             "measured in one run).", ""]

    # 1. Dense speed ---------------------------------------------------------------------------
    filt = "BM_GpdmObjective/130/|BM_GpdmObjectiveLegacy/130|BM_DenseBaseline/130|BM_LearnWalkThreads"
    rows = []
    for label, isa in (("run-time choice", None), ("baseline build (SSE2)", "baseline")):
        b = bench(build, filt, isa)
        obj1, obj2 = b["BM_GpdmObjective/130/1/real_time"], b["BM_GpdmObjective/130/2/real_time"]
        legacy, dense = b["BM_GpdmObjectiveLegacy/130/real_time"], b["BM_DenseBaseline/130"]
        l1, l2 = b["BM_LearnWalkThreads/1/iterations:1/real_time"], b["BM_LearnWalkThreads/2/iterations:1/real_time"]
        rows.append((label, obj1.get("label", ""), obj1, obj2, legacy, dense, l1, l2))
    lines += ["## Dense speed: GPDM learning on walk0701_Y.txt (N = 130, D = 46 after removing constant columns, d = 3)",
              "",
              "| kernels | ISA | objective+gradient 1 thread (us) | 2 threads (us) | legacy objective (us) | "
              "dense LLT+solve+GEMM (us) | objective / dense | ms/iteration 1 thread | 2 threads | "
              "x Wang's Octave (1 / 2 threads) | x legacy, same run (1 / 2) | objective 1 / 2 threads |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for label, isa, o1, o2, lg, de, l1, l2 in rows:
        lines.append(
            f"| {label} | {isa} | {o1['real_time']:.0f} | {o2['real_time']:.0f} | {lg['real_time']:.0f} | "
            f"{de['real_time']:.0f} | {o1['real_time'] / de['real_time']:.2f} | {l1['ms_per_iteration']:.2f} | "
            f"{l2['ms_per_iteration']:.2f} | {l1['x_wang_octave']:.1f} / {l2['x_wang_octave']:.1f} | "
            f"{l1['legacy_ratio']:.2f} / {l2['legacy_ratio']:.2f} | {l1['objective']:.4f} / {l2['objective']:.4f} |")
    lines += ["",
              "Times are wall clock (`bench_gp`, UseRealTime). *legacy* is the objective as computed before "
              "`src/gp/dense_core.h`, rebuilt inside the same binary from the public kernel API (the fixed "
              "baseline); *x legacy* divides two legacy evaluations (SCG's cost per iteration) by the measured "
              "ms/iteration. Wang's figure (42 ms/iteration) was measured once on this machine (issue 14). The "
              "learned objective is bit-identical for 1 and 2 threads (tests `DenseCore.*`).", ""]
    best = rows[0]  # the run-time choice: what the portable binary runs on this CPU
    ms1, ms2 = best[6]["ms_per_iteration"], best[7]["ms_per_iteration"]
    lines += [f"Target (issue 14): <= 0.8 ms per iteration in the portable build, 50x Wang's code: {ms1:.2f} ms with 1 "
              f"thread, {ms2:.2f} ms with 2 ({best[1]} kernels chosen at run time; "
              f"{'met with one thread' if ms1 <= 0.8 else 'met with two threads' if ms2 <= 0.8 else 'not met'}); the SSE2 baseline of the same binary "
              f"{rows[1][6]['ms_per_iteration']:.2f} / {rows[1][7]['ms_per_iteration']:.2f} ms.", ""]

    # 2. Scaling curve -------------------------------------------------------------------------
    files = training_files()
    subsamples = [12, 6, 3, 2, 1] if not args.quick else [12, 6]
    curve = []
    for k in subsamples:
        for kind in ("full", "sparse"):
            rep = os.path.join(work, f"curve_{kind}_{k}.json")
            sparse = args.inducing if kind == "sparse" else 0
            # Full models only while they fit the time budget (O(N^3) per evaluation).
            if kind == "full" and k < 3:
                continue
            try:
                j, wall, rss = learn(cli, files, os.path.join(work, "curve.model"), rep, work, 3, sparse, k)
            except subprocess.CalledProcessError as e:
                print(e.stderr, file=sys.stderr)
                continue
            if kind == "sparse" and training_poses(j) <= args.inducing:
                continue
            CPU_SECONDS["D"] = j["D"]
            curve.append({"kind": kind, "N": training_poses(j), "ms_per_iteration": j["ms_per_iteration"], "max_rss_mib": rss})
    with open(os.path.join("docs", "results", "scale_curve.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["kind", "N", "ms_per_iteration", "max_rss_mib"])
        w.writeheader()
        w.writerows(curve)
    lines += [f"## Scaling curve: B-GPDM learning on the iClone motions (D = {CPU_SECONDS.get('D', '?')}, "
              f"M = {args.inducing} inducing points)",
              "",
              "| model | N | ms per SCG iteration | peak memory of the learn process (MiB) |", "|---|---|---|---|"]
    for c in sorted(curve, key=lambda c: (c["kind"], c["N"])):
        lines.append(f"| {c['kind']} | {c['N']} | {c['ms_per_iteration']:.1f} | {c['max_rss_mib']:.0f} |")
    plot_curve(os.path.join("docs", "results", "scale_curve.csv"), os.path.join("docs", "images", "scale_curve.png"))
    lines += ["", "3 iterations each (`learn --iters 3 --threads 2`, wall clock including the first evaluation); "
              "the table is also `docs/results/scale_curve.csv`.", "", "![scaling curve](../images/scale_curve.png)", ""]

    # 3. Large N -------------------------------------------------------------------------------
    iters = args.iters if not args.quick else 30
    sparse_model = os.path.join(work, "sparse.model")
    full_model = os.path.join(work, "full1000.model")
    js, ws, rs = learn(cli, files, sparse_model, os.path.join(work, "sparse.json"), work, iters, args.inducing, 1)
    cs = CPU_SECONDS["last"]
    jf, wf, rf = learn(cli, files, full_model, os.path.join(work, "full.json"), work, iters, 0, 6)
    cf = CPU_SECONDS["last"]
    held = [os.path.join(ICLONE, h) for h in HELD_OUT]
    es = json.loads(run([cli, "eval-prior", "--model", sparse_model, "--json"] + held).stdout)
    ef = json.loads(run([cli, "eval-prior", "--model", full_model, "--json"] + held).stdout)
    lines += [f"## Large N: sparse B-GPDM from every iClone motion at 60 Hz ({len(files)} files) against a full "
              "B-GPDM from a ~1000-pose subset", "",
              f"Held out: {', '.join(HELD_OUT)} ({es['poses']} poses). Both learned with {iters} SCG iterations, "
              "2 threads.", "",
              "| model | training poses | kept points | learning, wall (s) | CPU of the learn process (s) | ms/iteration (wall) | "
              "peak memory (MiB) | held-out mean error (pose vector) | held-out mean joint error (mm) |",
              "|---|---|---|---|---|---|---|---|---|"]
    for name, j, wall, rss, e, cpu in (("sparse", js, ws, rs, es, cs), ("full, every 6th frame", jf, wf, rf, ef, cf)):
        lines.append(f"| {name} | {training_poses(j)} | {j['N']} | {j['seconds']:.0f} | {cpu:.0f} | {j['ms_per_iteration']:.0f} | "
                     f"{rss:.0f} | {e['mean_error']:.4f} | {e['mean_joint_error_mm']:.1f} |")
    lines += ["", f"Targets (issue 14): learning <= 600 s and <= 4096 MiB; held-out error no worse than the full "
              "model's. Total wall time of the two learn processes: "
              f"{ws:.0f} s and {wf:.0f} s.", ""]
    # Tracking speed with the sparse prior: thesis9 points of a held-out walk, 1 px noise.
    obs = os.path.join(work, "obs.json")
    run([cli, "synth", "--mocap", os.path.join(ICLONE, "07/007_11.bvh") + ":1:61", "--joints", "thesis9", "--noise-px",
         "1", "--no-global-motion", "--out", obs])
    for name, model in (("sparse", sparse_model), ("full, every 6th frame", full_model)):
        t0 = time.time()
        run([cli, "track", "--prior", model, "--obs", obs, "--sigma-e", "1", "--out", os.path.join(work, "t.bvh"),
             "--report", os.path.join(work, "t.json")])
        wall = time.time() - t0
        frames = 60
        lines.append(f"- tracking with the {name} prior: {frames} frames in {wall:.2f} s including loading "
                     f"({frames / wall:.0f} frames/s, `priortrack track`, one process)")
    lines += ["", "(The frames/s figure of `bench_tracking` is the tracker's own; these include process start, "
              "model loading and the BVH output.)", ""]
    # 4. track-many: 8 sequences (CMU subject-07 walks at 30 Hz, thesis9 points, 1 px) with 1 and 2
    # threads, prior: a B-GPDM of three other walks (the README's pipeline).
    cmu07 = os.path.join(DATA, "cmu", "07")
    many_prior = os.path.join(work, "many.model")
    run([cli, "learn", "--model", "bgpdm", "--subsample", "4", "--iters", "200", "--out", many_prior] +
        [os.path.join(cmu07, f"07_0{k}.amc") for k in (1, 2)])
    jobs = []
    ranges = [("07_09", 0, 140), ("07_09", 140, 280), ("07_10", 0, 140), ("07_10", 140, 280), ("07_11", 0, 140),
              ("07_11", 140, 280), ("07_01", 0, 140), ("07_02", 0, 140)]
    for i, (name, a, b) in enumerate(ranges):
        o = os.path.join(work, f"many_{name}_{a}.json")
        run([cli, "synth", "--mocap", os.path.join(cmu07, name + ".amc") + f":{a}:{b}", "--subsample", "4", "--joints",
             "thesis9", "--noise-px", "1", "--no-global-motion", "--seed", str(i + 1), "--out", o])
        jobs.append(o)
    sparse_model_for_many = many_prior
    many = []
    for threads in (1, 2):
        manifest = os.path.join(work, f"many_{threads}.json")
        json.dump({"sigma_e": 1.0, "sequences": [
            {"name": os.path.basename(o), "obs": o, "prior": sparse_model_for_many,
             "out": os.path.join(work, f"many_out{threads}", os.path.basename(o).replace(".json", ".bvh"))}
            for o in jobs]}, open(manifest, "w"))
        summary = os.path.join(work, f"many_summary_{threads}.json")
        run([cli, "track-many", manifest, "--threads", str(threads), "--summary", summary])
        many.append(json.load(open(summary)))
    lines += ["## Many sequences: `priortrack track-many` on 8 sequences", "",
              "Eight 140-frame pieces of CMU subject-07 walks at 30 Hz (thesis9 points, 1 px noise), a B-GPDM of "
              "07_01 and 07_02 as the prior, one manifest:", "", "| threads | sequences ok | frames | wall (s) | frames/s |", "|---|---|---|---|---|"]
    for m in many:
        lines.append(f"| {m['threads']} | {m['succeeded']} of {m['succeeded'] + m['failed']} | {m['frames']} | "
                     f"{m['wall_seconds']:.2f} | {m['frames_per_second']:.0f} |")
    lines += ["", f"2 threads / 1 thread: {many[1]['frames_per_second'] / max(1e-9, many[0]['frames_per_second']):.2f}x "
              "(both cores are shared with other work on this machine).", ""]

    lines += ["## Many sequences on a cluster: a Slurm job array calling the CLI", "",
              "`priortrack track-many` runs a manifest on one machine's threads. Across machines, use the "
              "cluster's own scheduler; for example one array task per manifest line of `jobs.txt` "
              "(`OBS PRIOR OUT` per line):", "", "```bash", "#!/bin/bash", "#SBATCH --array=1-100%20",
              "#SBATCH --cpus-per-task=1 --mem=1G --time=00:10:00",
              "read -r OBS PRIOR OUT < <(sed -n \"${SLURM_ARRAY_TASK_ID}p\" jobs.txt)",
              "priortrack track --prior \"$PRIOR\" --obs \"$OBS\" --out \"$OUT\" --report \"${OUT%.bvh}.report.json\"",
              "```", "", "A failed task fails alone (`sacct -j JOB --state=FAILED` lists them); rerun those indices "
              "with `--array=<list>`.", ""]
    lines += tracking_speed(build)
    os.makedirs(os.path.join("docs", "results"), exist_ok=True)
    open(os.path.join("docs", "results", "scale.md"), "w").write("\n".join(lines) + "\n")
    print("wrote docs/results/scale.md")


if __name__ == "__main__":
    main()
