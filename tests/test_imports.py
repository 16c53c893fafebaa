"""``import sb3_cq`` is light: its public names, and torch, SB3 and numba behind them, load on first use."""

from __future__ import annotations

import importlib
import subprocess
import sys

import pytest

import sb3_cq


def test_import_sb3_cq_loads_neither_torch_nor_sb3_nor_numba():
    code = (
        "import sys, sb3_cq, wallfollow\n"
        "heavy = {'torch', 'stable_baselines3', 'rl_zoo3'} & set(sys.modules)\n"
        "numba = 'numba' in sys.modules and 'sb3_cq.map.kernels' in sys.modules\n"
        "raise SystemExit(f'{sorted(heavy)} {numba}' if heavy or numba else 0)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=1800)
    assert done.returncode == 0, done.stdout + done.stderr


@pytest.mark.parametrize("name", sorted(sb3_cq._EXPORTS))
def test_each_public_name_is_its_defining_modules_object(name):
    module = importlib.import_module(sb3_cq._EXPORTS[name])
    assert getattr(sb3_cq, name) is getattr(module, name)
    assert name in sb3_cq.__all__ and name in dir(sb3_cq)


def test_all_lists_exactly_the_lazy_names_and_the_version():
    assert set(sb3_cq.__all__) == {*sb3_cq._EXPORTS, "__version__"}


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'ContinuousActionQQ'"):
        sb3_cq.ContinuousActionQQ  # noqa: B018
