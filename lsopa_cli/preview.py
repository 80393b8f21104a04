"""Animated stick-figure previews of a motion (matplotlib, the optional `plot` extra; Agg backend).

:func:`render_preview` writes a ``.gif`` (matplotlib's PillowWriter) or an ``.mp4`` (FFMpegWriter,
when ffmpeg is on PATH) with two panels: the figure from the side and from above, the ground
drawn, the transition frames in red and the other frames in blue, feet in ground contact marked
with a dot, the frame number and time in the title, and a timeline under the panels.
:func:`preview_strip` draws N evenly spaced frames side by side into one PNG (for a README);
:func:`preview_bvh` does either for a BVH file.

Conventions (those of :mod:`lsopa_cli.skeleton`): global joint positions [F, J, 3] in cm, +Y up.
The view is chosen from the clip: the side view looks across the root's overall direction of
travel (first to last frame; the main axis of the root's path if it ends where it started; +Z,
the CMU facing direction, for a clip that stays put), so the figure moves left to right in both
panels; the top view is seen from above with the same left-right axis. Both panels use the same
scale and follow the root, over a grid fixed in the world (50 cm squares), so sliding feet show.
:func:`preview_bvh` draws the ground at the clips' contact level (:func:`contact_level`: where
the feet stand while planted, next to the transition), not at the file's lowest foot point, so a
foot that sinks through the floor shows.

What is shown: given a transition, :func:`preview_bvh` shows its frames and ``MARGIN_S`` of the
clips each side (:func:`shown_span`), the strip's panels and the animation's frames all inside
that span; ``whole=True`` (``lsopa preview --all``) shows the whole file.

Playback: the animation plays in real time at ``fps / stride`` frames per second, where
``stride = max(ceil(fps / max_fps), ceil(F / max_frames))`` (see :func:`subsample_stride`) and
frames ``0, stride, 2 * stride, ...`` are drawn. GIF frame delays are stored in 1/100 s, so a
GIF's timing is that rate rounded to the nearest 10 ms per frame. Outputs are written to a temp
file next to the target and renamed over it, so a failure never leaves a half-written file.
"""

from __future__ import annotations

import contextlib
import math
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import InputError
from .fileio import atomic_path
from .body import contact_ground, detect_point_contacts, legs, motion_foot_points_cm

DEFAULT_MAX_FPS = 30.0
DEFAULT_MAX_FRAMES = 240
GRID_CM = 50.0
HEADER_PX = 60             # the animation's header above its panels: file and note, frame, titles
MARGIN_S = 0.5             # clip shown each side of a transition: about a step, to see the motion
                           # going in and coming out, short enough that the transition fills the view
LEVEL_S = 1.0              # the clips' frames next to a transition whose contacts set the ground
                           # (a second: a few steps, near enough that the clips stand on it there)

COLOR = "#3b6ea8"          # frames outside the transition
TRANSITION_COLOR = "#d62728"
CONTACT_COLOR = "#111111"
GROUND_COLOR = "#8c6d46"


@dataclass
class PreviewInfo:
    """What :func:`render_preview` wrote: the file, the source frames drawn, the stride between
    them and the playback rate (frames per second of the file)."""
    path: Path
    frames: list[int]
    stride: int
    fps: float


def subsample_stride(n_frames: int, fps: float, max_fps: float = DEFAULT_MAX_FPS,
                     max_frames: int = DEFAULT_MAX_FRAMES) -> int:
    """Every how many source frames one is drawn: the smallest whole stride that keeps the
    playback rate ``fps / stride`` at most `max_fps` and the number of frames drawn,
    ``ceil(n_frames / stride)``, at most `max_frames`."""
    if not fps > 0 or not max_fps > 0 or max_frames < 1:
        raise InputError(f"preview: fps, max_fps and max_frames must be positive "
                         f"(got {fps}, {max_fps}, {max_frames})")
    # 1e-9: a rate that is an exact multiple (120 / 30) must not round up to the next stride
    return max(1, math.ceil(fps / max_fps - 1e-9), math.ceil(n_frames / max_frames))


def shown_span(n_frames: int, fps: float, transition: tuple[int, int] | None,
               margin_s: float = MARGIN_S) -> tuple[int, int]:
    """The frames ``[start, end)`` a preview shows: the transition and `margin_s` seconds of the
    clips each side (within the file), or the whole file when there is no transition."""
    if transition is None:
        return 0, n_frames
    margin = int(round(margin_s * fps))
    return max(0, transition[0] - margin), min(n_frames, transition[1] + margin)


def contact_level(points_cm: np.ndarray, fps: float, transition: tuple[int, int] | None = None,
                  level_s: float = LEVEL_S) -> float:
    """The height (cm) the clips' feet stand at while in contact, from foot points [F, n_legs, 2,
    3] (:func:`lsopa_cli.body.contact_ground`: the median height of the lowest contacting point).
    With a transition, only the clips' frames within `level_s` of it count, A's last and B's
    first (the mean of the two levels where both are there), so the transition's own feet, which
    may sink or float, do not set the ground they are seen against."""
    if transition is None or len(points_cm) <= transition[1] - transition[0]:
        return contact_ground(points_cm, fps).level_cm
    n = max(1, int(round(level_s * fps)))
    s, e = transition
    sides = [points_cm[max(0, s - n):s], points_cm[e:e + n]]
    return float(np.mean([contact_ground(side, fps).level_cm for side in sides if len(side)]))


# ---------------------------------------------------------------------------------------------
# Geometry shared by the animation and the strip


@dataclass
class _View:
    u: np.ndarray          # [3] horizontal screen axis of both panels (the direction of travel)
    w: np.ndarray          # [3] vertical screen axis of the top view (Y x u: seen from above)
    ground: float          # ground height, cm
    size: float            # side of the square window shown in each panel, cm

    def side(self, p: np.ndarray) -> np.ndarray:
        return np.stack([p @ self.u, p[..., 1]], axis=-1)

    def top(self, p: np.ndarray) -> np.ndarray:
        return np.stack([p @ self.u, p @ self.w], axis=-1)


def _travel_axis(root: np.ndarray) -> np.ndarray:
    planar = root[:, [0, 2]]
    d = planar[-1] - planar[0]
    if np.linalg.norm(d) < 10.0:                          # came back (or never left)
        centred = planar - planar.mean(axis=0)
        _, s, vt = np.linalg.svd(centred, full_matrices=False)
        d = vt[0] if len(s) and s[0] / math.sqrt(len(planar)) > 5.0 else np.array([0.0, 1.0])
        if d @ (planar[-1] - planar[0]) < 0:
            d = -d
    d = d / np.linalg.norm(d)
    return np.array([d[0], 0.0, d[1]])


def _view(names, positions: np.ndarray, contact_joints, ground_cm) -> _View:
    from .evaluation.metrics import foot_joints   # numpy only; kept local to keep imports light
    u = _travel_axis(positions[:, 0])
    w = np.array([u[2], 0.0, -u[0]])                      # Y x u
    if ground_cm is None:
        feet = foot_joints(list(names)) or list(contact_joints or []) or list(range(positions.shape[1]))
        ground_cm = float(positions[:, feet, 1].min())
    height = float(positions[..., 1].max() - ground_cm)
    spread = float(np.abs((positions - positions[:, :1])[..., [0, 2]]).max()) * 2
    return _View(u, w, float(ground_cm), max(1.35 * height, 1.15 * spread, 50.0))


def _segments(parents) -> list[tuple[int, int]]:
    return [(int(p), j) for j, p in enumerate(parents) if p >= 0]


def _check(names, parents, positions, fps, transition, contacts, contact_joints):
    positions = np.asarray(positions, dtype=float)
    if positions.ndim != 3 or positions.shape[2] != 3 or len(positions) == 0:
        raise ValueError(f"positions must be [F, J, 3] with F >= 1, got {positions.shape}")
    n_frames, n_joints = positions.shape[:2]
    if len(names) != n_joints or len(parents) != n_joints:
        raise ValueError(f"{len(names)} names and {len(parents)} parents for {n_joints} joints")
    if not np.isfinite(positions).all():
        raise InputError("preview: the motion has non-finite joint positions")
    if fps is not None and not fps > 0:
        raise InputError(f"preview: fps must be positive, got {fps}")
    if transition is not None:
        start, end = int(transition[0]), int(transition[1])
        if not 0 <= start <= end <= n_frames:
            raise InputError(f"preview: transition {start}:{end} is not within the clip's "
                             f"{n_frames} frames (start <= end, end exclusive)")
        transition = (start, end)
    if contacts is not None:
        contacts = np.asarray(contacts, dtype=bool)
        if contact_joints is None:
            raise ValueError("contacts given without contact_joints (their joint indices)")
        contact_joints = [int(j) for j in contact_joints]
        if contacts.shape != (n_frames, len(contact_joints)):
            raise ValueError(f"contacts must be [F, n] = {(n_frames, len(contact_joints))}, "
                             f"got {contacts.shape}")
        if any(not 0 <= j < n_joints for j in contact_joints):
            raise ValueError(f"contact_joints {contact_joints} out of range for {n_joints} joints")
    return positions, transition, contacts, contact_joints


def _span(span, n_frames: int) -> tuple[int, int]:
    if span is None:
        return 0, n_frames
    first, last = int(span[0]), int(span[1])
    if not 0 <= first < last <= n_frames:
        raise InputError(f"preview: frames {first}:{last} are not within the clip's {n_frames} frames")
    return first, last


def _in_transition(f: int, transition) -> bool:
    return transition is not None and transition[0] <= f < transition[1]


def _style_panel(ax, view: _View, kind: str):
    """Grid fixed in the world, no tick labels; the ground line and soil in the side view."""
    from matplotlib.ticker import MultipleLocator
    grid = GRID_CM if view.size < 20 * GRID_CM else 4 * GRID_CM
    ax.xaxis.set_major_locator(MultipleLocator(grid))
    ax.yaxis.set_major_locator(MultipleLocator(grid))
    ax.tick_params(labelbottom=False, labelleft=False, length=0)
    ax.grid(True, color="#d9d9d9", lw=0.6, zorder=0)
    ax.set_aspect("equal")
    ax.set_autoscale_on(False)
    if kind == "side":
        ax.grid(False, axis="y")
        ax.axhline(view.ground, color=GROUND_COLOR, lw=1.5, zorder=1)
        ax.axhspan(view.ground - 10 * view.size, view.ground, color="#efe6d8", zorder=0)
        ax.set_ylim(view.ground - 0.08 * view.size, view.ground + 0.92 * view.size)
    else:
        ax.set_facecolor("#f7f3ec")


def _frame_title(f: int, n_frames: int, fps: float | None, transition) -> str:
    text = f"frame {f} / {n_frames - 1}"
    if fps:
        text += f"   t = {f / fps:.2f} s"
    if _in_transition(f, transition):
        text += "   (transition)"
    return text


# ---------------------------------------------------------------------------------------------
# Output files


@contextlib.contextmanager
def _atomic_output(path: Path):
    """A temp path with the target's suffix (writers pick the format by it), renamed over the
    target on success and removed on failure."""
    if not path.parent.is_dir():
        raise InputError("output directory does not exist", str(path.parent))
    with atomic_path(path, suffix=path.suffix) as tmp:
        yield tmp


def _writer(path: Path, fps: float):
    from matplotlib import animation
    suffix = path.suffix.lower()
    if suffix == ".gif":
        return animation.PillowWriter(fps=fps)
    if suffix == ".mp4":
        if shutil.which("ffmpeg") is None or not animation.writers.is_available("ffmpeg"):
            raise InputError("writing .mp4 needs ffmpeg on PATH (not found); write a .gif instead",
                             str(path))
        # yuv420p: playable everywhere (the frame size is kept even for it)
        return animation.FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])
    kind = repr(path.suffix) if path.suffix else "(no extension)"
    raise InputError(f"preview: unsupported output type {kind}: use .gif or .mp4 "
                     f"(or .png for a strip)", str(path))


# ---------------------------------------------------------------------------------------------
# The animation


def render_preview(names, parents, positions_cm: np.ndarray, fps: float, out_path,
                   transition: tuple[int, int] | None = None, contacts: np.ndarray | None = None,
                   contact_joints: list[int] | None = None, max_frames: int = DEFAULT_MAX_FRAMES,
                   max_fps: float = DEFAULT_MAX_FPS, ground_cm: float | None = None,
                   title: str | None = None, width_px: int = 720,
                   span: tuple[int, int] | None = None) -> PreviewInfo:
    """Write an animated two-panel stick figure of `positions_cm` [F, J, 3] to `out_path`.

    ``.gif`` (PillowWriter) or ``.mp4`` (FFMpegWriter; InputError if ffmpeg is missing). Frames
    ``range(0, F, stride)`` are drawn, ``stride = subsample_stride(F, fps, max_fps, max_frames)``,
    and the file plays at ``fps / stride`` (real time). `transition` = ``(start, end)`` marks the
    source frames ``start <= f < end`` (a half-open range, like a slice) in red. `contacts` [F, n]
    bool with `contact_joints` (the n joint indices it refers to) puts a dot on each foot joint in
    contact. `ground_cm` overrides the ground height (default: the lowest foot point over the
    clip, feet found by name, else the contact joints, else all joints). `span` = ``(start,
    end)`` draws only those source frames (the stride counted on them; default all), with the
    timeline over that span. Returns a :class:`PreviewInfo` with the frames drawn, the stride
    and the playback rate.
    """
    positions, transition, contacts, contact_joints = _check(
        names, parents, positions_cm, fps, transition, contacts, contact_joints)
    out_path = Path(out_path)
    n_frames = len(positions)
    first, last = _span(span, n_frames)
    stride = subsample_stride(last - first, fps, max_fps, max_frames)
    frames = list(range(first, last, stride))
    out_fps = fps / stride

    from .viz import pyplot
    plt = pyplot()
    from matplotlib.collections import LineCollection
    writer = _writer(out_path, out_fps)     # before any drawing: a bad suffix fails fast

    view = _view(names, positions[first:last], contact_joints, ground_cm)
    bones = _segments(parents)
    side = view.side(positions)             # [F, J, 2]
    top = view.top(positions)
    root_top = top[:, 0]

    dpi = 100
    width_px = int(width_px) // 2 * 2
    height_px = int(round(width_px * 0.58)) // 2 * 2
    fig = plt.figure(figsize=(width_px / dpi, height_px / dpi), dpi=dpi)
    # The header, in rows measured in pixels from the top so they never overlap: the file name
    # and the playback note, then the frame, then the panel titles just above the panels.
    def from_top(px: float) -> float:
        return 1.0 - px / height_px
    grid = fig.add_gridspec(2, 2, height_ratios=[1, 0.045], hspace=0.12, wspace=0.06,
                            left=0.02, right=0.98, top=from_top(HEADER_PX), bottom=0.06)
    ax_side, ax_top = fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1])
    ax_time = fig.add_subplot(grid[1, :])
    _style_panel(ax_side, view, "side")
    _style_panel(ax_top, view, "top")
    ax_side.set_title("side", fontsize=9, color="#555555")
    ax_top.set_title("from above", fontsize=9, color="#555555")

    # the root's whole path from above, the transition part in red
    ax_top.plot(root_top[:, 0], root_top[:, 1], "-", color="#b0b0b0", lw=1.0, zorder=1)
    if transition is not None and transition[1] > transition[0]:
        s, e = transition
        ax_top.plot(root_top[s:e, 0], root_top[s:e, 1], "-", color=TRANSITION_COLOR, lw=1.2,
                    alpha=0.6, zorder=1)

    # timeline over the frames shown: the clip in grey, the transition in red, a cursor
    ax_time.set_xlim(first, max(last - 1, first + 1))
    ax_time.set_ylim(0, 1)
    ax_time.axis("off")
    ax_time.axhspan(0.3, 0.7, color="#cfcfcf")
    if transition is not None and transition[1] > transition[0]:
        ax_time.axvspan(transition[0], max(transition[1] - 1, transition[0] + 0.5), 0.3, 0.7,
                        color=TRANSITION_COLOR)
    cursor = ax_time.axvline(0, color="k", lw=2)

    artists = {}
    for name, ax in (("side", ax_side), ("top", ax_top)):
        lines = LineCollection([], lw=2.2, capstyle="round", zorder=3)
        ax.add_collection(lines)
        joints, = ax.plot([], [], ".", color="#222222", ms=3, zorder=4)
        dots, = ax.plot([], [], "o", color=CONTACT_COLOR, ms=6, zorder=5, linestyle="none")
        artists[name] = (ax, lines, joints, dots)
    heading = fig.text(0.5, from_top(30), "", ha="center", va="center", fontsize=10)
    if title:
        fig.text(0.02, from_top(11), title, ha="left", va="center", fontsize=8)
    note_text = (f"every {stride} frame{'s' if stride > 1 else ''} of {fps:g} fps, "
                 f"playing at {out_fps:g} fps")
    fig.text(0.98, from_top(11), note_text, ha="right", va="center", fontsize=7, color="#777777")

    def draw(f: int):
        color = TRANSITION_COLOR if _in_transition(f, transition) else COLOR
        on = [] if contacts is None else [j for j, c in zip(contact_joints, contacts[f]) if c]
        for name, pts in (("side", side[f]), ("top", top[f])):
            ax, lines, joints, dots = artists[name]
            lines.set_segments([pts[[a, b]] for a, b in bones])
            lines.set_color(color)
            joints.set_data(pts[:, 0], pts[:, 1])
            dots.set_data(pts[on, 0], pts[on, 1])
            cx = pts[0, 0]
            ax.set_xlim(cx - view.size / 2, cx + view.size / 2)
            if name == "top":
                cy = pts[0, 1]
                ax.set_ylim(cy - view.size / 2, cy + view.size / 2)
        cursor.set_xdata([f, f])
        # every drawn frame's title differs, so the GIF writer never merges two frames into one
        heading.set_text(_frame_title(f, n_frames, fps, transition))

    try:
        with _atomic_output(out_path) as tmp:
            with writer.saving(fig, tmp, dpi):
                for f in frames:
                    draw(f)
                    writer.grab_frame()
    finally:
        plt.close(fig)
    return PreviewInfo(out_path, frames, stride, out_fps)


# ---------------------------------------------------------------------------------------------
# The strip


def strip_frames(n_frames: int, n: int, span: tuple[int, int] | None = None) -> list[int]:
    """The `n` frames a strip shows: evenly spaced from the first to the last frame of `span`
    (``(start, end)``, end exclusive; default the whole clip), rounded."""
    first, last = (0, n_frames) if span is None else span
    return [int(f) for f in np.linspace(first, last - 1, n).round()]


def preview_strip(names, parents, positions_cm: np.ndarray, out_path, n: int = 8,
                  fps: float | None = None, transition: tuple[int, int] | None = None,
                  contacts: np.ndarray | None = None, contact_joints: list[int] | None = None,
                  ground_cm: float | None = None, title: str | None = None,
                  col_px: int = 180, height_px: int = 420, dpi: int = 100,
                  span: tuple[int, int] | None = None) -> list[int]:
    """One PNG of `n` evenly spaced frames (:func:`strip_frames`, within `span` if given) side
    by side: the side view in the top row, the view from above below it, each panel centred on
    that frame's root, all at one scale, with the same colours, ground and contact dots as
    :func:`render_preview`. The image is exactly ``n * col_px`` by ``height_px`` pixels.
    Returns the frames shown."""
    positions, transition, contacts, contact_joints = _check(
        names, parents, positions_cm, fps, transition, contacts, contact_joints)
    if n < 1:
        raise InputError(f"preview strip: n must be at least 1, got {n}")
    out_path = Path(out_path)
    if out_path.suffix.lower() != ".png":
        raise InputError("preview strip: the output must be a .png", str(out_path))
    from .viz import pyplot
    plt = pyplot()
    from .fileio import atomic_write
    if not out_path.parent.is_dir():
        raise InputError("output directory does not exist", str(out_path.parent))

    first, last = _span(span, len(positions))
    view = _view(names, positions[first:last], contact_joints, ground_cm)
    bones = _segments(parents)
    frames = strip_frames(len(positions), n, (first, last))
    top_margin = 0.86 if title else 0.92
    fig, axes = plt.subplots(2, n, figsize=(n * col_px / dpi, height_px / dpi), dpi=dpi, squeeze=False,
                             gridspec_kw=dict(left=16 / (n * col_px), right=0.995, bottom=0.01, top=top_margin,
                                              wspace=0.05, hspace=0.06))
    for c, f in enumerate(frames):
        color = TRANSITION_COLOR if _in_transition(f, transition) else COLOR
        on = [] if contacts is None else [j for j, k in zip(contact_joints, contacts[f]) if k]
        for r, pts in enumerate((view.side(positions[f]), view.top(positions[f]))):
            ax = axes[r, c]
            _style_panel(ax, view, "side" if r == 0 else "top")
            for a, b in bones:
                ax.plot(pts[[a, b], 0], pts[[a, b], 1], "-", color=color, lw=1.6,
                        solid_capstyle="round", zorder=3)
            ax.plot(pts[:, 0], pts[:, 1], ".", color="#222222", ms=2, zorder=4)
            if on:
                ax.plot(pts[on, 0], pts[on, 1], "o", color=CONTACT_COLOR, ms=4, zorder=5)
            ax.set_xlim(pts[0, 0] - view.size / 2, pts[0, 0] + view.size / 2)
            if r == 1:
                ax.set_ylim(pts[0, 1] - view.size / 2, pts[0, 1] + view.size / 2)
        label = f"{f}" + (f"  {f / fps:.2f} s" if fps else "")
        axes[0, c].set_title(label, fontsize=7, color=color)
    axes[0, 0].set_ylabel("side", fontsize=7)
    axes[1, 0].set_ylabel("above", fontsize=7)
    if title:
        fig.suptitle(title, fontsize=9)
    try:
        with atomic_write(out_path, "wb") as fh:
            fig.savefig(fh, format="png", dpi=dpi)
    finally:
        plt.close(fig)
    return frames


# ---------------------------------------------------------------------------------------------
# From a BVH file


def preview_bvh(bvh_path, out_path, transition: tuple[int, int] | None = None, *,
                n: int = 8, max_frames: int = DEFAULT_MAX_FRAMES, max_fps: float = DEFAULT_MAX_FPS,
                contacts: bool = True, whole: bool = False):
    """Preview a BVH file: an animation (``.gif`` / ``.mp4``, :func:`render_preview`) or, for a
    ``.png`` output, a strip of `n` frames (:func:`preview_strip`).

    With a `transition`, only its frames and ``MARGIN_S`` each side are shown
    (:func:`shown_span`) unless `whole`. Positions are the file's forward kinematics in cm
    (``joint_positions * unit_cm``). The feet are lsopa's one model of them
    (:mod:`lsopa_cli.body`: legs from the hierarchy, ankle and toe points): the ground is the
    clips' contact level (:func:`contact_level`), and with `contacts` each ankle and toe joint
    is marked while its point is in contact. Returns what the renderer returns.
    """
    from .formats.bvh import read_bvh
    from .limits import LIMITS
    from .skeleton import joint_positions
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= LIMITS.preview_frames:
        raise InputError(f"--frames must be 1 to {LIMITS.preview_frames} stick figures in a .png strip, got {n}")
    motion = read_bvh(bvh_path)
    sk = motion.skeleton
    positions = joint_positions(motion) * sk.unit_cm
    if transition is not None and not 0 <= transition[0] <= transition[1] <= len(positions):
        raise InputError(f"preview: transition {transition[0]}:{transition[1]} is not within the "
                         f"file's {len(positions)} frames (start <= end, end exclusive)", str(bvh_path))
    leg_list = legs(sk)
    ground, marks, joints = None, None, None
    if leg_list:
        points = motion_foot_points_cm(sk, motion.rotations, motion.root_positions, leg_list)
        ground = contact_level(points, motion.fps, transition)
        if contacts:
            on = detect_point_contacts(points, ground, motion.fps)           # [F, legs, (ankle, toe)]
            pairs = [(leg.ankle, on[:, i, 0]) for i, leg in enumerate(leg_list)]
            pairs += [(leg.toe, on[:, i, 1]) for i, leg in enumerate(leg_list) if leg.toe is not None]
            joints, marks = [j for j, _ in pairs], np.stack([c for _, c in pairs], axis=1)
    span = None if whole else shown_span(len(positions), motion.fps, transition)
    kw = dict(transition=transition, contacts=marks, contact_joints=joints,
              ground_cm=ground, title=Path(bvh_path).name, span=span)
    if Path(out_path).suffix.lower() == ".png":
        return preview_strip(sk.names, sk.parents, positions, out_path, n=n, fps=motion.fps, **kw)
    return render_preview(sk.names, sk.parents, positions, motion.fps, out_path,
                          max_frames=max_frames, max_fps=max_fps, **kw)
