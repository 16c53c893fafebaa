"""The library's and the environment's functions take named structures, not long argument lists (issue 19)."""

from __future__ import annotations

import ast
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
MAX_PARAMETERS = 10  # positional + keyword-only, without self/cls; __init__ is exempt
MAX_TUPLE = 3  # a function returning more values returns a NamedTuple
# Gymnasium's API: step() returns (observation, reward, terminated, truncated, info); SB3's VecEnv step
# returns (observations, rewards, dones, infos), which learn()'s env steppers mirror
API_TUPLES = {
    ("envs/wallfollow/env.py", "step"),
    ("sb3_cq/wrappers/action_repeat.py", "step"),  # Gymnasium wrappers
    ("sb3_cq/wrappers/residual.py", "step"),
    ("sb3_cq/wrappers/failures.py", "step"),
    ("sb3_cq/caq/stepping.py", "one_env_step"),
    ("sb3_cq/caq/stepping.py", "checked_vec_env_step"),
}


def _functions(root: str):
    for path in sorted((ROOT / root).rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                yield path.relative_to(ROOT).as_posix(), node


@pytest.mark.parametrize("root", ["envs", "sb3_cq"])
def test_no_function_takes_more_than_ten_parameters(root):
    long = []
    for path, fn in _functions(root):
        a = fn.args
        k = len(a.posonlyargs) + len(a.args) + len(a.kwonlyargs)
        k -= 1 if a.args and a.args[0].arg in ("self", "cls") else 0
        if k > MAX_PARAMETERS and fn.name != "__init__":
            long.append(f"{path}:{fn.lineno} {fn.name} ({k} parameters)")
    assert not long, long


@pytest.mark.parametrize("root", ["envs", "sb3_cq"])
def test_no_function_returns_a_plain_tuple_of_more_than_three(root):
    wide = [
        f"{path}:{ret.lineno} {fn.name} ({len(ret.value.elts)} values)"
        for path, fn in _functions(root)
        if (path, fn.name) not in API_TUPLES
        for ret in ast.walk(fn)
        if isinstance(ret, ast.Return) and isinstance(ret.value, ast.Tuple)
        if len(ret.value.elts) > MAX_TUPLE
    ]
    assert not wide, wide
