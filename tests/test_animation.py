"""The animated GIF of the sleigh (harness.animation): it decodes with Pillow, has the frames
and size asked for, draws the knife edge behind the centre of mass along the heading and the
rotor's spoke at theta + phi, leaves no temporary; and ``sleigh run --animate`` writes
NAME.gif with the other outputs, listed in index.html, never over an earlier run without
``--overwrite``."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from harness.animation import frame_indices, write_sleigh_gif
from harness.errors import InputError
from helpers.processes import environment, sleigh
from helpers.scenario_texts import replaced, scenario


def _frames(path: Path) -> list[np.ndarray]:
    with Image.open(path) as image:
        assert image.format == "GIF"
        frames = []
        for k in range(image.n_frames):
            image.seek(k)
            frames.append(np.asarray(image.convert("RGB")).astype(int))
    return frames


def _no_temporaries(folder: Path) -> None:
    assert [p.name for p in folder.iterdir() if p.name.endswith(".tmp")] == []


def test_frames_size_and_no_temporaries(tmp_path):
    time = np.linspace(0.0, 600.0, 12001)      # a 600 s run at 0.05 s
    x, y = 0.2 * time * np.cos(time / 300.0), 0.2 * time * np.sin(time / 300.0)
    theta = time / 300.0 + 0.3 * np.sin(time)
    phi = -2.0 * np.cos(time)
    path = tmp_path / "run.gif"
    written = write_sleigh_gif(path, time, x, y, theta, phi, max_frames=40, fps=10,
                               obstacles=[(20.0, 20.0, 3.0)], reference_path=np.c_[x, y],
                               figsize=(4.0, 3.0), dpi=50)
    assert written == path
    frames = _frames(path)
    assert len(frames) == 40
    assert frames[0].shape == (150, 200, 3)
    with Image.open(path) as image:
        assert image.info["duration"] == 100
    _no_temporaries(tmp_path)
    # fewer samples than max_frames: one frame per sample
    write_sleigh_gif(path, time[:7], x[:7], y[:7], theta[:7], phi[:7], max_frames=200,
                     figsize=(4.0, 3.0), dpi=50)
    assert len(_frames(path)) == 7


def test_frame_indices_cover_the_run_evenly():
    time = np.linspace(0.0, 600.0, 12001)
    index = frame_indices(time, 200)
    assert index.size == 200 and index[0] == 0 and index[-1] == 12000
    assert np.all(np.diff(index) > 0)
    assert np.max(np.abs(time[index] - np.linspace(0.0, 600.0, 200))) <= 0.05
    uneven = np.array([0.0, 0.001, 0.002, 10.0])
    assert frame_indices(uneven, 3).tolist() == [0, 2, 3]


def _centroid(frame: np.ndarray, colour: tuple[int, int, int], tolerance: int = 40,
              near: tuple[np.ndarray, float] | None = None):
    """The mean (column, row) of the pixels of ``colour`` (within ``near = (centre,
    radius)`` in pixels if given)."""
    mask = np.all(np.abs(frame - np.array(colour)) <= tolerance, axis=2)
    if near is not None:
        rows, columns = np.indices(mask.shape)
        mask &= np.hypot(columns - near[0][0], rows - near[0][1]) <= near[1]
    assert mask.sum() >= 3, f"no pixels of colour {colour}"
    rows, columns = np.nonzero(mask)
    return columns.mean(), rows.mean()     # image x to the right, image y downwards


def _angle_between(a: np.ndarray, b: np.ndarray) -> float:
    return abs(math.atan2(a[0] * b[1] - a[1] * b[0], float(np.dot(a, b))))


@pytest.mark.parametrize("heading", [0.0, 2.0, math.pi, -1.2])
def test_knife_edge_is_behind_the_centre_of_mass_and_spoke_at_theta_plus_phi(tmp_path, heading):
    # Two frames of the same pose, the rotor's phase phi and phi + pi.
    phi = 0.7
    path = tmp_path / "pose.gif"
    write_sleigh_gif(path, [0.0, 1.0], [3.0, 3.0], [-2.0, -2.0], [heading, heading],
                     [phi, phi + math.pi], b=1.0, body_scale=1.0, figsize=(4.0, 4.0), dpi=80)
    first, second = _frames(path)
    red_first = np.array(_centroid(first, (214, 39, 40)))      # tab:red, the spoke
    red_second = np.array(_centroid(second, (214, 39, 40)))
    centre = 0.5 * (red_first + red_second)     # the centre of mass
    b_pixels = np.linalg.norm(red_first - red_second) / 0.3   # the spoke is 0.3 b long
    # black near the body (not the axes' frame and labels, 2 b away)
    knife = np.array(_centroid(first, (0, 0, 0), tolerance=30, near=(centre, 1.6 * b_pixels)))
    # image coordinates: +y is down, so a plane direction (c, s) is (c, -s)
    def image(angle: float) -> np.ndarray:
        return np.array([math.cos(angle), -math.sin(angle)])
    # the spoke's midpoints differ by the spoke's length along theta + phi
    assert _angle_between(red_first - red_second, image(heading + phi)) < math.radians(6)
    # the knife edge is b behind the centre of mass, along the heading
    assert _angle_between(centre - knife, image(heading)) < math.radians(4)
    assert np.linalg.norm(centre - knife) == pytest.approx(b_pixels, rel=0.1)


def test_bad_input_is_one_line(tmp_path):
    with pytest.raises(InputError, match="theta has 2 samples, time has 3"):
        write_sleigh_gif(tmp_path / "a.gif", [0, 1, 2], [0, 0, 0], [0, 0, 0], [0, 0], [0, 0, 0])
    with pytest.raises(InputError, match="max_frames"):
        write_sleigh_gif(tmp_path / "a.gif", [0], [0], [0], [0], [0], max_frames=0)
    with pytest.raises(InputError, match="time must increase"):
        write_sleigh_gif(tmp_path / "a.gif", [0, 0], [0, 0], [0, 0], [0, 0], [0, 0])
    assert list(tmp_path.iterdir()) == []


def test_run_animate_writes_the_gif_with_the_outputs(tmp_path):
    # 7 s at 0.1 s: 71 samples, so 71 frames (fewer than the 200 of the cap).
    text = replaced("step = 0.05", "step = 0.1", scenario("anim", 7.0))
    toml = tmp_path / "anim.toml"
    toml.write_text(replaced("reference = [[0.0, 0.0], [10.0, 1.0]]",
                             "reference = [[0.0, 0.0], [3.0, 1.0]]", text))
    out = tmp_path / "out"
    env = environment(tmp_path)
    done = sleigh("run", str(toml), "--out", str(out), "--json", "--animate", cwd=tmp_path, env=env)
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in out.iterdir()) == ["anim.csv", "anim.gif", "anim.json",
                                                     "anim.png", "index.html"]
    frames = _frames(out / "anim.gif")
    assert len(frames) == 71
    assert frames[0].shape == (480, 480, 3)
    index = (out / "index.html").read_text()
    assert 'href="anim.gif"' in index and 'src="anim.gif"' in index
    assert json.loads(done.stdout)["name"] == "anim"
    _no_temporaries(out)
    # an earlier GIF is not replaced without --overwrite, nor removed
    gif = (out / "anim.gif").read_bytes()
    for suffix in (".csv", ".png", ".json"):
        (out / f"anim{suffix}").unlink()
    again = sleigh("run", str(toml), "--out", str(out), "--animate", cwd=tmp_path, env=env)
    assert again.returncode == 2
    assert again.stderr.strip().splitlines()[-1].endswith(
        "anim.gif exists (an earlier run of scenario 'anim'); pass --overwrite to replace it")
    assert (out / "anim.gif").read_bytes() == gif
    # --overwrite without --animate: the GIF of the replaced run goes, the index drops it
    plain = sleigh("run", str(toml), "--out", str(out), "--overwrite", cwd=tmp_path, env=env)
    assert plain.returncode == 0, plain.stderr
    assert sorted(p.name for p in out.iterdir()) == ["anim.csv", "anim.json", "anim.png",
                                                     "index.html"]
    assert "anim.gif" not in (out / "index.html").read_text()
