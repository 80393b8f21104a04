"""The architecture's seams: no stage module imports another (what they share lives in
lsopa_cli/stage_data/), and the package installs no data file it does not have."""

import ast
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "lsopa_cli"
STAGES = {"ingest", "init", "fit", "solve", "refit", "export"}


def test_no_stage_imports_another():
    for path in sorted((PKG / "stages").glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                module = (node.module or "").split(".")
                sibling = node.level == 1 and module[0] in STAGES
                absolute = node.level == 2 and module[:1] == ["stages"]
                named = node.level == 1 and not node.module and any(a.name in STAGES for a in node.names)
                assert not (sibling or absolute or named), f"{path.name} imports {'.' * node.level}{node.module}"


def test_every_file_in_the_package_is_installed():
    """A non-editable install copies the modules, and other files only where pyproject.toml's
    package-data lists them: every non-Python file in the package must be listed there, and
    every entry listed must match a file (a data file left out would be missing at run time)."""
    import fnmatch
    import tomllib

    spec = tomllib.loads((PKG.parent / "pyproject.toml").read_text())
    data = spec.get("tool", {}).get("setuptools", {}).get("package-data", {})
    for package, patterns in data.items():
        for pattern in patterns:
            assert list((PKG.parent / package.replace(".", "/")).glob(pattern)), f"{package}: {pattern} does not exist"
    files = [p for p in PKG.rglob("*") if p.is_file() and "__pycache__" not in p.parts]
    assert any(p.suffix == ".py" for p in files)
    for path in files:
        if path.suffix == ".py":
            continue
        package = ".".join(path.parent.relative_to(PKG.parent).parts)
        patterns = data.get(package, []) + data.get("*", [])
        assert any(fnmatch.fnmatch(path.name, p) for p in patterns), \
            f"{path.relative_to(PKG.parent)} is not in pyproject.toml's package-data: an install leaves it out"


def test_the_stage_table_names_every_stage_module_and_its_function():
    from lsopa_cli.stage_table import STAGES

    modules = {p.stem for p in (PKG / "stages").glob("*.py") if p.stem != "__init__"}
    assert {s.name for s in STAGES} == modules == STAGES_SET
    import importlib
    for stage in STAGES:
        module = importlib.import_module(f"lsopa_cli.stages.{stage.name}")
        assert stage.function is getattr(module, stage.name)
        assert callable(stage.function) and stage.function.__module__ == module.__name__   # its own, not a re-export
    # every artifact-writing stage's groups include the previous stage's (artifacts accumulate)
    written = [s for s in STAGES if s.schema]
    for before, after in zip(written, written[1:]):
        assert set(before.groups) - {"clip"} <= set(after.groups)


STAGES_SET = {"ingest", "init", "fit", "solve", "refit", "export"}


def test_only_the_runner_calls_a_stage_function():
    """The stage functions are called in lsopa_cli/pipeline.py alone (the stage table holds them):
    no other module imports one, imports a stage module whole, or takes a stage's `.function`."""
    allowed = {PKG / "pipeline.py", PKG / "stage_table.py"}
    for path in sorted(PKG.rglob("*.py")):
        if path in allowed or path.parent == PKG / "stages":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            where = f"{path.relative_to(PKG)}:{getattr(node, 'lineno', '?')}"
            if isinstance(node, ast.ImportFrom):
                parts = (node.module or "").split(".")
                names = {a.name for a in node.names}
                if parts[-1:] == ["stages"] or (node.level and not node.module and path.parent == PKG):
                    assert not names & STAGES, f"{where} imports a stage module"
                if len(parts) >= 2 and parts[-2] == "stages" and parts[-1] in STAGES:
                    assert parts[-1] not in names, f"{where} imports the stage function {parts[-1]}"
            elif isinstance(node, ast.Import):
                assert not any(a.name.startswith("lsopa_cli.stages.") for a in node.names), where
            elif isinstance(node, ast.Attribute):
                assert node.attr != "function", f"{where} takes a stage's function"
