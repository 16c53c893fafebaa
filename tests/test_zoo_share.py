"""Sharing a CAQ run the zoo's way: record_video, push_to_hub and load_from_hub (the Hub mocked over HTTP)."""

from __future__ import annotations

import base64
import hashlib
import json
import re
from pathlib import Path

import gymnasium as gym
import httpx2
import imageio.v3 as iio
import numpy as np
import pytest
import yaml
from huggingface_hub import constants as hub_constants
from huggingface_hub.utils import _http as hub_http

from sb3_cq import ContinuousActionQ
from sb3_cq.zoo import main

ENV_ID = "WallFollowing-v1"
ORGA = "someone"
REPO = f"{ORGA}/caq-{ENV_ID}"
# what rl_zoo3's enjoy and record_video pass to every load (rl_zoo3/record_video.py)
ZOO_PLACEHOLDERS = {"learning_rate": 0.0, "lr_schedule": lambda _: 0.0, "clip_range": lambda _: 0.0}


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> Path:
    """A CAQ run of one episode in RL Zoo's folders: logs/caq/WallFollowing-v1_1/."""
    logs = tmp_path_factory.mktemp("share") / "logs"
    main(["train", "--algo", "caq", "--env", ENV_ID, "-n", "250", "--seed", "0", "-f", str(logs)])
    return logs / "caq" / f"{ENV_ID}_1"


def _observations(n: int = 8) -> np.ndarray:
    env = gym.make(ENV_ID)
    obs, _ = env.reset(seed=3)
    rows = []
    for _ in range(n):
        rows.append(obs)
        obs, *_ = env.step(env.action_space.sample())
    return np.array(rows)


def test_load_ignores_rl_zoos_placeholder_custom_objects(run):
    saved = ContinuousActionQ.load(run / f"{ENV_ID}.zip")
    model = ContinuousActionQ.load(run / f"{ENV_ID}.zip", custom_objects=dict(ZOO_PLACEHOLDERS))
    assert model.lr_schedule(1.0) == saved.lr_schedule(1.0) > 0
    assert model.lr_schedule(0.5) == saved.lr_schedule(0.5)
    assert not hasattr(model, "clip_range")
    # a value of the caller's own still replaces the saved one
    changed = ContinuousActionQ.load(run / f"{ENV_ID}.zip", custom_objects={"learning_rate": 0.05})
    assert changed.learning_rate == 0.05


def test_record_video_writes_the_zoos_video_file(run, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    main(["record_video", "--algo", "caq", "--env", ENV_ID, "-f", str(run.parents[1]), "-n", "12"])
    video = run / "videos" / f"final-model-caq-{ENV_ID}-step-0-to-step-12.mp4"
    assert video.is_file(), sorted(p.name for p in (run / "videos").iterdir())
    frames = iio.imread(video, plugin="pyav") if _has_pyav() else iio.imread(video)
    frame = gym.make(ENV_ID, render_mode="rgb_array")
    frame.reset(seed=0)
    height, width, _ = frame.render().shape
    assert len(frames) >= 12 and frames.shape[1:3] == (height, width)
    assert frames.std() > 0, "the video is blank"


def _has_pyav() -> bool:
    try:
        import av  # noqa: F401
    except ImportError:
        return False
    return True


class FakeHub:
    """The Hugging Face Hub's HTTP endpoints that push_to_hub and load_from_hub use, in memory."""

    def __init__(self) -> None:
        self.repos: dict[str, dict[str, bytes]] = {}
        self.sha = "0" * 40

    def __call__(self, request: httpx2.Request) -> httpx2.Response:
        path = request.url.path
        if request.method == "POST" and path == "/api/repos/create":
            body = json.loads(request.content)
            repo_id = f"{body['organization']}/{body['name']}" if body.get("organization") else body["name"]
            self.repos.setdefault(repo_id, {})
            return httpx2.Response(200, json={"url": f"https://huggingface.co/{repo_id}", "name": repo_id})
        if match := re.fullmatch(r"/api/models/(.+?)/revision/([^/]+)", path):
            files = self.repos.get(match[1])
            if files is None:
                return httpx2.Response(404, headers={"X-Error-Code": "RepoNotFound"})
            siblings = [{"rfilename": name} for name in files]
            return httpx2.Response(200, json={"id": match[1], "sha": self.sha, "siblings": siblings})
        if request.method == "POST" and path == "/api/validate-yaml":  # the card's metadata header
            return httpx2.Response(200, json={})
        if match := re.fullmatch(r"/api/models/(.+?)/tree/([^/]+)", path):
            files = self.repos.get(match[1], {})
            tree = [{"type": "file", "path": name, "size": len(data)} for name, data in files.items()]
            return httpx2.Response(200, json=tree)
        if match := re.fullmatch(r"/api/models/(.+?)/preupload/([^/]+)", path):
            names = [file["path"] for file in json.loads(request.content)["files"]]
            modes = [{"path": name, "uploadMode": "regular", "shouldIgnore": False} for name in names]
            return httpx2.Response(200, json={"files": modes})
        if match := re.fullmatch(r"/api/models/(.+?)/commit/([^/]+)", path):
            for line in request.content.decode().splitlines():
                item = json.loads(line)
                if item["key"] == "file":
                    value = item["value"]
                    self.repos[match[1]][value["path"]] = base64.b64decode(value["content"])
            url = f"https://huggingface.co/{match[1]}/commit/{self.sha}"
            return httpx2.Response(200, json={"commitUrl": url, "commitOid": self.sha})
        if match := re.fullmatch(r"/(.+?/.+?)/resolve/([^/]+)/(.+)", path):
            content = self.repos.get(match[1], {}).get(match[3])
            if content is None:
                missing = {"X-Error-Code": "EntryNotFound", "X-Repo-Commit": self.sha}
                return httpx2.Response(404, headers=missing)
            headers = {
                "X-Repo-Commit": self.sha,
                "ETag": f'"{hashlib.sha1(content).hexdigest()}"',
                "Content-Length": str(len(content)),
            }
            return httpx2.Response(200, headers=headers, content=b"" if request.method == "HEAD" else content)
        return httpx2.Response(500, json={"error": f"FakeHub does not serve {request.method} {path}"})


@pytest.fixture
def hub(monkeypatch, tmp_path):
    fake = FakeHub()
    transport = httpx2.MockTransport(fake)  # every request of huggingface_hub's client ends here
    hub_http.set_client_factory(lambda: httpx2.Client(transport=transport, follow_redirects=True))
    monkeypatch.setattr(hub_constants, "HF_HUB_CACHE", str(tmp_path / "hub-cache"))
    monkeypatch.setenv("HF_HUB_DISABLE_TELEMETRY", "1")
    yield fake
    hub_http.set_client_factory(hub_http.default_client_factory)


def test_push_to_hub_then_load_from_hub_round_trip(run, hub, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)  # the zoo's script stages the repository in ./hub/
    logs = str(run.parents[1])
    main(["push_to_hub", "--algo", "caq", "--env", ENV_ID, "-f", logs, "-orga", ORGA, "--no-render"])
    files = hub.repos[REPO]
    for name in (f"caq-{ENV_ID}.zip", "config.yml", "args.yml", "env_kwargs.yml", "train_eval_metrics.zip"):
        assert name in files, f"{name} not pushed: {sorted(files)}"

    card = files["README.md"].decode()
    header = yaml.safe_load(card.split("---")[1])
    assert header["library_name"] == "sb3-cq" and "sb3-cq" in header["tags"]
    assert "TODO" not in card and 'pip install -e ".[zoo]"' in card
    assert f"python -m sb3_cq.zoo load_from_hub --algo caq --env {ENV_ID} -orga {ORGA} -f logs/" in card
    assert f'ContinuousActionQ.load(hf_hub_download("{REPO}", "caq-{ENV_ID}.zip"))' in card

    monkeypatch.setenv("TRUST_REMOTE_CODE", "True")
    main(["load_from_hub", "--algo", "caq", "--env", ENV_ID, "-orga", ORGA, "-f", str(tmp_path / "logs")])
    downloaded = tmp_path / "logs" / "caq" / f"{ENV_ID}_1"
    assert (downloaded / ENV_ID / "config.yml").read_bytes() == files["config.yml"]
    original = ContinuousActionQ.load(run / f"{ENV_ID}.zip")
    loaded = ContinuousActionQ.load(downloaded / f"{ENV_ID}.zip")
    obs = _observations()
    np.testing.assert_array_equal(loaded.predict(obs, deterministic=True)[0], original.predict(obs, True)[0])

    # the card's Python example, as written, loads the same model from the (mocked) Hub
    (example,) = re.findall(r"```python\n(.*?)```", card, flags=re.DOTALL)[:1]
    namespace: dict = {}
    exec(example, namespace)
    np.testing.assert_array_equal(
        namespace["model"].predict(obs, deterministic=True)[0], original.predict(obs, deterministic=True)[0]
    )


def test_push_to_hub_keeps_the_zoos_card_for_other_algorithms():
    from sb3_cq.zoo.hub import hub_metadata

    ppo = hub_metadata("PPO", "Pendulum-v1", -200.0, 10.0)
    caq = hub_metadata("ContinuousActionQ", "Pendulum-v1", -200.0, 10.0)
    assert ppo["library_name"] == "stable-baselines3" and "sb3-cq" not in ppo["tags"]
    assert caq["library_name"] == "sb3-cq" and "sb3-cq" in caq["tags"]
    (result,) = caq["model-index"][0]["results"]
    assert result["metrics"][0]["value"] == "-200.00 +/- 10.00"
