"""Animated previews and strips: frame counts from the subsampling rule, sizes, clean errors."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")
from PIL import Image  # noqa: E402  (pillow comes with matplotlib)

from lsopa_cli import preview  # noqa: E402
from lsopa_cli.errors import InputError  # noqa: E402
from lsopa_cli.evaluation import metrics  # noqa: E402
from lsopa_cli.formats.bvh import read_bvh  # noqa: E402
from lsopa_cli.skeleton import joint_positions  # noqa: E402

WALK = Path(__file__).resolve().parents[1] / "data_samples" / "walk.bvh"


def _header(path: Path) -> tuple[int, float]:
    """Frame count and frame rate straight from the BVH text (not through the reader)."""
    text = path.read_text()
    frames = int(re.search(r"Frames:\s*(\d+)", text).group(1))
    frame_time = float(re.search(r"Frame Time:\s*(\S+)", text).group(1))
    return frames, round(1.0 / frame_time, 6)       # "0.008333..." stands for 120 fps


def _walk_cm():
    m = read_bvh(WALK)
    return m, joint_positions(m) * m.skeleton.unit_cm


def test_gif_frame_count_follows_the_subsampling_rule(tmp_path):
    n_frames, fps = _header(WALK)                     # 480 frames at 120 fps
    max_fps, max_frames = 30.0, 40
    # stride: at most max_fps playback and at most max_frames pictures
    stride = max(math.ceil(fps / max_fps), math.ceil(n_frames / max_frames))
    expected = len(range(0, n_frames, stride))
    out = tmp_path / "walk.gif"
    info = preview.preview_bvh(WALK, out, transition=(200, 320), max_frames=max_frames, max_fps=max_fps,
                               whole=True)
    assert info.stride == stride == 12 and len(info.frames) == expected == 40
    assert info.fps == pytest.approx(fps / stride)
    with Image.open(out) as gif:
        assert gif.n_frames == expected
        # plays in real time: one picture per stride / fps seconds (GIF delays are in 10 ms)
        assert abs(gif.info["duration"] - 1000 * stride / fps) <= 10
        assert gif.size[0] % 2 == 0 and gif.size[1] % 2 == 0
    assert [p.name for p in tmp_path.iterdir()] == ["walk.gif"]      # no temp file left behind


def test_subsample_stride():
    assert preview.subsample_stride(480, 120) == 4                    # 120 fps -> 30 fps
    assert preview.subsample_stride(480, 30) == 2                     # 480 frames -> 240
    assert preview.subsample_stride(50, 24) == 1
    assert preview.subsample_stride(1000, 25, max_fps=30, max_frames=100) == 10
    with pytest.raises(InputError):
        preview.subsample_stride(10, 0)


def test_render_preview_slice_with_transition_and_contacts(tmp_path):
    m, pos = _walk_cm()
    sk = m.skeleton
    clip = pos[100:190]                                               # 90 frames
    feet = metrics.foot_joints(sk.names)
    ground = float(pos[:, feet, 1].min())
    contacts = metrics.foot_contacts(clip, feet, ground, 3.0)
    out = tmp_path / "slice.gif"
    info = preview.render_preview(sk.names, sk.parents, clip, m.fps, out, transition=(30, 60),
                                  contacts=contacts, contact_joints=feet, max_frames=100)
    assert info.stride == 4 and info.frames == list(range(0, 90, 4))
    with Image.open(out) as gif:
        assert gif.n_frames == math.ceil(90 / 4)
        # the transition frames are drawn in red, the others not: count reddish pixels
        def red(i):
            gif.seek(i)
            rgb = np.asarray(gif.convert("RGB")).astype(int)
            return int(((rgb[..., 0] > 180) & (rgb[..., 1] < 90) & (rgb[..., 2] < 90)).sum())
        in_transition = info.frames.index(32)                         # source frame 32
        before = info.frames.index(0)
        assert red(in_transition) > red(before) + 200


def test_strip_size_and_frames(tmp_path):
    m, pos = _walk_cm()
    sk = m.skeleton
    for n in (4, 8):
        out = tmp_path / f"strip{n}.png"
        frames = preview.preview_strip(sk.names, sk.parents, pos, out, n=n, fps=m.fps,
                                       transition=(200, 320), col_px=150, height_px=400)
        assert frames == [int(f) for f in np.linspace(0, len(pos) - 1, n).round()]
        with Image.open(out) as png:
            assert png.format == "PNG"
            assert png.size == (150 * n, 400)                         # width : height = n * 150 : 400
    with Image.open(tmp_path / "strip8.png") as a, Image.open(tmp_path / "strip4.png") as b:
        assert a.size[0] / a.size[1] == pytest.approx(2 * b.size[0] / b.size[1])
    # preview_bvh picks the strip for a .png
    out = tmp_path / "walk.png"
    assert preview.preview_bvh(WALK, out, n=5) == preview.strip_frames(len(pos), 5)
    with Image.open(out) as png:
        assert png.size == (180 * 5, 420)


def test_clean_errors(tmp_path):
    m, pos = _walk_cm()
    sk = m.skeleton
    with pytest.raises(InputError, match="unsupported output type"):
        preview.render_preview(sk.names, sk.parents, pos[:10], m.fps, tmp_path / "x.avi")
    with pytest.raises(InputError, match="transition"):
        preview.render_preview(sk.names, sk.parents, pos[:10], m.fps, tmp_path / "x.gif", transition=(5, 11))
    with pytest.raises(InputError, match="does not exist"):
        preview.render_preview(sk.names, sk.parents, pos[:10], m.fps, tmp_path / "no" / "x.gif")
    with pytest.raises(InputError, match=r"\.png"):
        preview.preview_strip(sk.names, sk.parents, pos, tmp_path / "x.jpg")
    with pytest.raises(ValueError, match="contact_joints"):
        preview.render_preview(sk.names, sk.parents, pos[:10], m.fps, tmp_path / "x.gif",
                               contacts=np.zeros((10, 2), bool))
    if preview.shutil.which("ffmpeg") is None:
        with pytest.raises(InputError, match="ffmpeg"):
            preview.render_preview(sk.names, sk.parents, pos[:10], m.fps, tmp_path / "x.mp4")
    else:
        info = preview.render_preview(sk.names, sk.parents, pos[:10], m.fps, tmp_path / "x.mp4")
        assert info.path.stat().st_size > 0
    assert not list(tmp_path.glob(".*"))                               # no temp files left


def test_preview_command_on_a_blend_of_the_samples(tmp_path):
    """`lsopa preview` on what `lsopa blend` wrote: a GIF with one frame per drawn frame."""
    pytest.importorskip("matplotlib")
    from click.testing import CliRunner

    from lsopa_cli.cli import main

    walk = Path(__file__).resolve().parents[1] / "data_samples"
    out = tmp_path / "out.bvh"
    done = CliRunner().invoke(main, ["blend", str(walk / "walk.bvh"), str(walk / "swing.bvh"), "-o", str(out), "--quiet"])
    assert done.exit_code == 0, done.output
    span = done.output.split("transition frames ")[1].split(")")[0]
    done = CliRunner().invoke(main, ["preview", str(out), "-o", str(tmp_path / "all.gif"), "--transition", span,
                                     "--all"])
    assert done.exit_code == 0, done.output
    n_frames = read_bvh(out).n_frames
    # At most 30 drawn frames a second of a 120 fps file and at most 240 in all (the defaults).
    stride = max(math.ceil(120 / 30), math.ceil(n_frames / 240))
    with Image.open(tmp_path / "all.gif") as gif:
        assert gif.n_frames == len(range(0, n_frames, stride))
    # by default only the transition and 0.5 s (60 frames at 120 fps) each side
    done = CliRunner().invoke(main, ["preview", str(out), "-o", str(tmp_path / "out.gif"), "--transition", span])
    assert done.exit_code == 0, done.output
    start, end = (int(v) for v in span.split(":"))
    shown = min(end + 60, n_frames) - max(start - 60, 0)
    with Image.open(tmp_path / "out.gif") as gif:
        assert gif.n_frames == math.ceil(shown / 4)
    bad = CliRunner().invoke(main, ["preview", str(out), "-o", str(tmp_path / "x.gif"), "--transition", "9:3"])
    assert bad.exit_code == 2 and "--transition" in bad.output


def test_plot_writes_its_figures_and_passes_the_frame_rates(tmp_path, capped_config):
    pytest.importorskip("matplotlib")
    from click.testing import CliRunner

    from lsopa_cli.cli import main

    walk, swing = WALK, WALK.parent / "swing.bvh"
    # the fit capped: the figures and options are under test, not the fit
    r = CliRunner().invoke(main, ["plot", str(walk), str(swing), "-o", str(tmp_path / "p"),
                                  "--methods", "linear,hermite", "--fps-b", "120", "--config", str(capped_config())])
    assert r.exit_code == 0, r.output
    for name in ("filmstrip.png", "latent.png"):
        assert Image.open(tmp_path / "p" / name).size[0] > 200
    r = CliRunner().invoke(main, ["plot", str(walk), str(swing), "-o", str(tmp_path / "q"), "--fps-a", "-1"])
    assert r.exit_code == 2 and "--fps" in r.output


def test_around_the_transition_by_default(tmp_path):
    """With a transition, the strip's panels and the animation's frames all fall in it or within
    0.5 s (60 frames at 120 fps) of it, and the animation covers that whole span."""
    start, end = 300, 315
    frames = preview.preview_bvh(WALK, tmp_path / "s.png", transition=(start, end), n=8)
    assert len(frames) == 8 and all(start - 60 <= f < end + 60 for f in frames), frames
    assert frames[0] == start - 60 and frames[-1] == end + 59
    info = preview.preview_bvh(WALK, tmp_path / "s.gif", transition=(start, end), max_fps=10)
    assert info.frames == list(range(start - 60, end + 60, 12))
    # --all: the whole file
    everything = preview.preview_bvh(WALK, tmp_path / "a.png", transition=(start, end), n=8, whole=True)
    assert everything[0] == 0 and everything[-1] == _header(WALK)[0] - 1
    # near the file's end the span stops at its last frame
    n_frames = _header(WALK)[0]
    frames = preview.preview_bvh(WALK, tmp_path / "e.png", transition=(n_frames - 20, n_frames - 10), n=3)
    assert frames == [n_frames - 80, n_frames - 40, n_frames - 1]


def test_ground_is_where_the_clips_feet_stand():
    """The ground is the level of the contacting feet next to the transition, not the lowest
    foot point: a foot sinking 12 cm in the transition, or swept low and fast, does not set it."""
    fps, n = 120.0, 360
    t = np.arange(n) / fps
    pts = np.zeros((n, 2, 2, 3))                          # [F, legs, (ankle, toe), xyz] cm
    pts[:, 0, 0, 1], pts[:, 0, 1, 1] = 8.0, 4.0           # a planted foot: toe 4 cm up
    pts[:, 0, 1, 2] = 15.0
    pts[:, 1, :, 1] = 25.0 + 10 * np.sin(2 * np.pi * t)[:, None]   # a swinging foot ...
    pts[:, 1, :, 0] = 80.0 * t[:, None]                   # ... moving at 80 cm/s
    pts[150:200, 0, :, 1] -= 12.0                         # the transition's foot sinks
    pts[20:40, 1, 1, 1] = -3.0                            # far from the seam, a low fast sweep
    assert preview.contact_level(pts, fps, (150, 200)) == pytest.approx(4.0)
    assert pts[..., 1].min() == -8.0
    # without a transition every frame counts, but only the contacting ones
    level = pts.copy()
    level[150:200, 0, :, 1] += 12.0
    assert preview.contact_level(level, fps) == pytest.approx(4.0)


def _texts_overlap(fig) -> list:
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    texts = [t for t in fig.findobj(lambda a: hasattr(a, "get_text") and hasattr(a, "get_window_extent"))
             if t.get_text().strip() and t.get_visible()]
    boxes = [(t.get_text(), t.get_window_extent(renderer)) for t in texts]
    return [(a, b) for i, (a, ba) in enumerate(boxes) for b, bb in boxes[i + 1:] if ba.overlaps(bb)]


def test_labels_do_not_overlap(tmp_path, monkeypatch):
    """The animation's header rows (file name, playback note, frame) and the panel titles, and
    the strip's title and panel labels, never cover each other."""
    from lsopa_cli.viz import pyplot

    plt = pyplot()
    close, seen = plt.close, []
    monkeypatch.setattr(plt, "close", lambda fig=None: seen.append(fig))
    preview.preview_bvh(WALK, tmp_path / "x.gif", transition=(200, 240), max_frames=3)
    preview.preview_bvh(WALK, tmp_path / "x.png", transition=(200, 240), n=6)
    assert len(seen) == 2
    for fig in seen:
        assert _texts_overlap(fig) == []
        close(fig)
