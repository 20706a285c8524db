"""CLI additions of issue 13: `info` on a model file, `--version`, learn progress (ETA, only on
a terminal or with --progress, never with --quiet), `view` errors."""
import json

import pytest


@pytest.fixture(scope="module")
def model(cmu07, tmp_path_factory, cli):
    import subprocess
    path = tmp_path_factory.mktemp("cli") / "walk.model"
    r = subprocess.run([cli, "learn", "--model", "bgpdm", "--subsample", "8", "--iters", "20", "--progress",
                        "--out", str(path), str(cmu07 / "07_01.amc")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return path, r


def test_learn_progress_with_eta_only_when_asked(model, run_cli, cmu07, tmp_path):
    _, forced = model
    lines = [l for l in forced.stderr.splitlines() if l.startswith("learn: iteration ")]
    assert lines and all("ETA" in l and "/20" in l for l in lines), forced.stderr
    quiet = run_cli("learn", "--model", "bgpdm", "--subsample", "8", "--iters", "5", "--progress", "--quiet",
                    "--out", tmp_path / "q.model", cmu07 / "07_01.amc")
    assert quiet.stderr == "", "--quiet wins over --progress: " + quiet.stderr


def test_info_on_a_model_file(model, run_cli, cmu07):
    path, _ = model
    j = json.loads(run_cli("info", path, "--json").stdout)
    assert j["model_type"] == "bgpdm" and j["latent_dim"] == 3
    assert j["N"] == sum(j["sequence_lengths"]) == 40, j["sequence_lengths"]  # 316 frames / 8
    assert j["training_files"] == [str(cmu07 / "07_01.amc")]
    assert j["D"] == j["pose_layout"]["entries"] and j["learning"]["subsample"] == 8
    text = run_cli("info", path).stdout
    assert "model type:   bgpdm" in text and "latent dimension d = 3" in text
    # Motion files are still described as motions.
    assert json.loads(run_cli("info", cmu07 / "07_01.amc", "--json").stdout)["frames"] == 316


def test_version(run_cli):
    assert run_cli("--version").stdout.strip().startswith("priortrack 0.1.0")


def test_view_errors_name_what_is_missing(run_cli, tmp_path, model):
    r = run_cli("view", "--out", tmp_path / "v.html", check=False)
    assert r.returncode != 0 and "expected --motion" in r.stderr, r.stderr
    r = run_cli("view", "--motion", tmp_path / "missing.bvh", "--out", tmp_path / "v.html", check=False)
    assert r.returncode != 0 and "missing.bvh" in r.stderr, r.stderr
    assert not (tmp_path / "v.html").exists(), "nothing written on error"


def test_view_links_the_video_relative_to_the_page(run_cli, tmp_path, fixtures):
    motion = fixtures / "bvh" / "cmu_motionbuilder_style.bvh"
    obs = tmp_path / "obs.json"
    run_cli("synth", "--mocap", motion, "--joints", "thesis9", "--out", obs)
    (tmp_path / "media").mkdir()
    video = tmp_path / "media" / "clip.mp4"
    video.write_bytes(b"\0")
    page = tmp_path / "pages" / "view.html"
    page.parent.mkdir()
    r = run_cli("view", "--motion", motion, "--video", video, "--out", page, check=False)
    assert r.returncode != 0 and "--video needs --obs" in r.stderr, r.stderr
    run_cli("view", "--motion", motion, "--obs", obs, "--video", video, "--out", page)
    html = page.read_text()
    assert '"video":"../media/clip.mp4"' in html, "the page links the video relative to itself"
    assert '"observations":' in html and '"camera":' in html


def test_track_writes_a_viewer_page_beside_the_bvh(model, run_cli, cmu07, tmp_path):
    path, _ = model
    obs = tmp_path / "obs.json"
    run_cli("synth", "--mocap", str(cmu07 / "07_11.amc") + ":0:120", "--joints", "thesis9", "--noise-px", "1",
            "--no-global-motion", "--subsample", "4", "--out", obs)
    out = tmp_path / "run1.bvh"
    r = run_cli("track", "--prior", path, "--obs", obs, "--sigma-e", "1", "--fixed-proportions", "--out", out)
    page = tmp_path / "run1.view.html"
    assert page.is_file(), "track writes RESULT.view.html beside the BVH:\n" + r.stderr
    assert str(page) in r.stderr, "and says so: " + r.stderr
    html = page.read_text()
    assert '"label":"run1.bvh"' in html and '"observations":' in html, "the tracked motion and its observations"
    assert '"latent":' in html and '"tracked":' in html, "the prior's latent space and the tracked path"
    # --view chooses the page, --no-view writes none.
    other = tmp_path / "pages" / "mine.html"
    other.parent.mkdir()
    run_cli("track", "--prior", path, "--obs", obs, "--sigma-e", "1", "--fixed-proportions", "--out", tmp_path / "run2.bvh",
            "--view", other, "--quiet")
    assert other.is_file() and not (tmp_path / "run2.view.html").exists()
    run_cli("track", "--prior", path, "--obs", obs, "--sigma-e", "1", "--fixed-proportions", "--out", tmp_path / "run3.bvh",
            "--no-view", "--quiet")
    assert (tmp_path / "run3.bvh").is_file() and not (tmp_path / "run3.view.html").exists()
