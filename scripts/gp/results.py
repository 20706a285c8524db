#!/usr/bin/env python3
"""Regenerates docs/results/gp.md and docs/images/gp_*.png (issue 3: GP priors, thesis ch. 5-7.1).

Runs only the `priortrack` CLI and the bench_gp benchmark binary; every number in the report
comes from their JSON outputs in this run. See scripts/results_gp.sh for the entry point. The
training and test files, latent dimension, parameterisation and subsampling are the experiments
`walk07` and `iclone_cycles` of scripts/experiments.json (the iterations are --iters here).

Experiments:
  1. GPLVM (sgplvm), GPDM and Balanced GPDM, d = 3, exp-map, subject 07 walks 07_01, 07_02,
     07_09, 07_10 at 30 Hz (subsample 4); held-out 07_11 (same subject) and 35_01 (another
     subject): learning time, final objective, jumps, reconstruction errors (ch. 7.1.2), with
     the reference code's optimiser (SCG, 1000 iterations) and, as a check, with L-BFGS.
  2. A multi-subject Balanced GPDM (fig. 6.3's analogue): one gait cycle from each bundled
     iClone walk of subjects 02, 03, 05 and 07, on subject 02's skeleton.
  3. Samples of the subject-07 models: distance of the sampled latent points to the training
     ones, in median training steps.
  4. bench_gp: cost of the objective vs N, and learning on walk0701_Y (J. Wang's example matrix).
"""
import argparse
import datetime
import json
import os
import shlex
import subprocess
import sys
import time
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from results_common import machine_facts as machine  # noqa: E402
from experiments import Experiment, experiment, ordinal  # noqa: E402

MODELS = [("bgpdm", "B-GPDM"), ("gpdm", "GPDM"), ("sgplvm", "GPLVM")]
# The two test walks of walk07 (its held-out walk and the other subject's), by file stem.
HELD, OTHER = experiment("walk07").stems("held_out")[0], experiment("walk07").stems("other_subject")[0]
OCTAVE_MS_PER_ITERATION = 35.0   # shared/data/bench/README.md
TARGET_MS_PER_ITERATION = 1.75   # issue 3: 20x the reference
MAX_IMAGE_BYTES = 300 * 1024


class Runner:
    def __init__(self, args):
        self.args = args
        self.commands = []  # (label, pretty command, seconds)

    def pretty(self, cmd):
        out = []
        for c in cmd:
            c = str(c)
            if c == self.args.bin:
                c = "priortrack"
            elif c == self.args.bench:
                c = "bench_gp"
            elif self.args.bench_native and c == self.args.bench_native:
                c = "build-native/bench/bench_gp"
            c = c.replace(self.args.data, "$PRIORTRACK_DATA").replace(self.args.work, "$WORK")
            c = c.replace(os.path.abspath(self.args.images), "docs/images")
            out.append(c)
        return " ".join(shlex.quote(c) if " " in c else c for c in out)

    def run(self, label, cmd, env=None, allow_failure=False):
        t0 = time.time()
        p = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, env=env)
        seconds = time.time() - t0
        self.commands.append((label, self.pretty(cmd), seconds))
        if p.returncode != 0 and allow_failure:
            print(f"[{seconds:6.1f} s] {label}: failed ({p.stderr.strip()})", file=sys.stderr, flush=True)
            return p
        if p.returncode != 0:
            sys.stderr.write(p.stdout + p.stderr)
            raise SystemExit(f"results.py: '{label}' failed with exit code {p.returncode}: {self.pretty(cmd)}")
        print(f"[{seconds:6.1f} s] {label}", file=sys.stderr, flush=True)
        return p


def read_json(path):
    with open(path) as f:
        return json.load(f)


def learn_and_eval(r, a, opt):
    E = experiment("walk07", a.data)
    held = E.held_out + E.other_subject
    out = {}
    for model, _ in MODELS:
        tag = f"07_{model}_{opt}"
        mfile, rfile = os.path.join(a.work, tag + ".model"), os.path.join(a.work, tag + ".learn.json")
        r.run(f"learn {model} ({opt})", [a.bin, "learn", *E.learn_args(model, iters=a.iters),
                                         "--optimizer", opt, "--report", rfile, "--out", mfile] + E.train)
        ev = r.run(f"eval-prior {model} ({opt})", [a.bin, "eval-prior", "--model", mfile, "--json", "--training", *E.rate_args()] + held)
        out[model] = {"learn": read_json(rfile), "eval": json.loads(ev.stdout), "file": mfile}
    return out


def first_cycle(r, a, path):
    p = r.run(f"cycles {Experiment.stem(path)}", [a.bin, "cycles", "--json", path])
    c = json.loads(p.stdout)
    if not c["cycles"]:
        raise SystemExit(f"results.py: no complete gait cycle in {path}")
    return path, c["cycles"][0], c


def fmt(v, digits=3):
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if v is None:
        return "-"
    if v != 0 and (abs(v) >= 1e5 or abs(v) < 1e-3):
        return f"{v:.{digits}g}"
    return f"{v:.{digits}f}" if abs(v) < 100 else f"{v:.1f}"


def error_table(results, title_note):
    lines = [
        "| model | learn (s) | ms / iter | iterations | final objective | jumps | training: mean error (mm) "
        f"| {HELD}: mean / median / max error | {HELD}: mean mm | {OTHER}: mean / median / max error | {OTHER}: mean mm |",
        "|---|---|---|---|---|---|---|---|---|---|---|"]
    for model, name in MODELS:
        L, E = results[model]["learn"], results[model]["eval"]
        f = {os.path.basename(x["file"]).split(".")[0]: x for x in E["files"]}
        t = E["training"]
        lines.append(
            f"| {name} | {fmt(L['seconds'], 2)} | {fmt(L['ms_per_iteration'], 2)} | {L['iterations']} | {fmt(L['objective'], 6)} "
            f"| {L['jumps']} | {fmt(t['mean_error'])} ({fmt(t['mean_joint_error_mm'], 1)}) "
            f"| {fmt(f[HELD]['mean_error'])} / {fmt(f[HELD]['median_error'])} / {fmt(f[HELD]['max_error'])} "
            f"| {fmt(f[HELD]['mean_joint_error_mm'], 1)} "
            f"| {fmt(f[OTHER]['mean_error'])} / {fmt(f[OTHER]['median_error'])} / {fmt(f[OTHER]['max_error'])} "
            f"| {fmt(f[OTHER]['mean_joint_error_mm'], 1)} |")
    E = results["bgpdm"]["eval"]
    f = {os.path.basename(x["file"]).split(".")[0]: x for x in E["files"]}
    lines.append(f"| nearest training pose (baseline) | - | - | - | - | - | 0 | {fmt(f[HELD]['mean_nearest_training_error'])} | - "
                 f"| {fmt(f[OTHER]['mean_nearest_training_error'])} | - |")
    lines.append("")
    lines.append(title_note)
    return lines


def claims(results):
    """Sentences about the thesis's claims, decided from this run's numbers."""
    b = results["bgpdm"]
    out = []
    jumps = {m: results[m]["learn"]["jumps"] for m, _ in MODELS}
    smooth = jumps["bgpdm"] == 0 and jumps["bgpdm"] <= min(jumps.values())
    out.append(f"- Smoothest latent trajectories (zero jumps) for the B-GPDM: **{'holds' if smooth else 'does not hold'}** "
               f"(jumps: B-GPDM {jumps['bgpdm']}, GPDM {jumps['gpdm']}, GPLVM {jumps['sgplvm']}).")

    def files(m):
        return {os.path.basename(x["file"]).split(".")[0]: x for x in results[m]["eval"]["files"]}
    for test, what in ((HELD, "the held-out walk of the training subject"), (OTHER, "the other subject's walk")):
        for key, unit in (("mean_error", "pose-vector error"), ("mean_joint_error_mm", "3-D joint error")):
            vb = files("bgpdm")[test][key]
            others = {m: files(m)[test][key] for m in ("gpdm", "sgplvm")}
            ok = all(vb <= v for v in others.values())
            out.append(f"- B-GPDM generalises at least as well as GPDM and GPLVM on {what} ({test}, mean {unit}): "
                       f"**{'holds' if ok else 'does not hold'}** (B-GPDM {fmt(vb)}, GPDM {fmt(others['gpdm'])}, GPLVM {fmt(others['sgplvm'])}).")
    tb = b["eval"]["training"]["mean_error"]
    to = [results[m]["eval"]["training"]["mean_error"] for m in ("gpdm", "sgplvm")]
    out.append(f"- The B-GPDM has the largest training errors (fig. 7.4: it overfits least): "
               f"**{'holds' if tb >= max(to) else 'does not hold'}** (B-GPDM {fmt(tb)}, GPDM {fmt(to[0])}, GPLVM {fmt(to[1])}).")
    return out


def bench_section(bench):
    by = {b["name"]: b for b in bench["benchmarks"]}
    lines = ["| N | objective + gradient (ms) | dense baseline: LLT + K^-1 Y + GEMM (ms) | ratio |", "|---|---|---|---|"]
    for n in (50, 100, 130, 200, 300, 500):
        o, d = by.get(f"BM_GpdmObjective/{n}"), by.get(f"BM_DenseBaseline/{n}")
        if o and d:
            lines.append(f"| {n} | {o['real_time'] / 1e3:.3f} | {d['real_time'] / 1e3:.3f} | {o['real_time'] / d['real_time']:.1f} |")
    lines += ["", "Learning on walk0701_Y (130 x 50, d = 3, 1000 iterations; Octave reference: 35 ms per SCG iteration, "
              f"target <= {TARGET_MS_PER_ITERATION} ms):", "",
              "| run | optimiser | W | iterations | evaluations | total (s) | ms / iteration | ms / evaluation | speed-up vs 35 ms | objective | reference-normalised objective (ref. -3616.5) |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    names = {
        "BM_LearnWalkRemovedColumns/0/iterations:1": ("4 constant columns removed", "L-BFGS", "joint"),
        "BM_LearnWalkRemovedColumns/1/iterations:1": ("4 constant columns removed", "SCG", "joint"),
        "BM_LearnWalkReferenceObjective/1/10/iterations:1": ("reference objective (W prior)", "SCG", "closed form / 10 it."),
        "BM_LearnWalkReferenceObjective/1/0/iterations:1": ("reference objective (W prior)", "SCG", "joint"),
        "BM_LearnWalkReferenceObjective/0/10/iterations:1": ("reference objective (W prior)", "L-BFGS", "closed form / 10 it."),
        "BM_LearnWalkReferenceObjective/0/0/iterations:1": ("reference objective (W prior)", "L-BFGS", "joint"),
    }
    for key, (what, opt, w) in names.items():
        b = by.get(key)
        if not b:
            continue
        ref = fmt(b["reference_objective"], 6) if "reference_objective" in b else "-"
        lines.append(f"| {what} | {opt} | {w} | {int(b['iterations'])} | {int(b['evaluations'])} "
                     f"| {b['total_s']:.2f} | {b['ms_per_iteration']:.2f} | {b['ms_per_evaluation']:.2f} "
                     f"| {OCTAVE_MS_PER_ITERATION / b['ms_per_iteration']:.1f}x | {fmt(b['objective'], 6)} | {ref} |")
    return lines


def bench_verdict(bench):
    runs = [b for b in bench["benchmarks"] if b["name"].startswith("BM_LearnWalk")]
    met = [b for b in runs if b["ms_per_iteration"] <= TARGET_MS_PER_ITERATION]
    per_eval = min(b["ms_per_evaluation"] for b in runs) if runs else float("nan")
    return (f"met by {len(met)} of {len(runs)} runs (" + (", ".join(f"{b['name'].split('/iterations')[0]} {b['ms_per_iteration']:.2f} ms" for b in met) or "none")
            + f"); one objective + gradient evaluation costs {per_eval:.2f} ms at best, so SCG's two evaluations per "
            f"iteration {'meet' if 2 * per_eval <= TARGET_MS_PER_ITERATION else 'miss'} the target")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", required=True)
    ap.add_argument("--bench", required=True)
    ap.add_argument("--data", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--images", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--iters", type=int, default=1000)
    ap.add_argument("--bench-native", default="", help="bench_gp built with -DPRIORTRACK_NATIVE=ON (optional)")
    ap.add_argument("--command", default="scripts/results_gp.sh")
    a = ap.parse_args()
    a.data = os.path.abspath(a.data)
    a.work = os.path.abspath(a.work)
    os.makedirs(a.work, exist_ok=True)
    os.makedirs(a.images, exist_ok=True)
    r = Runner(a)
    t_start = time.time()
    m = machine()

    # 1. Subject 07: the three models with SCG (the reference code's optimiser) and L-BFGS.
    results = {opt: learn_and_eval(r, a, opt) for opt in ("scg", "lbfgs")}
    images = {}
    for model, name in MODELS:
        png = os.path.join(a.images, f"gp_latent_07_{model}.png")
        r.run(f"plot {model}", [a.bin, "plot", "--model", results["scg"][model]["file"], "--out", png, "--all-pairs", "--size", 200])
        images[model] = png

    # 2. Multi-subject Balanced GPDM: one cycle per subject (iClone skeleton, 60 Hz -> 30 Hz).
    specs, cycles = [], []
    IC = experiment("iclone_cycles", a.data)
    for path in IC.train:
        path, c, info = first_cycle(r, a, path)
        specs.append(f"{path}:{c['start']}:{c['end']}")
        cycles.append((IC.stem(path), c, info))
    multi_model, multi_report = os.path.join(a.work, "multi_bgpdm.model"), os.path.join(a.work, "multi_bgpdm.learn.json")
    r.run("learn multi-subject bgpdm", [a.bin, "learn", *IC.learn_args(iters=a.iters), "--optimizer", "scg", "--replicate-first",
                                        "--report", multi_report, "--out", multi_model] + specs)
    multi_png = os.path.join(a.images, "gp_latent_multisubject.png")
    r.run("plot multi-subject", [a.bin, "plot", "--model", multi_model, "--out", multi_png, "--all-pairs", "--size", 200])
    multi_held = IC.held_out[0]
    multi_eval = json.loads(r.run("eval-prior multi-subject", [a.bin, "eval-prior", "--model", multi_model, "--json", "--training",
                                                               *IC.rate_args(), multi_held]).stdout)
    multi = read_json(multi_report)

    # 3. Samples, 300 frames.
    samples = []
    for opt, model, mode, seed in [("scg", "bgpdm", "fair", 1), ("scg", "bgpdm", "fair", 2), ("scg", "bgpdm", "fair", 3),
                                   ("scg", "bgpdm", "mean", 1), ("scg", "gpdm", "fair", 1), ("scg", "gpdm", "mean", 1),
                                   ("lbfgs", "bgpdm", "fair", 1), ("lbfgs", "bgpdm", "mean", 1)]:
        tag = f"sample_{model}_{opt}_{mode}_{seed}"
        rep = os.path.join(a.work, tag + ".json")
        p = r.run(f"sample {model} ({opt}) {mode} seed {seed}",
                  [a.bin, "sample", "--model", results[opt][model]["file"], "--frames", 300, "--mode", mode, "--seed", seed,
                   "--report", rep, "--out", os.path.join(a.work, tag + ".bvh")], allow_failure=True)
        # A diverging trajectory is an outcome to report, not a failure of the script.
        samples.append((opt, model, mode, seed, read_json(rep) if p.returncode == 0 else {"error": p.stderr.strip()}))

    # 4. Benchmarks.
    bench_json = os.path.join(a.work, "bench_gp.json")
    env = dict(os.environ, PRIORTRACK_DATA=a.data)
    r.run("bench_gp", [a.bench, "--benchmark_out_format=json", f"--benchmark_out={bench_json}"], env=env)
    bench = read_json(bench_json)
    bench_native = None
    if a.bench_native:
        native_json = os.path.join(a.work, "bench_gp_native.json")
        r.run("bench_gp (-march=native)", [a.bench_native, "--benchmark_filter=BM_GpdmObjective|BM_DenseBaseline|BM_LearnWalk",
                                           "--benchmark_out_format=json", f"--benchmark_out={native_json}"], env=env)
        bench_native = read_json(native_json)
    total = time.time() - t_start

    for png in list(images.values()) + [multi_png]:
        size = os.path.getsize(png)
        if size > MAX_IMAGE_BYTES:
            raise SystemExit(f"results.py: {png} is {size} bytes, over the {MAX_IMAGE_BYTES} limit (lower --size)")

    # ---- the report --------------------------------------------------------------------------
    S, Lb = results["scg"], results["lbfgs"]
    W = experiment("walk07", a.data)
    md = ["# GP priors: GPLVM, GPDM and Balanced GPDM (issue 3)", "",
          f"Generated by `{a.command}` on {datetime.date.today().isoformat()} in {total / 60:.1f} min "
          f"({m['nproc']} cores, {m['cpu']}, {m['system']}; load average {m['load']:.1f} at the start — the machine is shared, so "
          "timings vary by tens of percent between runs). Only the `priortrack` CLI and `bench_gp` were run; every number "
          "below comes from their JSON output in this run. The commands are listed at the end.", "",
          "## Subject 07: GPLVM, GPDM and Balanced GPDM (figs. 7.4 / 7.8)", "",
          f"Training: {W.names()} (CMU ASF, {W.source_hz} Hz, subsampled by {W.subsample} to {W.rate_hz} Hz: {S['bgpdm']['learn']['N']} poses), "
          f"{W.param_label} parameterisation without the root (D = {S['bgpdm']['learn']['D']} after removing "
          f"{S['bgpdm']['learn']['removed_entries']} constant entries of {S['bgpdm']['learn']['full_entries']}), d = {W.latent_dim}, PCA start, "
          f"{a.iters} iterations of the scaled conjugate gradient (the reference code's optimiser). Test: {HELD} (held-out walk of "
          f"subject 07) and {OTHER} (subject 35, transferred onto subject 07's skeleton: same joint names, exact up to "
          f"{fmt(next(x for x in S['bgpdm']['eval']['files'] if OTHER in x['file'])['transfer_residual_rad'])} rad), every {ordinal(W.subsample)} frame ({W.rate_hz} Hz). Errors as in ch. 7.1.2: x "
          "initialised at the latent position of the nearest training pose, then x^ = arg min L(x, y) (eq. 5.11), error "
          "|y - mu_Y(x^)| in pose-vector units (radians of exp-map); \"mm\" is the mean distance over the joints below the root "
          "between forward kinematics of the original frame and of decode(mu_Y(x^)) with the frame's own root.", ""]
    md += error_table(S, f"Learning time = the learning call (`seconds` in LEARN.json). GPDM objectives have no minimum (the "
                         "latent space slowly collapses, gp/gpdm.h), so both GPDMs run to the iteration limit; the GPLVM objective "
                         f"is bounded but is not converged after {a.iters} iterations either (`converged`: "
                         f"{fmt(S['sgplvm']['learn']['converged'])}). The objectives of the three models are different functions "
                         "(eq. 5.7, 6.12, 6.13) and are not comparable with each other.")
    md += ["", "### The thesis's claims, checked on these numbers", ""] + claims(S)
    md += ["", "### The same with L-BFGS (a check of how much the conclusions depend on the optimiser)", ""]
    md += error_table(Lb, "")
    md += ["", "Claims with L-BFGS:", ""] + claims(Lb)

    def top_entries(model, test):
        for x in S[model]["eval"]["files"]:
            if os.path.basename(x["file"]).startswith(test):
                return ", ".join(f"{e['entry']} {e['mean_abs_error']:.2f}" for e in x.get("largest_entry_errors", [])[:5])
        return "-"
    b = S["bgpdm"]["learn"]["model"]
    md += ["", "Where the errors come from (five largest mean |y_j - mu_Y(x^)_j|, radians):", "",
           f"- {HELD}, B-GPDM: {top_entries('bgpdm', HELD)}",
           f"- {OTHER}, B-GPDM: {top_entries('bgpdm', OTHER)}",
           f"- {OTHER}, GPLVM: {top_entries('sgplvm', OTHER)}", "",
           "Subject 35's walk is far from subject 07's training poses even before any model is involved (the nearest-training-"
           "pose baseline in the table); its largest differences are in the hand, thumb and wrist angles, which depend on each "
           "subject's marker calibration more than on the gait.", "",
           f"Learned hyperparameters of the B-GPDM (SCG): beta = ({fmt(b['pose_kernel']['beta1'])}, {fmt(b['pose_kernel']['beta2'])}, "
           f"{fmt(b['pose_kernel']['beta3'])}), alpha = ({fmt(b['dynamics_kernel']['alpha1'])}, {fmt(b['dynamics_kernel']['alpha2'])}, "
           f"{fmt(b['dynamics_kernel']['alpha3'])}, {fmt(b['dynamics_kernel']['alpha4'])}): dynamics noise variance 1/alpha4 = "
           f"{fmt(1.0 / b['dynamics_kernel']['alpha4'])}, the regime in which the window conditionals of gp/dynamics_prior.h need "
           "their robust evaluation (Cholesky Gram form, spectrum floored at 1/alpha4). Latent scale (median step between "
           "consecutive training poses) and inverse squared RBF width beta2 of the pose kernel: "
           + ", ".join(f"{name} {fmt(S[m]['eval']['median_latent_step'])} / {fmt(S[m]['learn']['model']['pose_kernel']['beta2'])}"
                       for m, name in MODELS) + " (a small step with a large beta2 is the slow collapse X -> sX of gp/gpdm.h).", "",
           "### Latent spaces (axis pairs (0,1), (0,2), (1,2); background -(D/2) ln sigma^2(x) - |x|^2/2, bright = likely; "
           "green: consecutive poses, red: jumps > 5x the median step)", ""]
    for model, name in MODELS:
        md += [f"{name} ({S[model]['learn']['jumps']} jumps):", "", f"![{name} latent space](../images/{os.path.basename(images[model])})", ""]

    md += ["## Multi-subject Balanced GPDM (the analogue of fig. 6.3's six-subject model)", "",
           "One gait cycle (left heel strike to the next, `priortrack cycles`) from each bundled iClone walk of a different subject, "
           f"all on subject 02's skeleton (roots canonicalised; the others transferred by joint name), {IC.source_hz} Hz subsampled by "
           f"{IC.subsample}, {IC.param_label}, d = {IC.latent_dim}, first pose of each cycle replicated at its end (ch. 6.1.3), SCG, "
           f"{a.iters} iterations:", "",
           "| file | cycle [start, end) | frames | cycle confidence |", "|---|---|---|---|"]
    for stem, c, info in cycles:
        md.append(f"| {stem}.bvh | [{c['start']}, {c['end']}) | {c['length']} | {fmt(info['confidence'])} |")
    mt = multi_eval["training"]
    mh = multi_eval["files"][0]
    md += ["", f"N = {multi['N']} poses (with the 4 replicas), D = {multi['D']} ({multi['removed_entries']} constant entries of "
           f"{multi['full_entries']} removed), learning {fmt(multi['seconds'], 1)} s, final objective {fmt(multi['objective'], 6)}, "
           f"**jumps: {multi['jumps']}**. Training reconstruction error {fmt(mt['mean_error'])} ({fmt(mt['mean_joint_error_mm'], 1)} mm); "
           f"held-out walk 002_02 of subject 02 (every 2nd frame): mean / median / max {fmt(mh['mean_error'])} / "
           f"{fmt(mh['median_error'])} / {fmt(mh['max_error'])} ({fmt(mh['mean_joint_error_mm'], 1)} mm; nearest-training-pose "
           f"baseline {fmt(mh['mean_nearest_training_error'])}).", "",
           "![multi-subject B-GPDM latent space](../images/gp_latent_multisubject.png)", ""]

    md += ["## Sampling (fig. 6.3f)", "",
           f"300 frames from the latent position of training pose 0 (the first frame of {W.stems()[0]} at {W.rate_hz} Hz); `fair` = an exact sample of the "
           "dynamics GP (each drawn transition joins the conditioning set), `mean` = the mean prediction. Distance of each sampled "
           "latent point to the nearest training latent point, in units of the model's median training step:", "",
           "| model | optimiser | mode | seed | median step | mean | median | 95 % | max | within 2 steps |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    names = dict(MODELS)
    for opt, model, mode, seed, s in samples:
        if "error" in s:
            md.append(f"| {names[model]} | {opt} | {mode} | {seed} | - | diverged | - | - | - | - |")
            continue
        d = s["nearest_training_distance_steps"]
        md.append(f"| {names[model]} | {opt} | {mode} | {seed} | {fmt(s['median_training_step'])} | {fmt(d['mean'])} | {fmt(d['median'])} "
                  f"| {fmt(d['p95'])} | {fmt(d['max'])} | {100 * d['within_2_steps']:.0f} % |")
    sb = [s for s in samples if s[0] == "scg" and s[1] == "bgpdm" and s[2] == "fair"]
    worst = max(s[4]["nearest_training_distance_steps"]["mean"] if "error" not in s[4] else float("inf") for s in sb)
    diverged = sum(1 for s in sb if "error" in s[4])
    if diverged:
        verdict = f"{diverged} of {len(sb)} seeds diverged: the claim that samples stay near the training data does not hold here"
    else:
        verdict = (f"on average within {fmt(worst)} median steps of the training data (worst of {len(sb)} seeds): "
                   + ("walking that stays near the training data, as claimed" if worst < 1.0 else
                      "they drift away from the training data, so the claim does not hold here"))
    md += ["", f"The SCG Balanced GPDM's fair samples: {verdict}. "
           "Rows for the GPDM and for the L-BFGS-learned B-GPDM show how much this depends on the model: a mean prediction that "
           "leaves the data follows the linear part of the dynamics kernel and need not come back. The sampled motions decode "
           "mu_Y(x_t) with the template's root rotation and the training walks' mean root velocity (`priortrack sample`).", ""]

    md += ["## Speed (bench_gp)", "",
           "One objective + gradient evaluation of eq. 6.12 (D = 50, d = 3) against the same binary's dense linear-algebra "
           "baseline of the same size:", ""] + bench_section(bench)
    md += ["", f"The Balanced GPDM on the 4 training walks (N = {S['bgpdm']['learn']['N']}, D = {S['bgpdm']['learn']['D']}): "
           f"{fmt(S['bgpdm']['learn']['seconds'], 2)} s for {S['bgpdm']['learn']['iterations']} SCG iterations "
           f"({fmt(S['bgpdm']['learn']['ms_per_iteration'], 2)} ms per iteration, 2 evaluations each); with L-BFGS "
           f"{fmt(Lb['bgpdm']['learn']['seconds'], 2)} s ({fmt(Lb['bgpdm']['learn']['ms_per_iteration'], 2)} ms per iteration).", "",
           "SCG needs two objective+gradient evaluations per iteration (one for the curvature estimate), L-BFGS about one. "
           f"Target of {TARGET_MS_PER_ITERATION} ms per iteration on walk0701_Y: " + bench_verdict(bench) + ".", ""]
    if bench_native:
        md += ["### The same benchmark compiled for this CPU (`-DPRIORTRACK_NATIVE=ON`, i.e. -march=native)", "",
               "The default build targets any x86-64 CPU (SSE2 only), so Eigen's products run on two-double vectors without "
               "FMA. Built for the machine it runs on (AVX2/AVX-512 and FMA here), the same code gives:", ""] + bench_section(bench_native)
        md += ["", f"Target of {TARGET_MS_PER_ITERATION} ms per iteration: " + bench_verdict(bench_native) + ".", ""]

    md += ["## Commands", "", "`$PRIORTRACK_DATA` is the bundled data folder, `$WORK` a scratch folder.", "", "```"]
    for label, cmd, seconds in r.commands:
        md.append(f"# {label} ({seconds:.1f} s)")
        md.append(cmd)
    md += ["```", ""]
    with open(a.out, "w") as f:
        f.write("\n".join(md))
    print(f"wrote {a.out} ({total:.0f} s)", file=sys.stderr)


if __name__ == "__main__":
    main()
