#!/usr/bin/env python3
"""scripts/fuzz_cli.py — mutation fuzzing of the command line, one level above the libFuzzer
targets of fuzz/: every kind of file a user hands to `priortrack` is mutated and read by the
command that reads it, and the outcome is checked.

    python3 scripts/fuzz_cli.py --build build [--runs 600] [--seed 1] [--markdown OUT.md]

Inputs (made from tests/fixtures and the bundled data, PRIORTRACK_DATA): a BVH (fk, synth), an
ASF (fk of an AMC), observation JSON (track with a B-GPDM and with `none`), a camera JSON
(synth), a Pose2Sim calibration TOML and an OpenPose folder (import-openpose), COCO and MediaPipe
JSON (import-openpose --format), a model file (track), silhouette PNGs (track --cues
joints,silhouette) and an MP4 (track --cues joints,flow). Mutations: truncation, a deleted,
duplicated or swapped line, numbers replaced by nan / inf / 1e999 / text / brackets, byte flips.

A run passes when the command exits 0, 1 or 2 (2: CLI11's usage errors), says why on stderr when
it fails, prints no sanitizer report and no "unexpected error" (an exception the CLI did not
expect: the message names no file), and ends within the time limit. Failing inputs are kept in
--keep. Exit status 1 if any run failed. Deterministic for a given --seed and binary.
Standard library only (no numpy), for any python3.
"""
import argparse
import json
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BAD_NUMBERS = ["nan", "NaN", "inf", "-inf", "1e999", "-1e999", "1e308", "0", "-0", "", "abc",
               "99999999999999999999", "-1", "3.5e-320", "{", "}", "null", '"x"', "[]"]
NUMBER = re.compile(rb"-?\d+\.?\d*(e-?\d+)?")


def mutate(data, rng):
    """One random mutation of `data` (bytes)."""
    if not data:
        return data
    kind = rng.randrange(7)
    lines = data.split(b"\n")
    if kind == 0:
        return data[:rng.randrange(len(data))]
    if kind == 1:
        del lines[rng.randrange(len(lines))]
        return b"\n".join(lines)
    if kind == 2:
        i = rng.randrange(len(lines))
        lines.insert(i, lines[i])
        return b"\n".join(lines)
    if kind in (3, 4):
        out = data
        for _ in range(rng.randint(1, 3)):
            found = list(NUMBER.finditer(out))
            if not found:
                break
            m = rng.choice(found)
            out = out[:m.start()] + rng.choice(BAD_NUMBERS).encode() + out[m.end():]
        return out
    if kind == 5:
        b = bytearray(data)
        for _ in range(rng.randint(1, 8)):
            b[rng.randrange(len(b))] = rng.randrange(256)
        return bytes(b)
    i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
    lines[i], lines[j] = lines[j], lines[i]
    return b"\n".join(lines)


def sh(cmd, timeout=600):
    p = subprocess.run([str(c) for c in cmd], capture_output=True, timeout=timeout)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))}: exit {p.returncode}: {p.stderr.decode(errors='replace')[-400:]}")
    return p


def make_seeds(exe, data, seeds):
    """The valid inputs every mutation starts from, made with the CLI itself."""
    os.makedirs(seeds, exist_ok=True)
    s = lambda name: os.path.join(seeds, name)
    amc = os.path.join(data, "cmu", "07", "07_11.amc")
    sh([exe, "convert", amc + ":0:30", s("walk.bvh")])
    sh([exe, "synth", "--mocap", s("walk.bvh"), "--auto-camera", "--joints", "thesis9", "--noise-px", 1, "--seed", 1,
        "--out", s("walk.obs.json")])
    with open(s("walk.obs.json")) as f:
        json.dump(json.load(f)["camera"], open(s("camera.json"), "w"), indent=1)
    train = [os.path.join(data, "cmu", "07", f"07_0{i}.amc") for i in (1, 2)]
    sh([exe, "learn", "--model", "bgpdm", "--subsample", 4, "--iters", 30, "--quiet", "--out", s("walk.model")] + train)
    shutil.copy(os.path.join(data, "cmu", "07", "07.asf"), s("07.asf"))
    capture = os.path.join(data, "real", "pose2sim-balance")
    shutil.copy(os.path.join(capture, "calibration", "Calib_qualisys.toml"), s("calib.toml"))
    os.makedirs(s("openpose"), exist_ok=True)
    for name in sorted(os.listdir(os.path.join(capture, "pose", "cam01")))[:4]:
        shutil.copy(os.path.join(capture, "pose", "cam01", name), s("openpose"))
    rng = random.Random(3)
    coco = [{"image_id": f + 1, "category_id": 1, "score": 0.9 - 0.1 * p,
             "keypoints": sum(([300 + 10 * k + 200 * p + f, 100 + 20 * k, rng.choice([0.9, 0.5, 0, 2])] for k in range(17)), [])}
            for f in range(6) for p in range(2)]
    json.dump(coco, open(s("coco.json"), "w"), indent=1)
    mediapipe = [{"landmarks": [{"x": 0.3 + 0.01 * k, "y": 0.1 + 0.02 * k, "z": 0.0, "visibility": 0.9} for k in range(33)]}
                 for _ in range(6)] + [[], None]
    json.dump(mediapipe, open(s("mediapipe.json"), "w"), indent=1)
    sh([exe, "render", "--mocap", amc + ":0:24", "--auto-camera", "--seed", 1, "--out", s("render")])


def cases(exe, data, seeds, run):
    """name -> (seed file or folder to mutate, command given the mutated path)."""
    s = lambda name: os.path.join(seeds, name)
    o = lambda name: os.path.join(run, name)
    skeleton = os.path.join(data, "cmu", "07", "07_01.amc")
    render = s("render")
    quiet = ["--quiet", "--no-view"]
    return {
        "bvh (fk)": (s("walk.bvh"), lambda f: [exe, "fk", f, "--out", o("fk.csv")]),
        "bvh (synth)": (s("walk.bvh"), lambda f: [exe, "synth", "--mocap", f, "--auto-camera", "--joints", "thesis9",
                                                  "--out", o("s.obs.json")]),
        "asf (fk of an amc)": (s("07.asf"), lambda f: [exe, "fk", os.path.join(data, "cmu", "07", "07_11.amc") + ":0:20",
                                                       "--asf", f, "--out", o("fk.csv")]),
        "observations (track, B-GPDM)": (s("walk.obs.json"), lambda f: [exe, "track", "--prior", s("walk.model"), "--obs", f,
                                                                       "--out", o("t.bvh")] + quiet),
        "observations (track, none)": (s("walk.obs.json"), lambda f: [exe, "track", "--prior", "none", "--skeleton", skeleton,
                                                                     "--obs", f, "--out", o("t.bvh")] + quiet),
        "camera JSON (synth)": (s("camera.json"), lambda f: [exe, "synth", "--mocap", s("walk.bvh"), "--camera", f, "--joints",
                                                             "thesis9", "--out", o("s.obs.json")]),
        "calibration TOML (import-openpose)": (s("calib.toml"), lambda f: [exe, "import-openpose", s("openpose"), "--model",
                                                                          "body25b", "--camera", f, "--camera-name", "cam_01",
                                                                          "--fps", 60, "--out", o("op.json")]),
        "OpenPose JSON (import-openpose)": (s("openpose"), lambda f: [exe, "import-openpose", f, "--model", "body25b", "--fps",
                                                                     60, "--out", o("op.json")]),
        "COCO JSON (import-openpose)": (s("coco.json"), lambda f: [exe, "import-openpose", f, "--format", "coco-json",
                                                                  "--image-size", "1280x720", "--fps", 30, "--out", o("c.json")]),
        "MediaPipe JSON (import-openpose)": (s("mediapipe.json"), lambda f: [exe, "import-openpose", f, "--format", "mediapipe",
                                                                            "--image-size", "1280x720", "--fps", 30,
                                                                            "--out", o("m.json")]),
        "model file (track)": (s("walk.model"), lambda f: [exe, "track", "--prior", f, "--obs", s("walk.obs.json"),
                                                           "--out", o("t.bvh")] + quiet),
        "silhouette PNGs (track --cues silhouette)": (os.path.join(render, "cam_silhouette"), lambda f: [
            exe, "track", "--prior", "none", "--skeleton", skeleton, "--obs", os.path.join(render, "cam.obs.json"),
            "--silhouettes", f, "--cues", "joints,silhouette", "--out", o("t.bvh")] + quiet),
        "video MP4 (track --cues flow)": (os.path.join(render, "cam.mp4"), lambda f: [
            exe, "track", "--prior", "none", "--skeleton", skeleton, "--obs", os.path.join(render, "cam.obs.json"),
            "--video", f, "--cues", "joints,flow", "--out", o("t.bvh")] + quiet),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--runs", type=int, default=600, help="mutated inputs in all (default 600)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=120, help="seconds a run may take (default 120)")
    ap.add_argument("--keep", default=os.path.join(ROOT, "build", "fuzz_cli_failures"), help="folder for failing inputs")
    ap.add_argument("--markdown", help="write the results table (markdown) here")
    args = ap.parse_args()
    exe = os.path.join(args.build, "priortrack")
    data = os.environ.get("PRIORTRACK_DATA", os.path.join(ROOT, "..", "shared", "data"))
    work = tempfile.mkdtemp(prefix="priortrack_fuzz_cli_")
    try:
        seeds, run = os.path.join(work, "seeds"), os.path.join(work, "run")
        make_seeds(exe, data, seeds)
        table = cases(exe, data, seeds, run)
        names = list(table)
        rng = random.Random(args.seed)
        stats = {n: [0, 0, 0, 0.0] for n in names}  # runs, exit 0, failures, seconds
        failures = []
        for it in range(args.runs):
            name = names[it % len(names)]
            src, command = table[name]
            shutil.rmtree(run, ignore_errors=True)
            os.makedirs(run)
            if os.path.isdir(src):  # a folder: one of its files is mutated
                target = os.path.join(run, "in")
                shutil.copytree(src, target)
                victim = os.path.join(target, rng.choice(sorted(os.listdir(target))))
            else:
                target = victim = os.path.join(run, "in" + os.path.splitext(src)[1])
                shutil.copy(src, target)
            with open(victim, "rb") as f:
                mutated = mutate(f.read(), rng)
            with open(victim, "wb") as f:
                f.write(mutated)
            t0 = time.time()
            try:
                p = subprocess.run([str(c) for c in command(target)], capture_output=True, timeout=args.timeout)
                rc, err = p.returncode, p.stderr.decode(errors="replace")
            except subprocess.TimeoutExpired:
                rc, err = "timeout", ""
            st = stats[name]
            st[0] += 1
            st[1] += rc == 0
            st[3] += time.time() - t0
            problem = None
            if rc not in (0, 1, 2):
                problem = f"exit {rc}"
            elif rc != 0 and not err.strip():
                problem = "failed without a message"
            elif "unexpected error" in err or "AddressSanitizer" in err or "runtime error:" in err:
                problem = "unexpected exception or sanitizer report"
            if problem:
                st[2] += 1
                keep = os.path.join(args.keep, f"{it:05d}")
                shutil.rmtree(keep, ignore_errors=True)
                shutil.copytree(run, keep)
                last = err.strip().splitlines()[-1] if err.strip() else ""
                failures.append(f"{name}, run {it}: {problem}: {last[:300]} (input kept in {keep})")
                print(f"fuzz_cli: FAIL {failures[-1]}", flush=True)
        lines = ["| input (command) | runs | read (exit 0) | refused with a message | failures | seconds |",
                 "|---|---:|---:|---:|---:|---:|"]
        for n in names:
            runs, ok, bad, secs = stats[n]
            lines.append(f"| {n} | {runs} | {ok} | {runs - ok - bad} | {bad} | {secs:.0f} |")
        total = sum(s[2] for s in stats.values())
        print("\n".join(lines))
        print(f"fuzz_cli: {args.runs} runs, {total} failure(s)")
        if args.markdown:
            with open(args.markdown, "w") as f:
                f.write("\n".join(lines) + "\n")
                for x in failures:
                    f.write(f"\n- {x}")
                f.write("\n")
        return 1 if total else 0
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
