"""Helpers shared by the results scripts (scripts/*/results*.py): what machine produced a figure.

The experiment settings they share (training sets, subsampling, iterations) are read from
scripts/experiments.json by scripts/experiments.py."""
import os
import platform


def machine_facts():
    """CPU model, core count, OS and the 1-minute load average at the time of the call."""
    cpu = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return {"nproc": os.cpu_count(), "cpu": cpu, "system": f"{platform.system()} {platform.release()}", "load": load}


def machine():
    """One line for a results file: '2 cores, AMD EPYC, Linux 6.x'."""
    m = machine_facts()
    return f"{m['nproc']} cores, {m['cpu']}, {m['system']}"


def run_logged(cmd, log, root):
    """Runs a command (arguments of any type), records it in `log` with paths relative to `root`,
    and returns (CompletedProcess, seconds). Raises RuntimeError with the end of stderr on failure."""
    import subprocess
    import time
    log.append(" ".join(os.path.relpath(c, root) if os.path.isabs(c) and c.startswith(root) else c for c in map(str, cmd)))
    print("+", log[-1], flush=True)
    t0 = time.time()
    r = subprocess.run(list(map(str, cmd)), capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{log[-1]} exited {r.returncode}:\n{r.stderr[-3000:]}")
    return r, time.time() - t0
