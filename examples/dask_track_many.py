"""Many tracking jobs on a Dask cluster (issue 14): one task per sequence, each loading its prior
and observations from files and writing its BVH and report, so that the same script runs
unchanged on a LocalCluster or against a real scheduler.

    /usr/bin/python3 examples/dask_track_many.py MANIFEST.json [--scheduler tcp://host:8786] [--workers 2]

MANIFEST.json is the `priortrack track-many` manifest (include/priortrack/track/batch.h):
{"sigma_e": 1.0, "sequences": [{"name": ..., "obs": ..., "prior": ..., "out": ..., "report": ...}]},
relative paths against the manifest's folder (on a real cluster: paths every worker can read).
Without --scheduler a LocalCluster of --workers single-threaded processes is started. A failed
sequence is reported and does not stop the others (exit code 1 when any failed). Needs the Python
package `priortrack` and dask.distributed (Debian: python3-distributed).
"""
import argparse
import json
import os
import sys
import time


def track_one(job):
    """Runs on a worker: tracks one sequence, writes its outputs; never raises (returns the error)."""
    import priortrack as pt

    t0 = time.time()
    try:
        prior = pt.load_prior(job["prior"])
        result = pt.track(prior, job["obs"], sigma_e=job.get("sigma_e", 0.0))
        os.makedirs(os.path.dirname(os.path.abspath(job["out"])), exist_ok=True)
        pt.save_motion(job["out"], result.motion)
        report = job.get("report") or os.path.splitext(job["out"])[0] + ".report.json"
        tmp = report + ".tmp"
        with open(tmp, "w") as f:
            json.dump(result.report, f)
        os.replace(tmp, report)
        return {"name": job["name"], "ok": True, "frames": int(result.motion.frames), "seconds": time.time() - t0,
                "error": ""}
    except Exception as e:  # noqa: BLE001 — a failed sequence is a result, not a crash
        return {"name": job["name"], "ok": False, "frames": 0, "seconds": time.time() - t0, "error": str(e)}


def read_manifest(path):
    with open(path) as f:
        m = json.load(f)
    base = os.path.dirname(os.path.abspath(path))
    default_sigma = float(m.get("sigma_e", 0.0))
    jobs = []
    for i, s in enumerate(m["sequences"]):
        job = {k: (v if os.path.isabs(v) else os.path.join(base, v)) for k, v in s.items()
               if k in ("obs", "prior", "out", "report")}
        job["name"] = s.get("name", os.path.splitext(os.path.basename(s["obs"]))[0])
        job["sigma_e"] = float(s.get("sigma_e", default_sigma))
        jobs.append(job)
    return jobs


def run(manifest, scheduler=None, workers=2):
    """Tracks every sequence of `manifest` on Dask; returns the list of per-sequence results."""
    from dask.distributed import Client, LocalCluster

    jobs = read_manifest(manifest)
    if scheduler:
        client = Client(scheduler)
        cluster = None
    else:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                               memory_limit=0)  # the tracker needs little memory; no nanny limit
        client = Client(cluster)
    try:
        futures = client.map(track_one, jobs, pure=False)
        return client.gather(futures)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("manifest")
    ap.add_argument("--scheduler", default=None, help="address of a running dask scheduler (default: a LocalCluster)")
    ap.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes")
    args = ap.parse_args()
    t0 = time.time()
    results = run(args.manifest, args.scheduler, args.workers)
    wall = time.time() - t0
    frames = sum(r["frames"] for r in results if r["ok"])
    for r in results:
        print(f"{r['name']}: " + (f"ok, {r['frames']} frames" if r["ok"] else f"FAILED: {r['error']}"))
    failed = [r["name"] for r in results if not r["ok"]]
    print(f"{len(results) - len(failed)} of {len(results)} sequences, {frames} frames in {wall:.1f} s")
    if failed:
        print("failed: " + ", ".join(failed), file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
