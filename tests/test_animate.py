"""robodolphin animate: playable MP4 and GIF files of the swimming robot, and its bad options."""

import json
import math

import imageio.v2 as iio
import numpy as np
import pytest

import robodolphin as rd
from robodolphin import animate, body
from helpers import EXE, run_cli, run_ok
from test_sweep import THREE_LINKS


def read_back(path):
    """(frame count, (width, height)) of a movie file, read with imageio."""
    if str(path).endswith(".gif"):
        frames = iio.mimread(path)
        h, w = frames[0].shape[:2]
        return len(frames), (w, h)
    with iio.get_reader(path, format="FFMPEG") as r:
        return r.count_frames(), tuple(r.get_meta_data()["size"])


def expected_frames(cfg, periods, fps, speed=1.0, every=1):
    T = 1.0 / cfg["wave"]["f"]
    return max(1, round(periods * T * fps / (speed * every)))


@pytest.mark.parametrize("ext", ["mp4", "gif"])
@pytest.mark.parametrize("robot", ["default", "three_links"])
def test_animate_writes_a_playable_movie(tmp_path, ext, robot):
    sets = [] if robot == "default" else [a for s in THREE_LINKS for a in ("--set", s)]
    out = tmp_path / f"swim.{ext}"
    args = ["animate", *sets, "--periods", "1.5", "--fps", "12", "--size", "320x192", "--out", out,
            "--no-progress", "--json"]
    s = json.loads(run_ok(args).stdout)
    cfg = rd.load_config(overrides=sets[1::2])
    n = expected_frames(cfg, 1.5, 12)
    assert s["frames"] == n and s["size"] == [320, 192]
    assert read_back(out) == (n, (320, 192))


def test_speed_and_frame_every_set_the_frame_count(tmp_path):
    out = tmp_path / "slow.gif"
    s = json.loads(run_ok(["animate", "--steady", "--periods", "1", "--fps", "20", "--speed", "0.5",
                           "--frame-every", "2", "--size", "160x96", "--out", out, "--no-progress",
                           "--json"]).stdout)
    n = expected_frames(rd.load_config(), 1, 20, 0.5, 2)
    assert s["frames"] == n and s["fps"] == 10
    assert read_back(out) == (n, (160, 96))


def test_animate_a_saved_run(tmp_path):
    run_ok(["simulate", "--periods", "4", "--out", tmp_path / "run"])
    out = tmp_path / "saved.mp4"
    s = json.loads(run_ok(["animate", "--from", tmp_path / "run", "--periods", "2", "--fps", "10",
                           "--size", "256x144", "--out", out, "--no-progress", "--json"]).stdout)
    assert read_back(out) == (s["frames"], (256, 144))
    assert s["frames"] == expected_frames(rd.load_config(), 2, 10)


@pytest.mark.parametrize("args, named", [
    (["--fps", "0"], "--fps"),
    (["--speed", "-1"], "--speed"),
    (["--frame-every", "0"], "--frame-every"),
    (["--frame-every", "x"], "--frame-every"),
    (["--periods", "0"], "--periods"),
    (["--size", "300x7"], "--size"),
    (["--size", "big"], "--size"),
    (["--k-amp", "-1"], "--k-amp"),
    (["--set", "robot.height=[0.1]"], "robot.height"),
    (["--from", ".", "--k-amp", "1"], "--k-amp"),
    (["--from", "no-such-run"], "--from"),
])
def test_bad_options_exit_2_naming_the_option(tmp_path, args, named):
    p = run_cli(["animate", *args, "--out", tmp_path / "x.gif", "--no-progress"], cwd=tmp_path)
    assert p.returncode == 2, p.stderr
    assert named in p.stderr and "Traceback" not in p.stderr
    assert not (tmp_path / "x.gif").exists()


def test_a_bad_extension_exits_2(tmp_path):
    p = run_cli(["animate", "--out", tmp_path / "x.avi"])
    assert p.returncode == 2 and "--out" in p.stderr and "Traceback" not in p.stderr
    assert EXE.endswith("robodolphin")


def test_frame_times_and_the_clip_of_a_result():
    t = animate.frame_times(1.0, 0.5, fps=10, speed=1.0)
    np.testing.assert_allclose(t, 1.0 + 0.1 * np.arange(5))
    cfg = rd.load_config(overrides=["sim.periods=2"])
    res = rd.simulate(cfg)
    clip = animate.from_result(res, times=[0.1, 0.35])
    assert clip.chain.shape == (2, res.summary["links"] + 1, 2)
    assert set(np.unique(clip.branch)) <= {0, 1, 2}
    with pytest.raises(ValueError, match="outside the run"):
        animate.from_result(res, times=[0.0, 99.0])


def test_the_body_outline_has_the_configured_size():
    cfg = rd.load_config()
    res = rd.simulate(cfg, periods=1)
    g = body.Geometry.from_config(cfg, res.point_names)
    assert g.height == tuple(cfg["robot"]["height"])
    outline, foil = body.outline(res.positions[0][list(g.chain)], g)
    span = outline.max(axis=0) - outline.min(axis=0)
    assert math.isclose(span[0], sum(g.length[:-1]), rel_tol=0.05)
    assert g.height[0] * 0.9 < span[1] < g.height[0] * 1.3
    chord = np.linalg.norm(foil.max(axis=0) - foil.min(axis=0))
    assert chord == pytest.approx(g.length[-1], rel=0.05)
    three = rd.load_config(overrides=THREE_LINKS)
    assert body.link_heights(three) == pytest.approx([6.72e-2 / 0.36, 8.51e-3 / 0.20, 0.12 * 0.12])
