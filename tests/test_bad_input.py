"""Every kind of bad input: one clear line naming the file, exit code 2, no traceback, no output."""

from pathlib import Path

import pytest
from click.testing import CliRunner

from lsopa_cli.cli import main

SAMPLES = Path(__file__).resolve().parents[1] / "data_samples"
WALK, SWING = SAMPLES / "walk.bvh", SAMPLES / "swing.bvh"


def fails_cleanly(tmp_path, *args, expect=()):
    out = tmp_path / "out.bvh"
    result = CliRunner().invoke(main, [str(a) for a in args] + ["-o", str(out)])
    assert result.exit_code == 2, result.output
    lines = [l for l in result.output.splitlines() if l.strip() and not l.startswith("warning:")]
    assert len(lines) == 1, result.output
    assert lines[0].startswith("lsopa: error: ")
    assert "Traceback" not in result.output
    for text in expect:
        assert text in lines[0], lines[0]
    assert list(tmp_path.glob("out.bvh*")) == []
    return lines[0]


def _bvh_text():
    return WALK.read_text()


def test_malformed_bvh(tmp_path):
    bad = tmp_path / "bad.bvh"
    lines = _bvh_text().splitlines()
    motion = lines.index("MOTION")
    lines[motion + 5] = lines[motion + 5].replace(" ", " x ", 1)
    bad.write_text("\n".join(lines) + "\n")
    fails_cleanly(tmp_path, "blend", bad, SWING, expect=("bad.bvh:", f":{motion + 6}:"))


def test_truncated_bvh_does_not_hang(tmp_path):
    bad = tmp_path / "short.bvh"
    bad.write_text("\n".join(_bvh_text().splitlines()[:-20]) + "\n")
    fails_cleanly(tmp_path, "blend", WALK, bad, expect=("short.bvh", "Frames"))


@pytest.mark.parametrize("value", ["nan", "inf"])
def test_non_finite_values(tmp_path, value):
    bad = tmp_path / "nan.bvh"
    lines = _bvh_text().splitlines()
    motion = lines.index("MOTION")
    fields = lines[motion + 10].split()
    fields[4] = value
    lines[motion + 10] = " ".join(fields)
    bad.write_text("\n".join(lines) + "\n")
    fails_cleanly(tmp_path, "blend", bad, SWING, expect=("nan.bvh:", f":{motion + 11}:"))


def test_malformed_asf_and_amc(tmp_path):
    asf = (SAMPLES / "walk.asf").read_text()
    (tmp_path / "walk.asf").write_text(asf.replace("length 7.6", "length seven", 1))
    (tmp_path / "walk.amc").write_text((SAMPLES / "walk.amc").read_text())
    fails_cleanly(tmp_path, "blend", tmp_path / "walk.amc", SWING, expect=("walk.asf:",))
    (tmp_path / "walk.asf").write_text(asf)
    amc = (SAMPLES / "walk.amc").read_text().splitlines()
    amc[10] = " ".join(amc[10].split()[:-1])          # a bone line missing a value
    (tmp_path / "walk.amc").write_text("\n".join(amc) + "\n")
    fails_cleanly(tmp_path, "blend", tmp_path / "walk.amc", SWING, expect=("walk.amc:11:",))


def test_amc_without_its_asf(tmp_path, cmu):
    fails_cleanly(tmp_path, "blend", cmu / "07" / "07_01.amc", SWING, expect=("07_01.amc", "07.asf", "--asf"))


def test_different_skeletons(tmp_path, cmu):
    fails_cleanly(tmp_path, "blend", cmu / "131" / "131_01.bvh", cmu / "10" / "10_01.bvh",
                  expect=("different skeletons",))


def test_clip_shorter_than_its_context_window(tmp_path):
    short = tmp_path / "short.bvh"
    lines = _bvh_text().splitlines()
    motion = lines.index("MOTION")
    keep = 40   # 1/3 s at 120 fps; the default context is 60 frames at 30 fps = 2 s
    lines[motion + 1] = f"Frames: {keep}"
    short.write_text("\n".join(lines[: motion + 3 + keep]) + "\n")
    fails_cleanly(tmp_path, "blend", short, SWING, expect=("short.bvh", "context", "init.context_a"))


def test_bad_config(tmp_path):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text("solve:\n  frames: 5\n  theta: [10, 20]\n")
    fails_cleanly(tmp_path, "blend", WALK, SWING, "--config", cfg, expect=("bad.yaml", "solve.theta"))


def test_missing_file_and_unknown_type(tmp_path):
    fails_cleanly(tmp_path, "blend", tmp_path / "nope.bvh", SWING, expect=("nope.bvh", "no such file"))
    txt = tmp_path / "clip.txt"
    txt.write_text("hello")
    fails_cleanly(tmp_path, "blend", txt, SWING, expect=("clip.txt", ".bvh"))


def test_crlf_bvh_is_accepted(tmp_path):
    crlf = tmp_path / "crlf.bvh"
    crlf.write_bytes(_bvh_text().replace("\n", "\r\n").encode())
    result = CliRunner().invoke(main, ["ingest", str(crlf), "-o", str(tmp_path / "c.h5")])
    assert result.exit_code == 0, result.output


def test_output_folder_missing(tmp_path):
    result = CliRunner().invoke(main, ["blend", str(WALK), str(SWING), "-o", str(tmp_path / "no" / "o.bvh")])
    assert result.exit_code == 2 and "does not exist" in result.output
    assert "Traceback" not in result.output


@pytest.mark.parametrize("gap", ["infs:1", "1e400s:15", "nan:15"])
def test_evaluate_odd_gap_numbers(tmp_path, gap):
    result = CliRunner().invoke(main, ["evaluate", str(WALK), "--gap", gap, "-o", str(tmp_path / "e")])
    assert result.exit_code == 2 and "--gap" in result.output


def test_suite_names_must_be_unique_folder_names(tmp_path):
    suite = tmp_path / "s.yaml"
    for cases in ('[{name: a, take: w.bvh, gap: "60:15"}, {name: a, take: w.bvh, gap: "70:15"}]',
                  '[{name: ../x, take: w.bvh, gap: "60:15"}]', '[{name: a, take: w.bvh, gap: "60:15", fps: "120"}]'):
        suite.write_text(f"cases: {cases}\n")
        result = CliRunner().invoke(main, ["evaluate", "--suite", str(suite), "-o", str(tmp_path / "e")])
        assert result.exit_code == 2 and "s.yaml" in result.output, result.output


def test_damaged_artifact(tmp_path):
    import h5py
    bad = tmp_path / "model.h5"
    with h5py.File(bad, "w") as fh:
        fh.attrs["schema"] = "lsopa.model"
        fh.attrs["schema_version"] = 1
    result = CliRunner().invoke(main, ["solve", str(bad), "-o", str(tmp_path / "t.h5")])
    assert result.exit_code == 2 and "damaged" in result.output and "Traceback" not in result.output
    plain = tmp_path / "plain.h5"
    plain.write_text("not hdf5")
    result = CliRunner().invoke(main, ["inspect", str(plain)])
    assert result.exit_code == 2 and "not an HDF5 file" in result.output


def test_wrong_fps_header_can_be_overridden(tmp_path, cmu):
    """60_12.bvh says 120 fps; CMU lists the trial at 60."""
    from lsopa_cli.artifacts import read_artifact
    result = CliRunner().invoke(main, ["ingest", str(cmu / "60" / "60_12.bvh"), "--fps", "60", "-o", str(tmp_path / "c.h5")])
    assert result.exit_code == 0, result.output
    assert read_artifact(tmp_path / "c.h5", "ingest", "t")["clip"]["fps"] == 60.0


def test_bom_folder_link_loop_and_device_get_clean_errors(tmp_path):
    """A UTF-8 byte-order mark is accepted; a folder, a symbolic-link loop or a missing file as
    input, and a device as output, are one clean line and exit 2, and the device stays a device."""
    import os
    import stat

    bom = tmp_path / "bom.bvh"
    bom.write_bytes(b"\xef\xbb\xbf" + (SAMPLES / "swing.bvh").read_bytes())
    ok = CliRunner().invoke(main, ["ingest", str(bom), "-o", str(tmp_path / "b.h5")])
    assert ok.exit_code == 0, ok.output
    asf = tmp_path / "walk.asf"
    asf.write_bytes(b"\xef\xbb\xbf" + (SAMPLES / "walk.asf").read_bytes())
    amc = tmp_path / "walk.amc"
    amc.write_bytes(b"\xef\xbb\xbf" + (SAMPLES / "walk.amc").read_bytes())
    ok = CliRunner().invoke(main, ["ingest", str(amc), "-o", str(tmp_path / "a.h5")])
    assert ok.exit_code == 0, ok.output
    (tmp_path / "loop1").symlink_to(tmp_path / "loop2")
    (tmp_path / "loop2").symlink_to(tmp_path / "loop1")
    for clip, why in ((tmp_path, "is a folder"), (tmp_path / "loop1", "symbolic link loop"),
                      (tmp_path / "nothing.bvh", "does not exist")):
        r = CliRunner().invoke(main, ["ingest", str(clip), "-o", str(tmp_path / "x.h5")])
        assert r.exit_code == 2 and why in r.output and "Traceback" not in r.output, r.output
        assert r.output.startswith("lsopa: error: ") and r.output.count("\n") == 1
    assert not (tmp_path / "x.h5").exists()
    if os.path.exists("/dev/null"):
        r = CliRunner().invoke(main, ["blend", str(SAMPLES / "walk.bvh"), str(SAMPLES / "swing.bvh"), "-o", "/dev/null"])
        assert r.exit_code == 2 and "not a regular file" in r.output
        assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_stale_temp_files_of_a_killed_writer_are_removed_on_the_next_write(tmp_path):
    import os
    import time

    from lsopa_cli.fileio import STALE_S, atomic_write

    out = tmp_path / "o.bvh"
    stale = tmp_path / ".o.bvh.abcd1234.tmp"       # what mkstemp names a temp file of o.bvh
    fresh = tmp_path / ".o.bvh.efgh5678.tmp"       # another writer at work right now
    other = tmp_path / ".p.bvh.abcd1234.tmp"       # another output's
    for f in (stale, fresh, other):
        f.write_text("half")
    old = time.time() - STALE_S - 10
    os.utime(stale, (old, old))
    os.utime(other, (old, old))
    with atomic_write(out) as fh:
        fh.write("whole\n")
    assert out.read_text() == "whole\n"
    assert not stale.exists() and fresh.exists() and other.exists()


def test_sigterm_and_sighup_stop_cleanly_without_leftovers(tmp_path):
    import os
    import signal
    import subprocess
    import sys
    import time

    for sig, code in ((signal.SIGTERM, 143), (signal.SIGHUP, 129)):
        tmp = tmp_path / f"tmp{code}"
        tmp.mkdir()
        env = dict(os.environ, TMPDIR=str(tmp))
        proc = subprocess.Popen([sys.executable, "-m", "lsopa_cli", "blend", str(SAMPLES / "walk.bvh"),
                                 str(SAMPLES / "swing.bvh"), "-o", str(tmp / "o.bvh"), "--method", "lsopa",
                                 "--frames", "120", "--quiet"], env=env, stderr=subprocess.PIPE, text=True)
        # The in-memory blend makes its temp files only when it writes, long after it starts
        # fitting (the lsopa method at N' 120 fits for seconds): signal it mid-fit, once it has
        # started, whatever it has on disk by then.
        started = time.time()
        while time.time() - started < 2.0 and proc.poll() is None:
            time.sleep(0.05)
        assert proc.poll() is None, "the blend ended before it could be signalled"
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=60)
        assert proc.returncode == code, err
        assert err.strip().splitlines()[-1] == f"lsopa: stopped by {signal.Signals(sig).name}"
        assert list(tmp.iterdir()) == []


def test_a_shared_keep_artifacts_folder_is_refused_while_in_use(tmp_path):
    import fcntl

    folder = tmp_path / "art"
    folder.mkdir()
    with open(folder / ".lsopa.lock", "a") as held:      # another blend holds the folder
        fcntl.flock(held, fcntl.LOCK_EX)
        r = CliRunner().invoke(main, ["blend", str(SAMPLES / "walk.bvh"), str(SAMPLES / "swing.bvh"),
                                      "-o", str(tmp_path / "o.bvh"), "--keep-artifacts", str(folder)])
        assert r.exit_code == 2 and "another lsopa blend is using" in r.output, r.output
        assert not (tmp_path / "o.bvh").exists() and not (folder / "a.h5").exists()
    r = CliRunner().invoke(main, ["blend", str(SAMPLES / "walk.bvh"), str(SAMPLES / "swing.bvh"),
                                  "-o", str(tmp_path / "o.bvh"), "--keep-artifacts", str(folder)])
    assert r.exit_code == 0, r.output


def test_absurd_numbers_are_clean_errors_with_their_line(tmp_path):
    lines = _bvh_text().splitlines()
    offset = next(i for i, l in enumerate(lines) if l.strip().startswith("OFFSET") and i > 3)
    motion = lines.index("MOTION")
    cases = {
        "offset": (offset, lambda l: l.split("OFFSET")[0] + "OFFSET 1e308 0 0", "beyond any sane size"),
        "frametime": (motion + 2, lambda l: "Frame Time: 1e-300", "expected 1 to 1000 fps"),
        "value": (motion + 4, lambda l: " ".join(["3e9"] + l.split()[1:]), "beyond any sane size"),
    }
    for name, (i, change, why) in cases.items():
        bad = tmp_path / f"{name}.bvh"
        edited = list(lines)
        edited[i] = change(edited[i])
        bad.write_text("\n".join(edited) + "\n")
        fails_cleanly(tmp_path, "blend", bad, SWING, expect=(f"{name}.bvh:{i + 1}:", why))
    fails_cleanly(tmp_path, "blend", WALK, SWING, "--fps-a", "5000", expect=("--fps", "1 to 1000"))
    cfg = tmp_path / "c.yaml"
    cfg.write_text("export:\n  precision: 400\n")
    fails_cleanly(tmp_path, "blend", WALK, SWING, "--config", cfg, expect=("export.precision", "1 to 10"))


def test_a_huge_token_is_quoted_short(tmp_path):
    lines = _bvh_text().splitlines()
    motion = lines.index("MOTION")
    lines[motion + 4] = " ".join(["x" * 100000] + lines[motion + 4].split()[1:])
    bad = tmp_path / "huge.bvh"
    bad.write_text("\n".join(lines) + "\n")
    line = fails_cleanly(tmp_path, "blend", bad, SWING, expect=("huge.bvh:", "..."))
    assert len(line) < 300 + len(str(bad))


def test_deep_hierarchies_up_to_the_limit_round_trip_and_beyond_it_fail_at_ingest(tmp_path):
    import numpy as np

    from lsopa_cli.formats.bvh import read_bvh, write_bvh
    from lsopa_cli.skeleton import Skeleton
    from lsopa_cli.stages.ingest import MAX_JOINTS

    def chain(n):
        channels = [("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation")] + \
            [("Zrotation", "Xrotation", "Yrotation")] * (n - 1)
        offsets = np.tile([0.0, 1.0, 0.0], (n, 1))
        return Skeleton([f"j{i}" for i in range(n)], np.arange(-1, n - 1), offsets, channels,
                        {n - 1: np.array([0.0, 1.0, 0.0])}, 1.0)

    ok = tmp_path / "deep.bvh"
    write_bvh(ok, chain(MAX_JOINTS), np.zeros((3, 3 * MAX_JOINTS + 3)), 30.0)
    assert read_bvh(ok).skeleton.n_joints == MAX_JOINTS
    r = CliRunner().invoke(main, ["ingest", str(ok), "-o", str(tmp_path / "a.h5")])
    assert r.exit_code == 0, r.output
    too = tmp_path / "deeper.bvh"
    write_bvh(too, chain(MAX_JOINTS + 1), np.zeros((3, 3 * MAX_JOINTS + 6)), 30.0)
    r = CliRunner().invoke(main, ["ingest", str(too), "-o", str(tmp_path / "b.h5")])
    assert r.exit_code == 2 and f"at most {MAX_JOINTS}" in r.output and "Traceback" not in r.output


def test_write_errors_name_the_output_not_the_temp_file(tmp_path):
    import errno
    import os

    from lsopa_cli.fileio import atomic_write

    out = tmp_path / "o.txt"
    with pytest.raises(OSError) as err:
        with atomic_write(out) as fh:
            fh.write("x")
            raise OSError(errno.ENOSPC, "No space left on device", fh.name)
    assert err.value.filename == str(out) and not list(tmp_path.iterdir())
    if os.geteuid() != 0:                       # root writes into read-only folders anyway
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o500)
        with pytest.raises(OSError) as err:
            with atomic_write(ro / "o.txt") as fh:
                fh.write("x")
        assert err.value.filename == str(ro / "o.txt")


def test_non_utf8_file_names_work_or_fail_cleanly(tmp_path):
    import os

    name = os.fsdecode(b"caf\xe9.bvh")                 # a Latin-1 name on a UTF-8 system
    clip = tmp_path / name
    clip.write_bytes((SAMPLES / "swing.bvh").read_bytes())
    r = CliRunner().invoke(main, ["ingest", str(clip), "-o", str(tmp_path / "a.h5")])
    assert r.exit_code == 0, r.output
    shown = CliRunner().invoke(main, ["inspect", str(tmp_path / "a.h5")])
    assert "caf\\xe9.bvh" in shown.output
    r = CliRunner().invoke(main, ["ingest", str(tmp_path / os.fsdecode(b"gone\xff.bvh")), "-o", str(tmp_path / "b.h5")])
    assert r.exit_code == 2 and "no such file" in r.output and "Traceback" not in r.output
