"""The layers of docs/architecture.md: the algorithm never imports the environment."""

import subprocess
import sys

import pytest

CORE_MODULES = ["sb3_cq", "sb3_cq.itpm", "sb3_cq.learners", "sb3_cq.caq"]


@pytest.mark.parametrize("module", CORE_MODULES)
def test_core_does_not_import_wallfollow(module):
    code = (
        "import importlib, importlib.util, sys\n"
        f"if importlib.util.find_spec({module!r}) is None: raise SystemExit(3)\n"
        f"importlib.import_module({module!r})\n"
        "raise SystemExit(1 if 'wallfollow' in sys.modules else 0)\n"
    )
    result = subprocess.run([sys.executable, "-c", code], check=False)
    if result.returncode == 3:
        pytest.skip(f"{module} does not exist yet")
    assert result.returncode == 0, f"importing {module} imported wallfollow"
