"""The CMU frame-rate table: AMCs of trials recorded at 60 fps are read at 60, others at 120 with
a note; a CMU BVH whose header disagrees with the table is flagged."""

import csv
from pathlib import Path

import pytest

from lsopa_cli.formats.cmu_rates import SIXTY_FPS, amc_rate, cmu_trial

CMU = Path(__file__).resolve().parents[3] / "shared" / "data" / "cmu"


def test_table_facts_and_names():
    assert amc_rate("x/60/60_12.amc")[0] == 60.0 and "60 fps" in amc_rate("60_12.amc")[1]
    assert amc_rate("136_19.amc")[0] == 60.0 and amc_rate("136_18.amc")[0] == 120.0
    fps, note = amc_rate("02_01.amc")
    assert fps == 120.0 and "assumed" in note
    assert amc_rate("walk.amc")[0] == 120.0 and cmu_trial("walk.amc") is None
    assert cmu_trial("79_96.amc") == (79, 96) and amc_rate("79_96.amc")[0] == 60.0


def test_table_is_the_framerate_column_of_cmu_trials_csv(cmu):
    rows = list(csv.DictReader(open(CMU / "cmu-trials.csv", newline="")))
    listed = {(int(r["Subject"]), int(r["Trial #"])) for r in rows if r["framerate"].strip() == "60"}
    table = {(s, t) for s, spans in SIXTY_FPS.items() for a, b in spans for t in range(a, b + 1)}
    assert table == listed and len(table) == 326


def test_ingest_reads_the_60_fps_salsa_at_60_and_warns_on_its_bvh_header(cmu, tmp_path):
    from lsopa_cli.config import load_config
    from lsopa_cli.stages.ingest import ingest

    said = []
    clip, _ = ingest(str(CMU / "60/60_12.amc"), load_config(None), warn=said.append)
    assert clip.motion.fps == 60.0 and "60 fps" in said[0]
    said.clear()
    clip, _ = ingest(str(CMU / "60/60_12.bvh"), load_config(None), warn=said.append)
    assert clip.motion.fps == pytest.approx(120.0, rel=1e-3)      # the header, as the user gave it
    assert any("--fps 60" in s for s in said)
    said.clear()
    clip, _ = ingest(str(CMU / "60/60_12.bvh"), load_config(None), fps=60.0, warn=said.append)
    assert clip.motion.fps == 60.0 and not any("--fps 60" in s for s in said)


def test_a_clip_too_fast_for_its_stated_rate_is_flagged():
    from lsopa_cli.config import load_config
    from lsopa_cli.stages.ingest import FAST_M_S, ingest, joint_speed_p99, read_clip

    walk = Path(__file__).resolve().parents[2] / "data_samples" / "walk.bvh"
    motion, _ = read_clip(str(walk))
    speed = joint_speed_p99(motion)
    assert 0.5 < speed < FAST_M_S / 2                          # a walk at its own rate
    said = []
    ingest(str(walk), load_config(None), warn=said.append)
    assert not any("m/s" in s for s in said)
    fast = motion.fps * FAST_M_S / speed * 1.1                 # a header claiming too high a rate
    ingest(str(walk), load_config(None), fps=fast, warn=said.append)
    assert any("frame rate right" in s for s in said)
