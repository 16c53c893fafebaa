"""Determinism across processes, and resuming from a model file in a new process.

Each run happens in a fresh Python process (``subprocess``), so nothing is shared through module state:

- the same seed gives the same map, the same actions taken while learning, the same predictions and the
  same learning curve (episode rewards) in two processes, for the four variants;
- learning N steps, saving, loading the file in a new process (with the env as it was at saving time:
  the test carries the env over in a pickle of its own, since an env is not part of a model file) and
  learning N more gives exactly what learning 2N steps straight gives. N is not a multiple of the
  250-step episode, so the file must carry the eligibility traces, the current (unit, action) pair, ρ, β
  and the learner's random state.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

N_STEPS = 350  # [steps] one episode of 250 and 100 steps into the second
VARIANTS = [
    ("continuous", "discounted", "WallFollowing-v1", 0.0),
    ("continuous", "average", "WallFollowing-v1", 0.0),
    ("discrete", "discounted", "WallFollowingDiscrete-v1", 0.2),
    ("discrete", "average", "WallFollowingDiscrete-v1", 0.2),
]

WORKER = textwrap.dedent(
    """
    import hashlib, json, sys
    import cloudpickle
    import numpy as np
    from stable_baselines3.common.callbacks import BaseCallback
    import wallfollow  # registers the env ids
    from sb3_cq import ContinuousActionQ

    mode, folder, n_steps, variants = sys.argv[1], sys.argv[2], int(sys.argv[3]), json.loads(sys.argv[4])
    probe = np.random.default_rng(123).random((32, 16)).astype(np.float32)

    class Record(BaseCallback):
        def __init__(self):
            super().__init__()
            self.actions, self.curve = [], []

        def _on_step(self):
            self.actions.append(np.asarray(self.locals["actions"]).ravel().tolist())
            info = self.locals["infos"][0]
            if "episode" in info:
                self.curve.append([info["episode"]["r"], info["episode"]["l"]])
            return True

    def digest(model):
        state = model.policy.learner.get_state()
        h = hashlib.sha256()
        for key in sorted(state):
            h.update(key.encode())
            h.update(np.ascontiguousarray(np.asarray(state[key])).tobytes())
        return {
            "state": h.hexdigest(),
            "n_units": model.policy.itpm.n_units,
            "rho": model.policy.learner.rho,
            "predict": model.predict(probe, deterministic=True)[0].ravel().tolist(),
            "num_timesteps": model.num_timesteps,
        }

    out = {}
    for action_mode, reward_mode, env_id, epsilon in variants:
        name = f"{folder}/{action_mode}-{reward_mode}"
        record = Record()
        if mode in ("straight", "first"):
            model = ContinuousActionQ(
                "ITPMPolicy", env_id, action_mode=action_mode, reward_mode=reward_mode,
                exploration_rate=epsilon, seed=7,
            )
            model.learn(2 * n_steps if mode == "straight" else n_steps, callback=record)
            if mode == "first":
                model.save(name)
                with open(name + ".env.pkl", "wb") as f:  # the test's own trusted pickle of the env
                    cloudpickle.dump(model.get_env(), f)
        else:  # "resume": a new process, the model from its file
            with open(name + ".env.pkl", "rb") as f:
                env = cloudpickle.load(f)
            model = ContinuousActionQ.load(name, env=env, force_reset=False)
            model.learn(n_steps, callback=record, reset_num_timesteps=False)
        out[f"{action_mode}-{reward_mode}"] = {
            **digest(model), "actions": record.actions, "curve": record.curve,
        }
    print(json.dumps(out))
    """
)


def run_worker(mode: str, folder, variants=VARIANTS) -> dict:
    result = subprocess.run(
        [sys.executable, "-c", WORKER, mode, str(folder), str(N_STEPS), json.dumps(variants)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    return json.loads(result.stdout.strip().splitlines()[-1])


def test_determinism_and_resuming_across_processes(tmp_path):
    """One test (not one per variant): the four worker processes run once, however xdist splits tests."""
    one = run_worker("straight", tmp_path)
    two = run_worker("straight", tmp_path)  # the same seeded 2N-step training in a second process
    first = run_worker("first", tmp_path)  # N steps and a save ...
    resumed = run_worker("resume", tmp_path)  # ... load in a new process and N more
    for action_mode, reward_mode, _, _ in VARIANTS:
        variant = f"{action_mode}-{reward_mode}"
        a, b, half, rest = one[variant], two[variant], first[variant], resumed[variant]
        # the same seed, two processes
        assert a["num_timesteps"] == 2 * N_STEPS
        assert a["n_units"] > 10, f"{variant}: the map did not grow: the comparison would be empty"
        assert len(a["curve"]) == (2 * N_STEPS) // 250
        for key in ("state", "actions", "curve", "predict", "rho", "n_units"):
            assert a[key] == b[key], f"{variant}: {key} differs between two processes with the same seed"
        # N, save, load in a new process, N more == 2N straight
        assert half["num_timesteps"] == N_STEPS and rest["num_timesteps"] == 2 * N_STEPS
        assert half["state"] != a["state"], f"{variant}: the second half changed nothing"
        assert half["actions"] + rest["actions"] == a["actions"], f"{variant}: the actions taken differ"
        assert half["curve"] + rest["curve"] == a["curve"], f"{variant}: the learning curve differs"
        for key in ("state", "predict", "rho", "n_units"):
            assert rest[key] == a[key], f"{variant}: {key} differs from straight training"
