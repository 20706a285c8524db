"""examples/dask_track_many.py on a LocalCluster (issue 14): every sequence of a manifest tracked
as one Dask task, a failed one reported without stopping the others. Skipped when
dask.distributed (Debian: python3-distributed) is not installed."""
import importlib.util
import json
import pathlib

import pytest

distributed = pytest.importorskip("distributed")
pt = pytest.importorskip("priortrack")

EXAMPLE = pathlib.Path(__file__).resolve().parents[2] / "examples" / "dask_track_many.py"


def load_example():
    spec = importlib.util.spec_from_file_location("dask_track_many", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_dask_example_tracks_every_sequence_and_isolates_failures(cmu07, tmp_path):
    prior = pt.learn("bgpdm", [pt.load_motion(str(cmu07 / f)) for f in ("07_01.amc", "07_02.amc")], subsample=8,
                     iters=40)
    prior.save(str(tmp_path / "walk.model"))
    sequences = []
    for i, name in enumerate(("07_09", "07_10")):
        m = pt.load_motion(str(cmu07 / f"{name}.amc")).slice(0, 160)
        obs = pt.synth(m, joints="thesis9", noise_px=1.0, no_global_motion=True, subsample=8, seed=i + 1)
        obs.save(str(tmp_path / f"{name}.json"))
        sequences.append({"name": name, "obs": f"{name}.json", "prior": "walk.model", "out": f"out/{name}.bvh"})
    sequences.append({"name": "broken", "obs": "missing.json", "prior": "walk.model", "out": "out/broken.bvh"})
    manifest = tmp_path / "jobs.json"
    manifest.write_text(json.dumps({"sigma_e": 1.0, "sequences": sequences}))

    results = load_example().run(str(manifest), workers=2)

    by_name = {r["name"]: r for r in results}
    assert [r["name"] for r in results] == ["07_09", "07_10", "broken"]
    for name in ("07_09", "07_10"):
        assert by_name[name]["ok"], by_name[name]["error"]
        assert by_name[name]["frames"] == 20
        assert (tmp_path / "out" / f"{name}.bvh").is_file()
        report = json.loads((tmp_path / "out" / f"{name}.report.json").read_text())
        assert report["frames"] == 20
    assert not by_name["broken"]["ok"]
    assert "missing.json" in by_name["broken"]["error"]
