"""The input-format registry: a format registered there alone is ingested and found by `lsopa
pairs`; every registered suffix reaches its own reader; an unknown one is one clean error."""

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from lsopa_cli import formats
from lsopa_cli.artifacts import read_artifact
from lsopa_cli.cli import main
from lsopa_cli.errors import InputError
from lsopa_cli.library import library_clips
from lsopa_cli.skeleton import Motion, Skeleton
from lsopa_cli.stages.ingest import read_clip

SAMPLES = Path(__file__).resolve().parents[2] / "data_samples"
ROOT_CH = ("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation")


def _two_joints(n_frames: int, fps: float) -> Motion:
    """Hips with a Head on a stick that nods about Z, the hips walking along X at 1 cm/frame."""
    sk = Skeleton(["Hips", "Head"], np.array([-1, 0]), np.array([[0.0, 90.0, 0.0], [0.0, 60.0, 0.0]]),
                  [ROOT_CH, ("Zrotation", "Xrotation", "Yrotation")], {1: np.array([0.0, 10.0, 0.0])})
    angle = np.radians(20.0 * np.sin(np.arange(n_frames) / 5.0))
    rot = np.tile(np.eye(3), (n_frames, 2, 1, 1))
    rot[:, 1, 0, 0] = rot[:, 1, 1, 1] = np.cos(angle)
    rot[:, 1, 0, 1], rot[:, 1, 1, 0] = -np.sin(angle), np.sin(angle)
    root = np.column_stack([np.arange(n_frames, dtype=float), np.full(n_frames, 90.0), np.zeros(n_frames)])
    return Motion(sk, rot, root, fps)


def read_toy(path, *, companion=None, fps=None):
    """A '.toy' clip: 'frames N' and 'fps F' lines; the motion itself is made up."""
    fields = dict(line.split() for line in Path(path).read_text().splitlines() if line.strip())
    fps = float(fields["fps"]) if fps is None else fps
    return _two_joints(int(fields["frames"]), fps), {"notes": [f"toy clip at {fps:g} fps"]}


TOY = formats.Format("toy", (".toy",), read_toy)
# the same, with a skeleton file next to it (as an AMC has its ASF) and a cheap parents reader
TOY_SKEL = formats.Format("toyskel", (".tsk",), read_toy,
                          formats.Companion(".skel", lambda p: Path(p).with_suffix(".skel")),
                          parents=lambda p: (-1, 0))


@pytest.fixture
def with_toy(monkeypatch):
    """The registry plus the toy formats, for this test only."""
    monkeypatch.setattr(formats, "FORMATS", formats.FORMATS + (TOY, TOY_SKEL))


def toy_file(path: Path, frames: int = 40, fps: float = 30) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(f"frames {frames}\nfps {fps}\n")
    return path


def test_the_registry_is_well_formed():
    names = [f.name for f in formats.FORMATS]
    sfx = formats.suffixes()
    assert len(set(names)) == len(names) and len(set(sfx)) == len(sfx)
    assert all(s.startswith(".") and s == s.lower() for s in sfx)
    assert {".bvh", ".amc"} <= set(sfx)


def test_a_registered_format_is_ingested(tmp_path, with_toy):
    clip = toy_file(tmp_path / "nod.toy")
    out = tmp_path / "nod.h5"
    r = CliRunner().invoke(main, ["ingest", str(clip), "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert "toy clip at 30 fps" in r.output            # the reader's notes reach the user
    group = read_artifact(out, "ingest", "test")["clip"]
    assert group["source_format"] == "toy" and group["fps"] == 30.0
    assert group["rotations"].shape == (40, 2, 3, 3) and list(group["parents"]) == [-1, 0]
    motion, info = read_clip(str(clip), fps=60.0)       # --fps reaches the reader
    assert motion.fps == 60.0 and info["source_format"] == "toy"


def test_without_its_registry_line_the_format_is_unknown(tmp_path):
    clip = toy_file(tmp_path / "nod.toy")
    r = CliRunner().invoke(main, ["ingest", str(clip), "-o", str(tmp_path / "nod.h5")])
    assert r.exit_code == 2 and "unknown clip type '.toy'" in r.output
    assert library_clips(str(tmp_path)) == []


def test_a_companion_is_recorded_and_required(tmp_path, with_toy):
    clip = toy_file(tmp_path / "a.tsk")
    (tmp_path / "a.skel").write_text("bones\n")
    out = tmp_path / "a.h5"
    r = CliRunner().invoke(main, ["ingest", str(clip), "-o", str(out)])
    assert r.exit_code == 0, r.output
    art = read_artifact(out, "ingest", "test")
    assert art["clip"]["skel_path"].endswith("a.skel") and len(art["clip"]["skel_sha256"]) == 64
    inputs = [i["path"] for i in json.loads(art.meta["inputs"])]
    assert len(inputs) == 2 and inputs[0].endswith("a.tsk") and inputs[1].endswith("a.skel")
    with pytest.raises(InputError, match=r"nod.toy: --asf applies to \.amc, \.tsk clips only"):
        read_clip(str(toy_file(tmp_path / "nod.toy")), asf=str(tmp_path / "a.skel"))


def test_pairs_finds_a_registered_format(tmp_path, with_toy):
    lib = tmp_path / "lib"
    for name in ("a.toy", "b.toy", "c.tsk", "lost.tsk"):
        toy_file(lib / name)
    (lib / "c.skel").write_text("bones\n")            # lost.tsk has none: left out
    (lib / "notes.txt").write_text("not a clip\n")
    (lib / "walk.bvh").write_bytes((SAMPLES / "walk.bvh").read_bytes())
    out = tmp_path / "pairs.txt"
    r = CliRunner().invoke(main, ["pairs", str(lib), "--all", "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert "lost.tsk: left out, no lost.skel next to it" in r.output
    pairs = {tuple(Path(p).name for p in line.split()) for line in out.read_text().splitlines()
             if not line.startswith("#")}
    # the three toy clips share the 2-joint skeleton; walk.bvh shares it with none of them
    toys = ("a.toy", "b.toy", "c.tsk")
    assert pairs == {(a, b) for a in toys for b in toys if a != b}


def test_every_registered_suffix_reaches_its_reader(tmp_path, monkeypatch):
    calls = []

    def spy(name):
        def read(path, *, companion=None, fps=None):
            calls.append((name, Path(path).name, companion, fps))
            return _two_joints(20, fps or 30.0), {"notes": []}
        return read

    registry = formats.FORMATS
    monkeypatch.setattr(formats, "FORMATS", tuple(f._replace(read=spy(f.name)) for f in registry))
    for k, fmt in enumerate(registry):
        for s in fmt.suffixes:
            for spelled in (s, s.upper()):
                clip = tmp_path / f"{k:02d}_01{spelled}"
                clip.write_text("x")
                if fmt.companion:
                    fmt.companion.find(clip).write_text("companion")
                assert formats.format_of(clip) == formats.FORMATS[k]
                _, info = read_clip(str(clip), fps=50.0)
                assert calls[-1] == (fmt.name, clip.name, None, 50.0)
                assert info["source_format"] == fmt.name
    assert len(calls) == 2 * len(formats.suffixes())


def test_the_real_readers_are_registered():
    bvh, info = read_clip(str(SAMPLES / "walk.bvh"))
    assert info["source_format"] == "bvh" and bvh.channel_values is not None
    amc, info = read_clip(str(SAMPLES / "walk.amc"))
    assert info["source_format"] == "asf/amc" and info["asf_path"].endswith("walk.asf")
    assert amc.channel_values is None and amc.skeleton.same_topology(bvh.skeleton)


def test_an_unknown_suffix_lists_the_registered_ones(tmp_path, with_toy):
    clip = tmp_path / "take.xyz"
    clip.write_text("hello")
    with pytest.raises(InputError) as err:
        read_clip(str(clip))
    assert str(err.value) == (f"{clip}: unknown clip type '.xyz' "
                              "(expected .bvh, or .amc with its .asf, or .toy, or .tsk with its .skel)")
    r = CliRunner().invoke(main, ["ingest", str(clip), "-o", str(tmp_path / "t.h5")])
    lines = [line for line in r.output.splitlines() if line.strip()]
    assert r.exit_code == 2 and len(lines) == 1 and "Traceback" not in r.output
    assert lines[0] == f"lsopa: error: {err.value}"
    assert not (tmp_path / "t.h5").exists()
