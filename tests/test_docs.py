"""The generated references are current: docs/cli.md and docs/config.md are regenerated in
memory (from the click commands and from configs/default.yaml) and compared with the checked-in
copies; and they cover every command, option and config key."""

from pathlib import Path

from lsopa_cli import docgen

REPO = Path(__file__).resolve().parents[1]


def test_checked_in_references_are_current():
    for rel, text in docgen.references().items():
        path = REPO / rel
        current = path.read_text(encoding="utf-8") if path.is_file() else ""
        assert current == text, (f"{rel} is stale (a CLI option, a help text or configs/default.yaml "
                                 f"changed): run `{docgen.REGENERATE}` and commit the result")


def test_references_cover_every_command_option_and_key():
    from lsopa_cli.cli import main
    from lsopa_cli.config import DEFAULTS

    cli_doc = docgen.cli_reference()
    for name, command in main.commands.items():
        assert f"## `lsopa {name}`" in cli_doc
        for param in command.params:
            for opt in getattr(param, "opts", []):
                if opt.startswith("-"):
                    assert opt in cli_doc, f"lsopa {name} {opt}"

    config_doc = docgen.config_reference()

    def leaves(d, prefix=""):
        for k, v in d.items():
            if isinstance(v, dict) and not (k in ("l", "theta") and "schedule" in v):
                yield from leaves(v, f"{prefix}{k}.")
            else:
                yield f"{prefix}{k}"

    for key in leaves(DEFAULTS):
        assert f"`{key}` = `" in config_doc, f"{key} is in the config but not in docs/config.md"
