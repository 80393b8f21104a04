"""The methods' registry: its table agrees with the methods, and naming them imports none."""

import subprocess
import sys

from lsopa_cli.transition import methods


def test_the_table_agrees_with_every_method():
    assert set(methods.REGISTRY) == set(methods.TABLE) and len(methods.REGISTRY) == len(methods.NAMES)
    for name in methods.NAMES:
        method = methods.get(name)
        assert method.name == name
        assert methods.uses_model(name) == method.uses_model
        assert methods.REGISTRY[name] is method


def test_checking_a_method_name_imports_no_method(tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("solve:\n  method: hermite\n")
    code = (f"import sys; from lsopa_cli.config import load_config; load_config({str(cfg)!r}); "
            "print(sorted(m for m in sys.modules if m.startswith('lsopa_cli.transition.methods.')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "['lsopa_cli.transition.methods.base']"
