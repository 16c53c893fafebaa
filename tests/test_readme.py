"""Every command and every Python block of README.md and of the docs/ pages is run, here or by the test
named for it (commands may be written ``.venv/bin/python ...``, as the pages tell a newcomer to).

Fenced ``bash`` blocks: each line is a command. ``python -m sb3_cq.zoo|watch|demo`` commands are run
here as written, in a fresh folder, with a smaller budget appended (later flags win in argparse:
``-n 300`` for train, ``--n-trials 2`` for -optimize, ``--steps`` for watch and demo); other commands must
be listed in :data:`COVERED` with the test that runs them. Fenced ``python`` blocks are run as written.
A command nobody runs fails :func:`test_every_command_is_run_somewhere`: add it here when you add it
to the README.
"""

from __future__ import annotations

import importlib
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
#: The pages whose commands and code blocks must run: the README, then every page of docs/.
PAGES = (README, *sorted((ROOT / "docs").glob("*.md")))
VENV_BIN = ".venv/bin/"

#: Commands run elsewhere (prefix -> who runs it, checked by test_covered_commands_are_real).
COVERED = {
    "make demo": "tests/test_demo.py runs `python -m sb3_cq.tools.demo`, the Makefile's demo recipe",
    "make test": ".ci/run runs exactly `make test` (the whole suite, this file included)",
    "tensorboard --logdir": "tests/test_tensorboard.py reads the event files; here: the executable exists",
    # the full suites are benchmarks (minutes to an hour): their code path runs on tiny specs in
    # tests/test_runner.py (run_local, run_ray, write_results, build_report), their committed
    # outputs are checked by tests/test_results.py
    # (the longer prefix first: the first match names who runs a command)
    "python -m benchmarks.suites.frozen": "tests/test_results.py::test_frozen_runs_the_suite_from_an_export",
    "python -m benchmarks.suites": "tests/test_runner.py::test_tiny_suite_pool_ray_and_report",
    "python -m benchmarks.report": "tests/test_results.py::test_paper_report_rebuilds_from_its_csvs",
    "python -m benchmarks.report.readme": (
        "tests/test_results.py::test_results_page_and_readme_summary_are_the_generated_ones"
    ),
    # benchmark scripts (minutes): their figures are in benchmarks/results/, their code is tested here
    "python -m benchmarks.scripts.reflex_calibration": (
        "tests/test_env_reflex.py (the calibration's recorded choice)"
    ),
    "python -m benchmarks.scripts.reflex_baseline": (
        "tests/test_env_commands.py::test_reflex_baseline_benchmark_runs"
    ),
    "python -m benchmarks.scripts.env_speed": "tests/test_env_commands.py::test_env_speed_benchmark_runs",
    "python -m benchmarks.scripts.regime": "tests/test_caq_learning.py (learning_check runs regime.run_one)",
    "python -m benchmarks.scripts.learning_check": "tests/test_caq_learning.py (the same check)",
    "python -m benchmarks.scripts.tune_caq": (
        "tests/test_zoo.py (the sampler); output: benchmarks/results/tuning/"
    ),
    "python -m benchmarks.fingerprint": "tests/test_determinism.py (the same seeds give the same run)",
    "python -m benchmarks.scripts.multi_env": "tests/test_multi_env.py (the same learner with n_envs > 1)",
    "python -m benchmarks.scripts.gym_reflexes": (
        "tests/test_gym_reflexes.py::test_benchmark_script_runs_and_the_readme_table_is_its_output"
    ),
}
#: Our commands that reach the Hugging Face Hub: run offline, against a mocked Hub, by another test.
HUB_SCRIPTS = {
    "push_to_hub": "tests/test_zoo_share.py::test_push_to_hub_then_load_from_hub_round_trip",
    "load_from_hub": "tests/test_zoo_share.py::test_push_to_hub_then_load_from_hub_round_trip",
}
#: Budget flags appended to our own commands so that they run in seconds (argparse: the last one wins).
SMALL_BUDGET = {
    ("sb3_cq.zoo", "train"): ["-n", "300", "--eval-freq", "-1"],
    ("sb3_cq.zoo", "optimize"): [
        "--n-trials",
        "2",
        "-n",
        "300",
        "--n-evaluations",
        "1",
        "--eval-episodes",
        "1",
    ],
    ("sb3_cq.zoo", "enjoy"): ["-n", "260", "--no-render"],
    ("sb3_cq.zoo", "record_video"): ["-n", "10"],
    ("sb3_cq.tools.watch", ""): ["--steps", "20"],
    ("sb3_cq.tools.demo", ""): ["--steps", "500", "--no-progress"],
}


def code_blocks(text: str) -> list[tuple[str, str, int]]:
    """The fenced code blocks of a Markdown text: (language, code, line number of the fence)."""
    blocks, language, lines, start = [], None, [], 0
    for number, line in enumerate(text.splitlines(), 1):
        fence = re.match(r"^```(\w*)\s*$", line)
        if fence and language is None:
            language, lines, start = fence.group(1), [], number
        elif line.startswith("```") and language is not None:
            blocks.append((language, "\n".join(lines), start))
            language = None
        elif language is not None:
            lines.append(line)
    return blocks


def _page(path: Path) -> str:
    return str(path.relative_to(ROOT))


def commands() -> list[tuple[str, str]]:
    """Every command line of the pages' bash blocks (comments stripped, a leading ``.venv/bin/`` dropped),
    with ``page:line`` of its block."""
    found = []
    for page in PAGES:
        for language, code, line in code_blocks(page.read_text()):
            if language not in ("bash", "sh", "shell", "console"):
                continue
            for command in code.replace("\\\n", " ").splitlines():
                command = command.split("  #")[0].strip()
                if command.startswith(VENV_BIN):
                    command = command[len(VENV_BIN) :]
                if command and not command.startswith("#"):
                    found.append((command, f"{_page(page)}:{line}"))
    return found


def _ours(command: str) -> tuple[str, list[str]] | None:
    """``(module, args)`` for ``python -m sb3_cq.<module> ...``, else None."""
    words = shlex.split(command)
    while words and re.fullmatch(r"[A-Z_]+=\S*", words[0]):  # VAR=value before the command
        words = words[1:]
    if words and words[0].startswith(VENV_BIN):
        words[0] = words[0][len(VENV_BIN) :]
    if (
        len(words) >= 3
        and words[0] in ("python", "python3")
        and words[1] == "-m"
        and words[2].startswith("sb3_cq.")
    ):
        return words[2], words[3:]
    return None


def _covered(command: str) -> str | None:
    return next((where for prefix, where in COVERED.items() if command.startswith(prefix)), None)


def test_readme_has_commands_and_python():
    assert len(commands()) >= 5
    assert any(language == "python" for language, _, _ in code_blocks(README.read_text()))
    readme_commands = [command for command, where in commands() if where.startswith("README.md")]
    assert readme_commands[:2] == ["make demo", "make test"]  # the two commands come first


def test_readme_is_a_front_page():
    assert len(README.read_text().splitlines()) <= 250
    for page in PAGES[1:]:
        assert f"](docs/{page.name})" in README.read_text(), f"the README does not link {page.name}"


def test_every_command_is_run_somewhere():
    orphans = [
        f"{where}: {command}" for command, where in commands() if not (_ours(command) or _covered(command))
    ]
    assert not orphans, "commands no test runs (add them to tests/test_readme.py):\n" + "\n".join(orphans)


def test_covered_commands_are_real():
    make = shutil.which("make")
    if make is not None:
        demo = subprocess.run([make, "-n", "demo"], cwd=ROOT, capture_output=True, text=True, check=False)
        assert "-m sb3_cq.tools.demo" in demo.stdout, demo.stdout + demo.stderr
        test = subprocess.run([make, "-n", "test"], cwd=ROOT, capture_output=True, text=True, check=False)
        assert "pytest" in test.stdout and "ruff check" in test.stdout, test.stdout + test.stderr
    assert "make test" in (ROOT / ".ci" / "run").read_text()
    assert (Path(sys.executable).parent / "tensorboard").exists(), "tensorboard is a runtime dependency"


def _run_ours(module: str, args: list[str]) -> None:
    if module == "sb3_cq.zoo":
        from sb3_cq.zoo import main

        script = "optimize" if "-optimize" in args or "--optimize-hyperparameters" in args else args[0]
        budget = SMALL_BUDGET.get((module, script), [])
        if script == "train" and "ppo" in args and "-params" not in args:
            budget = [*budget, "-params", "n_steps:32", "n_epochs:1"]  # PPO collects n_envs * n_steps
        main([*args, *budget])
    elif module in ("sb3_cq.tools.watch", "sb3_cq.tools.demo"):
        main = importlib.import_module(module).main
        main([*args, *SMALL_BUDGET[(module, "")]])
    else:
        pytest.fail(f"no budget rule for python -m {module}: add one to tests/test_readme.py")


def _model_for_watch(tmp_path: Path, args: list[str]) -> None:
    """The model file a watch command names, trained briefly (the README's comes from `make demo`)."""
    import wallfollow  # noqa: F401

    from sb3_cq import ContinuousActionQ

    model_path = tmp_path / args[0]
    if not model_path.exists():
        model_path.parent.mkdir(parents=True, exist_ok=True)
        model = ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", seed=0)
        model.learn(300)
        model.save(model_path)


def test_our_commands_run_as_written(tmp_path, monkeypatch):
    """All ``python -m sb3_cq...`` commands, in README order, in one fresh folder (enjoy needs a train)."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")  # the zoo's plot scripts: no window
    ours = [(_ours(command), command) for command, _ in commands() if _ours(command)]
    assert ours
    for (module, args), command in ours:
        if module == "sb3_cq.zoo" and args[0] in HUB_SCRIPTS:
            continue  # HUB_SCRIPTS says which test runs it
        if module == "sb3_cq.tools.watch":
            _model_for_watch(tmp_path, args)
        try:
            _run_ours(module, args)
        except SystemExit as error:  # argparse errors inside the zoo's scripts
            pytest.fail(f"`{command}` exited with {error.code}")
    if any(module == "sb3_cq.zoo" for (module, _), _ in ours):
        assert list(tmp_path.glob("logs/*/*/*.zip")), "the zoo commands wrote no model"
    import matplotlib.pyplot as plt

    plt.close("all")


def python_blocks() -> list[tuple[str, str]]:
    return [
        (code, f"{_page(page)}:{line}")
        for page in PAGES
        for language, code, line in code_blocks(page.read_text())
        if language == "python"
    ]


@pytest.mark.parametrize(("code", "where"), python_blocks(), ids=[where for _, where in python_blocks()])
def test_python_blocks_run(tmp_path, code, where):
    result = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, check=False, timeout=1800
    )
    assert result.returncode == 0, f"{where} failed:\n{result.stderr[-3000:]}"
