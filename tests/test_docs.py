"""The docs site (``make docs``): Sphinx builds the guide pages and the API reference from the docstrings
offline with warnings as errors, and a real headless browser (Debian's chromium) renders its pages.

The build needs the ``docs`` extra (part of ``test``); the browser tests need ``chromium`` on PATH, which
``.ci/run`` installs and then requires (``SB3_CQ_REQUIRE_BROWSER=1``: a missing browser fails there
instead of skipping).
"""

from __future__ import annotations

import importlib.util
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
sys.path.insert(0, str(DOCS / "_ext"))

from repo_docs import normalize_docstring, rewrite_outside_links  # noqa: E402  (docs/_ext, not a package)

# Subprocess time-outs only guard against a hang; they are never a speed check.
HANG_GUARD_S = 600.0
MISSING_EXTRA = [
    name for name in ("sphinx", "myst_parser", "sphinx_rtd_theme") if importlib.util.find_spec(name) is None
]
NO_EXTRA = f"the docs extra is not installed (no {', '.join(MISSING_EXTRA)}): pip install -e '.[docs]'"
needs_docs_extra = pytest.mark.skipif(bool(MISSING_EXTRA), reason=NO_EXTRA)
# The Read the Docs theme's colours: the sidebar's background and its header's blue.
RTD_SIDEBAR = (52, 49, 49)
RTD_BLUE = (41, 128, 185)


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    """The site as ``make docs`` builds it (fresh environment, warnings as errors)."""
    if MISSING_EXTRA:
        pytest.skip(NO_EXTRA)
    out = tmp_path_factory.mktemp("site")
    result = subprocess.run(
        [sys.executable, "-m", "sphinx", "-E", "-W", "--keep-going", "-q", "-b", "html", str(DOCS), str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=HANG_GUARD_S,
        check=False,
    )
    assert result.returncode == 0, result.stderr[-5000:]
    assert result.stderr.strip() == "", result.stderr[-5000:]  # -q: anything printed is a warning
    return out


@needs_docs_extra
def test_every_guide_page_is_in_the_site(site):
    for page in sorted(DOCS.glob("*.md")):
        assert (site / f"{page.stem}.html").is_file(), page.name
    index = (site / "index.html").read_text()
    for page in sorted(DOCS.glob("*.md")):
        assert f'href="{page.stem}.html"' in index, f"the index does not link {page.name}"


@needs_docs_extra
def test_the_api_reference_is_built_from_the_docstrings(site):
    caq = (site / "api" / "caq.html").read_text()
    # The class, its constructor's :param: fields (rendered as a parameter list) and its methods.
    assert 'id="sb3_cq.caq.caq.ContinuousActionQ"' in caq
    for parameter in ("receptive_field", "initial_q", "trace_decay", "reward_mode"):
        assert re.search(rf"<strong>{parameter}</strong>", caq), parameter
    assert 'id="sb3_cq.caq.caq.ContinuousActionQ.learn"' in caq
    assert 'id="sb3_cq.caq.policies.ITPMPolicy"' in caq
    env = (site / "api" / "wallfollow.html").read_text()
    # The env's Gymnasium-style Markdown sections and table, as rubrics and a table, not raw text.
    assert '<p class="rubric">Observation Space</p>' in env
    assert "sector centre (from heading, counter-clockwise)</p></th>" in env
    assert "## Action Space" not in env and "|-------|" not in env
    callbacks = (site / "api" / "callbacks.html").read_text()
    assert 'id="sb3_cq.tools.callbacks.TrajectoryImageCallback"' in callbacks


@needs_docs_extra
def test_links_out_of_docs_are_downloads_that_exist(site):
    results = (site / "results.html").read_text()
    links = re.findall(r'href="(_downloads/[^"]+)"', results)
    assert any(link.endswith("/report.md") for link in links), links
    for link in links:
        assert (site / link).is_file(), link


def test_docstring_headings_tables_and_bars_become_rest():
    lines = [
        "The robot.",
        "",
        "## Observation Space",
        "",
        "| index | unit |",
        "|-------|------|",
        "| i     | d_i [m] |",
        "",
        "+0.1 if |a| <= 5°; ``x | y`` stays.",
        ":param a: the action",
        "    in degrees",
        "Table 1 gives the defaults.",
        "",
        "Example::",
        "",
        "    |a|",
    ]
    out = normalize_docstring(lines)
    assert ".. rubric:: Observation Space" in out and "## Observation Space" not in out
    assert out[out.index(".. list-table::") + 1] == "   :header-rows: 1"
    assert "   * - index" in out and "     - unit" in out and "     - d_i [m]" in out
    assert r"+0.1 if \|a\| <= 5°; ``x | y`` stays." in out  # not inside an inline literal
    # The field list ends with a blank line before the paragraph; the literal block is left alone.
    at = out.index("Table 1 gives the defaults.")
    assert out[at - 1] == "" and out[at - 2] == "    in degrees"
    assert out[-1] == "    |a|"


def test_links_out_of_docs_are_rewritten(tmp_path):
    docs = tmp_path / "docs"
    docs.mkdir()
    (tmp_path / "bench").mkdir()
    (tmp_path / "bench" / "report.md").write_text("# r\n")
    (docs / "other.md").write_text("# o\n")
    text = (
        "[a report](../bench/report.md), [a folder](../bench), [a page](other.md#x), "
        "[the web](https://example.org/a.md), [an anchor](#here), [missing](../nothing.md)"
    )
    out = rewrite_outside_links(text, docs / "page.md", docs)
    assert out == (
        "[a report](path:../bench/report.md), a folder (`bench/`), [a page](other.md#x), "
        "[the web](https://example.org/a.md), [an anchor](#here), [missing](../nothing.md)"
    )


def _browser() -> str:
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    if found is None:
        message = "no chromium on PATH (apt-get install chromium; .ci/run installs it)"
        if os.environ.get("SB3_CQ_REQUIRE_BROWSER"):
            pytest.fail(message + " but SB3_CQ_REQUIRE_BROWSER is set")
        pytest.skip(message)
    return found


def _chromium(tmp_path: Path, *args: str) -> subprocess.CompletedProcess[str]:
    """Headless chromium with the flags that work as root on a closed network, a fresh profile each time."""
    profile = tmp_path / f"profile-{len(list(tmp_path.glob('profile-*')))}"
    profile.mkdir()
    flags = [
        "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        f"--user-data-dir={profile}", "--window-size=1280,1000", "--hide-scrollbars",
    ]  # fmt: skip
    return subprocess.run(
        [_browser(), *flags, *args], capture_output=True, text=True, timeout=HANG_GUARD_S, check=False
    )


@needs_docs_extra
@pytest.mark.parametrize(
    ("page", "title", "shown"),
    [
        ("index.html", "sb3-cq: continuous-action Q-learning for Stable-Baselines3", "Guide"),
        ("api/caq.html", "The algorithm: ContinuousActionQ", "sb3_cq.caq.caq.ContinuousActionQ"),
    ],
)
def test_a_real_browser_renders_the_page(site, tmp_path, page, title, shown):
    import imageio.v3 as iio

    url = (site / page).as_uri()
    dom = _chromium(tmp_path, "--dump-dom", url)
    assert dom.returncode == 0, dom.stderr[-3000:]
    assert f"<title>{title} — sb3-cq" in dom.stdout.replace("&mdash;", "—")
    text = re.sub(r"<[^>]+>", "", dom.stdout)  # the rendered page's text, the markup removed
    assert shown in text
    png = tmp_path / "page.png"
    shot = _chromium(tmp_path, f"--screenshot={png}", url)
    assert shot.returncode == 0 and png.is_file(), shot.stderr[-3000:]
    image = iio.imread(png)[..., :3]
    assert image.shape[:2] == (1000, 1280)
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 200, "the page is (nearly) blank"
    # The theme's stylesheet loaded offline: its dark sidebar on the left, its blue header above it.
    sidebar = image[:, :250].reshape(-1, 3)
    colours, counts = np.unique(sidebar, axis=0, return_counts=True)
    assert tuple(colours[counts.argmax()]) == RTD_SIDEBAR
    assert (np.abs(image[:80, :250].astype(int) - RTD_BLUE).sum(axis=-1) == 0).mean() > 0.3
    # The text column: dark glyphs on the light page (the title is drawn, not just the background).
    content = image[80:400, 320:1000].astype(int)
    assert (content.sum(axis=-1) < 200).mean() > 0.005
