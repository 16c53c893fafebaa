"""Release material: one version, the changelog, the citation file and the package metadata agree."""

from __future__ import annotations

import email
import importlib.metadata
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import wallfollow
import yaml

import sb3_cq

ROOT = Path(__file__).resolve().parents[1]


def _project() -> dict:
    with open(ROOT / "pyproject.toml", "rb") as file:
        return tomllib.load(file)["project"]


def test_both_packages_report_the_installed_distributions_version():
    installed = importlib.metadata.version("sb3-cq")
    assert sb3_cq.__version__ == installed
    assert wallfollow.__version__ == installed


def test_the_version_is_typed_only_in_pyproject():
    version = _project()["version"]
    for path in (ROOT / "sb3_cq" / "__init__.py", ROOT / "envs" / "wallfollow" / "__init__.py"):
        assert version not in path.read_text(), f"{path.name} types the version instead of reading it"


def test_the_changelogs_newest_entry_is_the_projects_version():
    headings = re.findall(r"^## (\S+)", (ROOT / "CHANGELOG.md").read_text(), flags=re.MULTILINE)
    assert headings[0] == _project()["version"]
    assert "0.1.0" in headings, "the first release's entry is kept"


def test_the_citation_file_names_this_version_and_the_paper():
    citation = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert citation["cff-version"] == "1.2.0" and citation["type"] == "software"
    assert str(citation["version"]) == _project()["version"]
    assert citation["license"] == _project()["license"] == "MIT"
    (paper,) = citation["references"]
    assert paper["title"] == "Continuous-Action Q-Learning" and paper["year"] == 2002
    assert [a["family-names"] for a in paper["authors"]] == ["Millán", "Posenato", "Dedieu"]
    # the README's BibTeX says the same
    readme = (ROOT / "README.md").read_text()
    assert f"volume  = {{{paper['volume']}}}" in readme
    assert f"pages   = {{{paper['start']}--{paper['end']}}}" in readme


def test_the_built_metadata_has_an_spdx_license_and_no_setuptools_warning(tmp_path):
    code = (
        "import sys; from setuptools import build_meta; "
        "print(build_meta.prepare_metadata_for_build_wheel(sys.argv[1]))"
    )
    done = subprocess.run(
        [sys.executable, "-c", code, str(tmp_path)], cwd=ROOT, capture_output=True, text=True, timeout=1800
    )
    assert done.returncode == 0, done.stderr
    assert "Warning" not in done.stderr + done.stdout, done.stderr
    dist_info = tmp_path / done.stdout.strip().splitlines()[-1]
    metadata = email.message_from_string((dist_info / "METADATA").read_text())
    assert metadata["License-Expression"] == "MIT" and metadata["License-File"] == "LICENSE"
    assert metadata["Version"] == _project()["version"]
    assert not [c for c in metadata.get_all("Classifier") or [] if c.startswith("License ::")]
    assert "Project-URL" not in metadata, "no project URLs until there is a public one"
