"""A message's hint names an option of the command that printed it: `ingest` has --asf and
--fps, `blend` and `plot` have --asf-a/--asf-b and --fps-a/--fps-b, and `plot` has no
--keep-tpose (only the config key)."""

import re
import shutil
from pathlib import Path

from click.testing import CliRunner

from lsopa_cli.cli import main
from lsopa_cli.config import load_config
from lsopa_cli.errors import ClipOptions
from lsopa_cli.stages.ingest import ingest

SAMPLES = Path(__file__).resolve().parents[1] / "data_samples"
WALK, SWING = SAMPLES / "walk.bvh", SAMPLES / "swing.bvh"


def _error(*args) -> str:
    result = CliRunner().invoke(main, [str(a) for a in args])
    assert result.exit_code == 2, result.output
    return [line for line in result.output.splitlines() if line.startswith("lsopa: error:")][0]


def _options(text: str) -> set[str]:
    return set(re.findall(r"--[a-z][a-z-]*[a-z]", text))


def _amc_without_asf(tmp_path) -> Path:
    amc = tmp_path / "walk.amc"
    shutil.copy(SAMPLES / "walk.amc", amc)     # no walk.asf next to it
    return amc


def test_missing_asf_names_the_commands_own_option(tmp_path):
    amc = _amc_without_asf(tmp_path)
    line = _error("ingest", amc, "-o", tmp_path / "a.h5")
    assert "walk.asf" in line and _options(line) == {"--asf"}, line
    line = _error("blend", amc, SWING, "-o", tmp_path / "o.bvh")
    assert "walk.asf" in line and _options(line) == {"--asf-a"}, line
    line = _error("blend", SWING, amc, "-o", tmp_path / "o.bvh")
    assert _options(line) == {"--asf-b"}, line
    line = _error("plot", WALK, amc, "-o", tmp_path / "plots")
    assert _options(line) == {"--asf-b"}, line


def test_option_errors_name_blends_options(tmp_path):
    line = _error("blend", WALK, SWING, "--fps-b", "5000", "-o", tmp_path / "o.bvh")
    assert _options(line) == {"--fps-b"}, line
    line = _error("blend", WALK, SWING, "--asf-a", SAMPLES / "walk.asf", "-o", tmp_path / "o.bvh")
    assert _options(line) == {"--asf-a"}, line
    line = _error("ingest", WALK, "--fps", "0.5", "-o", tmp_path / "a.h5")
    assert _options(line) == {"--fps"}, line


def test_warnings_name_the_given_options(cmu):
    config = load_config(None)
    # a take with an added T-pose: plot has no --keep-tpose, only the config key
    said = []
    ingest(str(cmu / "94" / "94_04.bvh"), config, warn=said.append,
           options=ClipOptions.of_clip("a", keep_tpose_flag=False))
    tpose = [m for m in said if "T-pose" in m]
    assert tpose and "ingest.keep_tpose: true" in tpose[0] and _options(tpose[0]) == {"--config"}, said
    # a walk read at 10x its rate moves far too fast: the hint names blend's option for clip B
    said = []
    ingest(str(WALK), config, fps=1000.0, warn=said.append, options=ClipOptions.of_clip("b"))
    fast = [m for m in said if "too fast" in m or "m/s" in m]
    assert fast and _options(fast[0]) == {"--fps-b"}, said
