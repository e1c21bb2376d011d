"""An animated GIF of the sleigh moving along its path (matplotlib + Pillow, no ffmpeg).

Each frame draws, at true scale in the plane (m):

* the body: a hull in the body frame around the centre of mass ``(x, y)`` and the contact
  point, turned by the heading ``theta``;
* the knife edge: a thick segment along the heading at the contact point
  ``(x - b cos theta, y - b sin theta)`` (the point of the body whose velocity is along the
  heading: from (4)-(5), ``(x', y') + b omega (sin theta, -cos theta) = u (cos theta,
  sin theta)``);
* the rotor: a disc at the centre of mass with a spoke at the absolute angle
  ``theta + phi`` (``phi`` is the rotor's angle relative to the body, the plant's output
  ``phi``; ``-I_r phi'' = tau``, the paper's (7));
* the trail of the centre of mass up to the frame's time, the reference path (dashed) and
  the obstacles (discs) if given.

Frames are the samples nearest to ``max_frames`` equally spaced times over the run (all
samples if there are fewer), so a long run costs the same as a short one.  The rotor's
phase is shown as sampled at the frames' times (at Omega = 1 rad/s and 200 frames over
600 s it is not a smooth rotation: each frame is the true phase at its time).

Frames are drawn by blitting (the static layer once, then only the moving artists), the
clock by Pillow; the GIF is written by Pillow with one palette for all frames.

The file is written through :func:`harness.fileio.atomic_path` (a temporary beside it, then
renamed): an interrupted or failed write leaves no partial GIF.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from .errors import InputError
from .fileio import atomic_path

__all__ = ["write_sleigh_gif", "frame_indices", "MAX_ANIMATION_FRAMES"]

#: The cap on the number of frames of one GIF (memory: one palette image per frame).
MAX_ANIMATION_FRAMES = 2000

# The body's outline in the body frame, in units of b (X forward along the heading, Y to
# the left; the centre of mass at (0, 0), the contact point at (-1, 0)).
_HULL = np.array([(-1.35, -0.32), (0.3, -0.42), (0.62, 0.0), (0.3, 0.42), (-1.35, 0.32)])
_KNIFE_HALF_LENGTH = 0.42   # b
_ROTOR_RADIUS = 0.3         # b
_COLOURS = 64               # palette size of each frame


def frame_indices(time: np.ndarray, max_frames: int) -> np.ndarray:
    """The indices of the samples shown: for each of ``min(max_frames, len(time))`` equally
    spaced times over ``[time[0], time[-1]]``, the sample at or before it (strictly
    increasing, first and last sample included)."""
    n = len(time)
    count = min(max_frames, n)
    if count == n:
        return np.arange(n)
    targets = np.linspace(time[0], time[-1], count)
    index = np.searchsorted(time, targets, side="right") - 1
    index = np.clip(index, 0, n - 1)
    index[-1] = n - 1
    # equal indices (uneven sampling) are spread to keep the frame count
    for i in range(1, count):
        if index[i] <= index[i - 1]:
            index[i] = index[i - 1] + 1
    for i in range(count - 2, -1, -1):
        if index[i] >= index[i + 1]:
            index[i] = index[i + 1] - 1
    return index


def _array(name: str, value: Sequence[float] | np.ndarray, size: int | None) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.ndim != 1 or array.size == 0:
        raise InputError(f"write_sleigh_gif: {name} must be a non-empty 1-D array, got shape "
                         f"{array.shape}")
    if size is not None and array.size != size:
        raise InputError(f"write_sleigh_gif: {name} has {array.size} samples, time has {size}")
    if not np.all(np.isfinite(array)):
        raise InputError(f"write_sleigh_gif: {name} holds a non-finite value")
    return array


def _obstacles(obstacles: Iterable[Sequence[float]]) -> list[tuple[float, float, float]]:
    discs = []
    for i, disc in enumerate(obstacles):
        values = tuple(float(v) for v in disc)
        if len(values) != 3 or not all(math.isfinite(v) for v in values) or values[2] <= 0.0:
            raise InputError(f"write_sleigh_gif: obstacle {i} must be (x, y, r > 0), got {disc!r}")
        discs.append(values)
    return discs


def _rotate(points: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return points @ np.array([[c, s], [-s, c]])


def write_sleigh_gif(path: str | Path, time, x, y, theta, rotor_angle, *, b: float = 1.0,
                     reference_path=None, obstacles: Iterable[Sequence[float]] = (),
                     fps: float = 20.0, max_frames: int = 200, title: str | None = None,
                     figsize: tuple[float, float] = (6.0, 6.0), dpi: int = 80,
                     body_scale: float | None = None) -> Path:
    """Write the animated GIF of the sleigh to ``path`` (atomically); returns ``path``.

    Args:
        time: sample times [s], increasing.
        x, y: the centre of mass [m]; theta: the heading [rad]; rotor_angle: the rotor's
            angle relative to the body ``phi`` [rad] (all sampled at ``time``).
        b: the distance from the knife edge to the centre of mass [m] (the body's scale).
        reference_path: optional ``(N, 2)`` points [m] drawn dashed (a planned or reference
            path).
        obstacles: discs ``(x, y, r)`` [m].
        fps: frames per second of the GIF (each frame lasts ``round(1000/fps)`` ms; GIF
            stores it in hundredths of a second).
        max_frames: at most this many frames (see :func:`frame_indices`).
        figsize, dpi: the image is ``figsize * dpi`` pixels.
        body_scale: the body (hull, knife edge, rotor, and the contact point's distance
            ``b`` from the centre of mass) is drawn this many times its true size; None:
            true size, or magnified so that its length is 1/12 of the view if it would be
            smaller (shown in the frame as "body x k").

    Raises:
        InputError: arrays of other lengths or non-finite values, time not increasing,
            ``fps``/``max_frames``/``b`` out of range, a malformed obstacle.
    """
    t = _array("time", time, None)
    n = t.size
    xs, ys, th, phi = (_array(name, v, n) for name, v in
                       (("x", x), ("y", y), ("theta", theta), ("rotor_angle", rotor_angle)))
    if n > 1 and not np.all(np.diff(t) > 0.0):
        raise InputError("write_sleigh_gif: time must increase")
    if isinstance(max_frames, bool) or not isinstance(max_frames, (int, np.integer)) \
            or not 1 <= max_frames <= MAX_ANIMATION_FRAMES:
        raise InputError(f"write_sleigh_gif: max_frames must be an integer in "
                         f"[1, {MAX_ANIMATION_FRAMES}], got {max_frames!r}")
    if not (isinstance(fps, (int, float)) and math.isfinite(fps) and 0.5 <= fps <= 100.0):
        raise InputError(f"write_sleigh_gif: fps must be in [0.5, 100], got {fps!r}")
    if not (math.isfinite(b) and b > 0.0):
        raise InputError(f"write_sleigh_gif: b must be > 0, got {b!r}")
    if body_scale is not None and not (math.isfinite(body_scale) and body_scale > 0.0):
        raise InputError(f"write_sleigh_gif: body_scale must be > 0, got {body_scale!r}")
    discs = _obstacles(obstacles)
    reference = None
    if reference_path is not None:
        reference = np.asarray(reference_path, dtype=float)
        if reference.ndim != 2 or reference.shape[1] != 2 or not np.all(np.isfinite(reference)):
            raise InputError(f"write_sleigh_gif: reference_path must be finite (N, 2) points, got "
                             f"shape {reference.shape}")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from PIL import Image, ImageDraw, ImageFont
    from matplotlib.patches import Circle, Polygon

    frames = frame_indices(t, max_frames)
    # the view: everything drawn, plus the body's size
    xs_all = [xs.min(), xs.max()]
    ys_all = [ys.min(), ys.max()]
    if reference is not None and reference.size:
        xs_all += [reference[:, 0].min(), reference[:, 0].max()]
        ys_all += [reference[:, 1].min(), reference[:, 1].max()]
    for cx, cy, r in discs:
        xs_all += [cx - r, cx + r]
        ys_all += [cy - r, cy + r]
    extent = max(max(xs_all) - min(xs_all), max(ys_all) - min(ys_all))
    body_length = float(_HULL[:, 0].max() - _HULL[:, 0].min()) * b
    if body_scale is None:
        body_scale = max(1.0, round(extent / (12.0 * body_length), 1))
    size = b * body_scale   # the drawn b
    margin = 2.0 * size
    x0, x1 = min(xs_all) - margin, max(xs_all) + margin
    y0, y1 = min(ys_all) - margin, max(ys_all) + margin
    half = 0.5 * max(x1 - x0, y1 - y0)
    xc, yc = 0.5 * (x0 + x1), 0.5 * (y0 + y1)

    fig, ax = plt.subplots(figsize=figsize, dpi=dpi)
    try:
        ax.set(xlim=(xc - half, xc + half), ylim=(yc - half, yc + half), aspect="equal",
               xlabel="x (m)", ylabel="y (m)")
        for cx, cy, r in discs:
            ax.add_patch(Circle((cx, cy), r, facecolor="0.75", edgecolor="0.35", lw=1))
        if reference is not None and reference.size:
            ax.plot(reference[:, 0], reference[:, 1], "--", color="tab:green", lw=1,
                    label="reference")
        trail, = ax.plot([], [], lw=0.8, color="tab:blue", label="centre of mass")
        body = Polygon(np.zeros((len(_HULL), 2)), closed=True, facecolor="tab:orange",
                       edgecolor="0.2", alpha=0.85, lw=1, zorder=3)
        ax.add_patch(body)
        knife, = ax.plot([], [], lw=3.5, color="black", solid_capstyle="butt", zorder=4)
        rotor = Circle((0.0, 0.0), _ROTOR_RADIUS * size, facecolor="white", edgecolor="0.2",
                       lw=1, zorder=4)
        ax.add_patch(rotor)
        spoke, = ax.plot([], [], lw=1.5, color="tab:red", zorder=5)
        ax.set_title(title if title is not None else "sleigh")
        if reference is not None:
            ax.legend(loc="upper left", fontsize=8)
        fig.tight_layout()
        hull = _HULL * size
        scale_note = "" if body_scale == 1.0 else f"   (body x {body_scale:g})"
        # Blitting: the static layer (axes, ticks, obstacles, reference, title) is drawn
        # once; each frame restores it and draws only the moving artists.
        moving = (trail, body, knife, rotor, spoke)
        for artist in moving:
            artist.set_animated(True)
        canvas = fig.canvas
        canvas.draw()
        background = canvas.copy_from_bbox(fig.bbox)
        width, height = canvas.get_width_height()
        # the clock, drawn by Pillow in the axes' lower right corner (matplotlib's text
        # layout was a third of each frame's cost)
        box = ax.get_window_extent()
        corner = (box.x1 - 0.02 * box.width, height - box.y0 - 0.02 * box.height)
        font = ImageFont.load_default(size=max(8, round(9 * dpi / 72)))

        def render(i: int) -> Image.Image:
            angle = float(th[i])
            centre = np.array([xs[i], ys[i]])
            direction = np.array([math.cos(angle), math.sin(angle)])
            contact = centre - size * direction
            trail.set_data(xs[:i + 1], ys[:i + 1])
            body.set_xy(_rotate(hull, angle) + centre)
            ends = np.array([contact - _KNIFE_HALF_LENGTH * size * direction,
                             contact + _KNIFE_HALF_LENGTH * size * direction])
            knife.set_data(ends[:, 0], ends[:, 1])
            rotor.center = (float(xs[i]), float(ys[i]))
            spin = angle + float(phi[i])
            tip = centre + _ROTOR_RADIUS * size * np.array([math.cos(spin), math.sin(spin)])
            spoke.set_data([xs[i], tip[0]], [ys[i], tip[1]])
            canvas.restore_region(background)
            for artist in moving:
                ax.draw_artist(artist)
            image = Image.frombuffer("RGBA", (width, height), canvas.buffer_rgba(), "raw",
                                     "RGBA", 0, 1).convert("RGB")
            ImageDraw.Draw(image).text(corner, f"t = {t[i]:.1f} s{scale_note}", fill=(0, 0, 0),
                                       font=font, anchor="rd")
            return image

        # One palette for every frame, from the last frame (the whole trail drawn): the
        # colours are the same throughout, and mapping to a given palette is fast.
        palette = render(int(frames[-1])).quantize(colors=_COLOURS,
                                                   method=Image.Quantize.FASTOCTREE)
        images = [render(i).quantize(palette=palette, dither=Image.Dither.NONE)
                  for i in frames.tolist()]
        with atomic_path(path) as temporary:
            # the temporary's suffix is .tmp: the format is named
            images[0].save(temporary, format="GIF", save_all=True, append_images=images[1:],
                           duration=int(round(1000.0 / fps)), loop=0)
    finally:
        plt.close(fig)
    return Path(path)
