"""Config: the documented default file is the real default; bad keys, types and lengths fail."""

from pathlib import Path

import pytest
import yaml

from lsopa_cli.config import DEFAULTS, load_config, stage_config, config_sha256, with_frames
from lsopa_cli.errors import InputError

ROOT = Path(__file__).resolve().parents[1]


def test_default_yaml_documents_exactly_the_defaults():
    with open(ROOT / "configs" / "default.yaml") as fh:
        assert yaml.safe_load(fh) == DEFAULTS
    assert load_config(ROOT / "configs" / "default.yaml") == DEFAULTS


def _write(tmp_path, text):
    p = tmp_path / "c.yaml"
    p.write_text(text)
    return p


def test_partial_config_overrides_only_its_keys(tmp_path):
    cfg = load_config(_write(tmp_path, "fit:\n  lambda: balanced\nsolve:\n  frames: 10\n"))
    assert cfg["fit"]["lambda"] == "balanced"
    assert cfg["solve"]["frames"] == 10
    assert cfg["init"] == DEFAULTS["init"]


@pytest.mark.parametrize("text, key", [
    ("fit:\n  lamda: 1\n", "fit.lamda"),
    ("bogus: {}\n", "bogus"),
    ("fit:\n  alpha: [1, 2, 3]\n", "fit.alpha"),
    ("fit:\n  max_iter: ten\n", "fit.max_iter"),
    ("solve:\n  frames: 4\n  l: [1, 2, 3]\n", "solve.l"),
    ("solve:\n  theta: {schedule: wobble}\n", "solve.theta"),
    ("solve:\n  method: magic\n", "solve.method"),
    ("solve:\n  frames: 0\n", "solve.frames"),
    ("init:\n  q: 0\n", "init.q"),
    ("fit:\n  bounds: {alpha: [10, 1]}\n", "fit.bounds.alpha"),
    ("solve:\n  C: [1, 0]\n", "solve.C"),
    ("fit:\n  approximation: fitc\n", "fit.approximation"),
    ("fit:\n  inducing: 3\n", "fit.inducing"),
    ("fit:\n  inducing: 40.5\n", "fit.inducing"),
])
def test_bad_config_names_the_key(tmp_path, text, key):
    with pytest.raises(InputError) as err:
        load_config(_write(tmp_path, text))
    assert key in str(err.value)
    assert "c.yaml" in str(err.value)


def test_invalid_yaml_gives_the_line(tmp_path):
    with pytest.raises(InputError) as err:
        load_config(_write(tmp_path, "fit:\n  lambda: [1,\n  beta: 2\n"))
    assert "c.yaml:" in str(err.value)


def test_frames_override_checks_list_lengths(tmp_path):
    cfg = load_config(_write(tmp_path, "solve:\n  frames: 3\n  l: [1, 2, 1]\n"))
    with pytest.raises(InputError, match="solve.l"):
        with_frames(cfg, 5)
    with pytest.raises(InputError, match="frames"):
        with_frames(cfg, 0)
    assert with_frames(load_config(None), 7)["solve"]["frames"] == 7


def test_stage_config_hash_changes_only_with_its_sections():
    base = load_config(None)
    edited = load_config(None)
    edited["solve"]["frames"] = 20
    assert config_sha256(stage_config(base, "fit")) == config_sha256(stage_config(edited, "fit"))
    assert config_sha256(stage_config(base, "solve")) != config_sha256(stage_config(edited, "solve"))
    assert set(stage_config(base, "refit")) == {"fit", "refit"}


def test_transition_length_is_limited_to_ten_seconds():
    from lsopa_cli.config import load_config, with_frames

    assert with_frames(load_config(None), 300)["solve"]["frames"] == 300      # 10 s at 30 fps
    with pytest.raises(InputError, match=r"2000 is 66.7 s .* 10 s limit \(300 frames\).* at least 3 min"):
        with_frames(load_config(None), 2000)


def test_schedules_are_checked_by_the_solver_rules_one_spelling():
    import copy

    from lsopa_cli.config import validate

    config = load_config(None)
    bad = copy.deepcopy(config)
    bad["solve"]["theta"] = {"schedule": "constant", "value": 0}       # a cone of 0 degrees
    with pytest.raises(InputError, match=r"solve.theta.*must be > 0"):
        validate(bad, "c.yaml")
    bad["solve"]["theta"] = {"name": "constant", "value": 45}          # the old spelling
    with pytest.raises(InputError, match=r"solve.theta.*unknown schedule name"):
        validate(bad, "c.yaml")
    ok = copy.deepcopy(config)
    ok["solve"]["theta"] = {"schedule": "constant", "value": 1.0, "unit": "rad"}
    validate(ok, "c.yaml")


def test_every_config_section_has_its_own_check_and_every_stage_section_is_checked():
    from lsopa_cli.config import DEFAULTS, SECTION_CHECKS
    from lsopa_cli.stage_table import STAGES

    assert set(SECTION_CHECKS) == set(DEFAULTS)
    assert {s for stage in STAGES for s in stage.sections} <= set(SECTION_CHECKS)


def test_a_section_check_rejects_its_own_bad_key_alone():
    import copy

    import pytest

    from lsopa_cli.config import DEFAULTS, SECTION_CHECKS
    from lsopa_cli.errors import InputError

    bad = copy.deepcopy(DEFAULTS)
    bad["export"]["precision"] = 0
    for name, check in SECTION_CHECKS.items():
        if name == "export":
            with pytest.raises(InputError, match="export.precision"):
                check(bad, "x.yaml")
        else:
            check(bad, "x.yaml")   # the other sections do not look at export
