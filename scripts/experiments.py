#!/usr/bin/env python3
"""The shared experiment settings of scripts/experiments.json (standard library only).

In a results script (scripts/*/results*.py, with scripts/ on sys.path):

    from experiments import experiment
    E = experiment("walk07", data)      # data: the data folder; default $PRIORTRACK_DATA or ../shared/data
    cmd = [cli, "learn", *E.learn_args(), "--out", model, *E.train]
    E.names("train")                    # "07_01, 07_02, 07_09, 07_10", for the generated prose

From bash (scripts/demo.sh), shell assignments (EXP_TRAIN=(...) etc., quoted with shlex) to eval:

    vars=$(python3 scripts/experiments.py shell walk07) && eval "$vars"

Other modes: `list`, `show NAME` (the resolved settings as JSON), `learn-args NAME` (one per line),
and `check [--data]`: the config parses, every experiment resolves, and every file it names is
listed in tests/support/required_data.txt (--data: and exists in the data folder). scripts/test.sh
runs `check`.
"""
import json
import os
import shlex
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
CONFIG = os.path.join(HERE, "experiments.json")
MANIFEST = os.path.join(ROOT, "tests", "support", "required_data.txt")

KEYS = {"base", "description", "model", "latent_dim", "param", "samples", "subsample", "iters", "source_hz",
        "train", "held_out", "other_subject", "skeleton"}
FILE_LISTS = ("train", "held_out", "other_subject")
MODEL_LABELS = {"bgpdm": "Balanced GPDM", "gpdm": "GPDM", "sgplvm": "GPLVM", "pca-motion": "PCA motion model"}
PARAM_LABELS = {"expmap": "exp-map", "euler": "Euler angles", "quat": "quaternions", "cossin": "cos/sin",
                "position": "positions"}


def default_data_root():
    """$PRIORTRACK_DATA, else ../shared/data beside the repository (as scripts/data_root.sh)."""
    return os.environ.get("PRIORTRACK_DATA", os.path.join(ROOT, "..", "shared", "data"))


def load_config(path=CONFIG):
    with open(path) as f:
        return json.load(f)


def settings(name, config=None):
    """The experiment's settings with its `base` chain applied (null values removed)."""
    config = config or load_config()
    exps = config["experiments"]
    chain, n = [], name
    while n is not None:
        if n not in exps:
            raise KeyError(f"experiments.json: no experiment '{n}'" + (f" (base of '{chain[-1]}')" if chain else ""))
        if n in chain:
            raise ValueError(f"experiments.json: 'base' cycle through '{n}'")
        chain.append(n)
        n = exps[n].get("base")
    merged = {}
    for n in reversed(chain):
        merged.update(exps[n])
    merged.pop("base", None)
    return {k: v for k, v in merged.items() if v is not None}


class Experiment:
    """One named experiment: its settings, its files resolved against the data folder, and the
    `priortrack learn` options it implies."""

    def __init__(self, name, data=None, config=None):
        self.name = name
        self.data = default_data_root() if data is None else str(data)
        self.settings = settings(name, config)
        s = self.settings
        self.description = s.get("description", "")
        self.model = s.get("model")
        self.latent_dim = s.get("latent_dim")
        self.param = s.get("param")
        self.samples = s.get("samples")
        self.subsample = s.get("subsample")
        self.iters = s.get("iters")
        self.source_hz = s.get("source_hz")
        for key in FILE_LISTS:
            setattr(self, key, [self.path(f) for f in s.get(key, [])])
        self.skeleton = self.path(s["skeleton"]) if "skeleton" in s else None

    def path(self, rel):
        return os.path.join(self.data, rel)

    def relative_files(self):
        """Every file the experiment names, relative to the data folder."""
        s = self.settings
        return [f for key in FILE_LISTS for f in s.get(key, [])] + ([s["skeleton"]] if "skeleton" in s else [])

    # ---- learn options -------------------------------------------------------------------------
    def model_args(self, model=None):
        """--model [--latent-dim] [--param] [--samples], in that order; `model` overrides the type."""
        args = ["--model", model or self.model]
        if self.latent_dim is not None:
            args += ["--latent-dim", str(self.latent_dim)]
        if self.param is not None:
            args += ["--param", self.param]
        if self.samples is not None:
            args += ["--samples", str(self.samples)]
        return args

    def rate_args(self):
        return ["--subsample", str(self.subsample)] if self.subsample is not None else []

    def iters_args(self, iters=None):
        n = self.iters if iters is None else iters
        return ["--iters", str(n)] if n is not None else []

    def learn_args(self, model=None, iters=None, with_iters=True):
        """model_args + rate_args + iters_args: the options of `priortrack learn` before the outputs."""
        return self.model_args(model) + self.rate_args() + (self.iters_args(iters) if with_iters else [])

    # ---- prose -----------------------------------------------------------------------------------
    @staticmethod
    def stem(path):
        """'.../cmu/07/07_01.amc' -> '07_01' (a FILE:START:END range keeps only the file)."""
        base = os.path.basename(path)
        return os.path.splitext(base.split(":")[0])[0]

    def stems(self, key="train"):
        return [self.stem(f) for f in getattr(self, key)]

    def names(self, key="train", last=None):
        """The files' stems joined by ', ' (or 'a, b and c' with last=' and ')."""
        s = self.stems(key)
        if last and len(s) > 1:
            return ", ".join(s[:-1]) + last + s[-1]
        return ", ".join(s)

    @property
    def rate_hz(self):
        """Rate of the model / observations (source_hz / subsample), an int when whole."""
        if self.source_hz is None:
            return None
        r = self.source_hz / (self.subsample or 1)
        return int(r) if r == int(r) else r

    @property
    def model_label(self):
        return MODEL_LABELS.get(self.model, self.model)

    @property
    def param_label(self):
        return PARAM_LABELS.get(self.param, self.param)


def experiment(name, data=None):
    return Experiment(name, data)


def ordinal(n):
    """2 -> '2nd', 4 -> '4th' (for 'every 4th frame')."""
    n = int(n)
    suffix = "th" if 10 <= n % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


# ---- command line ------------------------------------------------------------------------------
def shell_assignments(e):
    """Bash assignments (scalars and arrays), every value quoted with shlex."""
    q = shlex.quote

    def scalar(v):
        return q("" if v is None else str(v))

    def array(vs):
        return "(" + " ".join(q(str(v)) for v in vs) + ")"

    lines = [f"EXP_NAME={scalar(e.name)}", f"EXP_DESCRIPTION={scalar(e.description)}", f"EXP_MODEL={scalar(e.model)}",
             f"EXP_MODEL_LABEL={scalar(e.model_label)}", f"EXP_LATENT_DIM={scalar(e.latent_dim)}",
             f"EXP_PARAM={scalar(e.param)}", f"EXP_PARAM_LABEL={scalar(e.param_label)}",
             f"EXP_SAMPLES={scalar(e.samples)}", f"EXP_SUBSAMPLE={scalar(e.subsample)}", f"EXP_ITERS={scalar(e.iters)}",
             f"EXP_SOURCE_HZ={scalar(e.source_hz)}", f"EXP_RATE_HZ={scalar(e.rate_hz)}",
             f"EXP_LEARN_ARGS={array(e.learn_args())}", f"EXP_RATE_ARGS={array(e.rate_args())}",
             f"EXP_SKELETON={scalar(e.skeleton)}"]
    for key in FILE_LISTS:
        lines.append(f"EXP_{key.upper()}={array(getattr(e, key))}")
        lines.append(f"EXP_{key.upper()}_NAMES={scalar(e.names(key))}")
    return "\n".join(lines)


def check(with_data=False, manifest=MANIFEST):
    """Problems with the config: unknown keys, unresolvable experiments, files the manifest
    (tests/support/required_data.txt) does not list, and with `with_data` files missing."""
    problems = []
    try:
        config = load_config()
    except (OSError, ValueError) as err:
        return [f"{CONFIG}: {err}"]
    exps = config.get("experiments")
    if not isinstance(exps, dict) or not exps:
        return [f"{CONFIG}: no 'experiments' object"]
    try:
        with open(manifest) as f:
            listed = {l.strip() for l in f if l.strip() and not l.startswith("#")}
    except OSError as err:
        return [f"{manifest}: {err}"]
    data = default_data_root()
    for name, raw in exps.items():
        for k in sorted(set(raw) - KEYS):
            problems.append(f"{name}: unknown key '{k}'")
        try:
            e = Experiment(name, data, config)
        except (KeyError, ValueError) as err:
            problems.append(f"{name}: {err}")
            continue
        if not e.model:
            problems.append(f"{name}: no model")
        for key in FILE_LISTS:
            if not isinstance(e.settings.get(key, []), list):
                problems.append(f"{name}: '{key}' is not a list")
        for rel in e.relative_files():
            if rel not in listed:
                problems.append(f"{name}: {rel} is not listed in {os.path.relpath(manifest, ROOT)}")
            if with_data and not os.path.exists(e.path(rel)):
                problems.append(f"{name}: {e.path(rel)} not found")
    return problems


def main(argv):
    usage = "usage: experiments.py list | show NAME | shell NAME | learn-args NAME | check [--data]"
    if not argv:
        sys.exit(usage)
    mode, rest = argv[0], argv[1:]
    if mode == "list":
        for name in load_config()["experiments"]:
            print(f"{name}: {Experiment(name).description}")
    elif mode in ("show", "shell", "learn-args") and len(rest) == 1:
        try:
            e = Experiment(rest[0])
        except (KeyError, ValueError) as err:
            sys.exit(f"experiments.py: {err.args[0]}")
        if mode == "show":
            print(json.dumps(dict(e.settings, name=e.name, data=e.data, learn_args=e.learn_args(), rate_hz=e.rate_hz,
                                  **{k: getattr(e, k) for k in FILE_LISTS}, skeleton_path=e.skeleton), indent=2))
        elif mode == "shell":
            print(shell_assignments(e))
        else:
            print("\n".join(e.learn_args()))
    elif mode == "check" and rest in ([], ["--data"]):
        problems = check(with_data=rest == ["--data"])
        for p in problems:
            print(f"experiments.py check: {p}", file=sys.stderr)
        if problems:
            sys.exit(1)
        print(f"experiments.py check: {len(load_config()['experiments'])} experiments, every file listed in "
              f"{os.path.relpath(MANIFEST, ROOT)}" + (" and present" if rest else ""))
    else:
        sys.exit(usage)


if __name__ == "__main__":
    main(sys.argv[1:])
