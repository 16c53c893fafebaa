"""Run a suite from a frozen copy of a commit, so that nothing edited in the work tree during a long
run reaches it (the runs of one suite then all use the same code).

    python -m benchmarks.suites.frozen paper [--commit HEAD] [suite options ...]

Exports the commit with ``git archive`` into a temporary folder, puts that copy first on ``PYTHONPATH``
(ahead of the editable install of ``sb3_cq`` and ``wallfollow``), names the commit in
``BENCH_CODE_COMMIT`` (written into the report's header), and runs ``python -m benchmarks.suites`` there
with ``--out`` pointing back into this tree's ``benchmarks/results/<suite>/`` (``python -m
benchmarks.suite`` in a commit from before benchmarks/ was split by role, which had that module).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from benchmarks.paths import ROOT


def suite_module(tree: Path) -> str:
    """The module that runs a suite in the exported ``tree``: ``benchmarks.suites``, or ``benchmarks.suite``
    in a commit from before benchmarks/ was split by role."""
    split = (tree / "benchmarks" / "suites" / "__main__.py").exists()
    return "benchmarks.suites" if split else "benchmarks.suite"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks.suites.frozen", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("suite")
    parser.add_argument("--commit", default="HEAD", help="the commit to export (default: HEAD)")
    args, rest = parser.parse_known_args(argv)
    commit = subprocess.run(
        ["git", "rev-parse", "--verify", f"{args.commit}^{{commit}}"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    if commit.returncode != 0:
        parser.error(f"--commit {args.commit!r} is not a commit of {ROOT}: {commit.stderr.strip()}")
    sha = commit.stdout.strip()
    if "--out" not in rest:
        rest += ["--out", str(ROOT / "benchmarks" / "results" / args.suite)]
    with tempfile.TemporaryDirectory(prefix=f"sb3cq-{sha[:8]}-") as tmp:
        archive = subprocess.run(["git", "archive", sha], cwd=ROOT, capture_output=True, check=True)
        subprocess.run(["tar", "-x", "-C", tmp], input=archive.stdout, check=True)
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join([tmp, str(Path(tmp) / "envs"), env.get("PYTHONPATH", "")]).rstrip(
            os.pathsep
        )
        env["BENCH_CODE_COMMIT"] = sha
        print(f"running suite {args.suite!r} from an export of {sha[:12]} in {tmp}", flush=True)
        return subprocess.run(
            [sys.executable, "-m", suite_module(Path(tmp)), args.suite, *rest], cwd=tmp, env=env, check=False
        ).returncode


if __name__ == "__main__":
    raise SystemExit(main())
