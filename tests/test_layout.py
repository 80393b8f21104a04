"""The architecture's seams: no stage module imports another (what they share lives in
lsopa_cli/stage_data.py), and the package installs no data file it does not have."""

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


def test_package_data_entries_are_real_files():
    import tomllib

    spec = tomllib.loads((PKG.parent / "pyproject.toml").read_text())
    data = spec.get("tool", {}).get("setuptools", {}).get("package-data", {})
    for package, files in data.items():
        for name in files:
            assert list((PKG.parent / package.replace(".", "/")).glob(name)), f"{package}: {name} does not exist"
