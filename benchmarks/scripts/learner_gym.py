"""The learner options beyond the paper on Gymnasium tasks (issue 20): Pendulum-v1 (rounds 11, 35, 38),
CartPole-v1 (12, 16, 36), LunarLanderContinuous-v3 (12, 16, 37, 39) and MountainCarContinuous-v0 (35).

    python -m benchmarks.scripts.learner_gym screen  [--env ENV_ID] [--workers 2]
    python -m benchmarks.scripts.learner_gym confirm --choice NAME [--env ENV_ID] [--workers 2]
    python -m benchmarks.scripts.learner_gym {screen,confirm} --round 16 --env ENV_ID [--choice NAME]
    python -m benchmarks.scripts.learner_gym ship --round 35 --env ENV_ID --choice NAME
    python -m benchmarks.scripts.learner_gym diagnose --round 40 --env Pendulum-v1

Each setting is one or two ContinuousActionQ arguments on top of the task's shipped ``-conf tuned`` entry
(``sb3_cq/zoo/hyperparams/caq_tuned.yml``), learnt for the entry's budget, then 10 evaluation episodes
through the stock ``predict`` loop, beside the shipped reflex alone on the same starting states
(``benchmarks.scripts.tune_gym``'s ``evaluate``, with the env's own returns). ``--env`` defaults to
Pendulum-v1.

The protocol of round 11 (Pendulum-v1), fixed before anything was measured (its commit precedes the
reports):

- **Why these options.** On Pendulum the map copies the reflex's correction: in 55 of 64 units the zero
  correction stays the best action and the symmetric blend keeps the executed correction near 0, so the
  learner rarely tries ±1 (issue 20). The options that act on that are the count bonus c (tries the actions
  the reflex's correction never chose), the smoothing ς (a correction that changes inside a field) and
  replay (each transition used more than once). ``reflex_advice`` would favour the zero correction further
  and ``failure_field`` acts at failure states, which Pendulum has none of: neither is screened.
- **Settings** (``SETTINGS["Pendulum-v1"]``): the tuned entry; c = 0.5 and c = 1.5 (the entry's Q-values
  lie below k_q = 1.33 and its other actions start in [0, f k_q] = [0, 0.07]: c = 0.5 tries an untried
  action where the correction's Q-value is within about 0.5 of it, c = 1.5 nearly everywhere at first);
  ς = 0.5 and ς = 1 (round 5's grid); replay K = 10,000, n = 4 (round 4's middle setting). Listed nearest
  the paper first.
- **Screen**: the training seeds 1000-1004, 10 evaluation episodes each. The choice: the highest mean
  evaluation return; ties to the setting listed first. Written to
  ``benchmarks/results/learner/gym-screen.md``.
- **Confirm** (``confirm --choice NAME``): the choice and the tuned entry on the held-out seeds 2000-2009;
  the choice is confirmed if its mean evaluation return is higher at Welch's p < 0.05. The issue's target
  (at least 80 above the reflex on the same starting states within 50,000 decisions) is read from the same
  table. Written to ``gym-confirm.md``. Nothing is shipped from this round unless it is confirmed.

The protocol of round 12 (CartPole-v1 and LunarLanderContinuous-v3), fixed in this docstring's commit
before either task was run with an option:

- **Why.** On both tasks the tuned entry (the paper form, discrete actions) ends below or level with its own
  reflex on held-out seeds (CartPole 348.83 vs 398.03, LunarLander 191.32 vs 190.76: caq_tuned.yml's
  comments), the issue's target being above the reflex at p < 0.05, paired on the same starting states.
  Neither task reports failures, so ``failure_field`` and ``insert_at_failures`` do not apply. Screened:
  round 11's five options (c = 0.5, c = 1.5, ς = 0.5, ς = 1, replay K = 10,000 n = 4) and, because here
  the learner loses what its reflex had, ``reflex_advice`` ω = 0.25 k_q and ω = k_q (Φ = ω on the
  reflex's action, in units of the entry's own initial Q-value k_q, since the tasks' returns differ in
  scale: a quarter of the reflex's initial lead, and all of it).
- **Screen** (``screen --env ENV_ID``): the training seeds 1000-1004, 10 evaluation episodes each; the same
  rule of choice as round 11 (highest mean evaluation return, ties to the setting listed first). Written to
  ``gym-screen-cartpole.md`` / ``gym-screen-lunarlander.md``.
- **Confirm** (``confirm --env ENV_ID --choice NAME``, run only if the choice is not the tuned entry): the
  choice and the tuned entry on the held-out seeds 2000-2009, confirmed if its mean evaluation return is
  higher at Welch's p < 0.05. The issue's target is read from the same run: the choice's per-seed mean
  return against the reflex's on the same starting states, paired t-test over the seeds, above at p < 0.05
  (the table's "p (vs reflex, paired)"). Written to ``gym-confirm-cartpole.md`` /
  ``gym-confirm-lunarlander.md``. A confirmed setting is then shipped in that task's ``-conf tuned`` entry;
  nothing else is.

The protocol of round 16 (``--round 16``; CartPole-v1 and LunarLanderContinuous-v3), fixed in this
docstring's commit before either task was run with the option, after rounds 14-15 of
``benchmarks.scripts.learner_options``: with ``reflex_as_action`` the map can keep the reflex's own action
wherever TD has not found better, unit by unit, where on both tasks the tuned entry loses what its reflex
had (round 12: CartPole 384.34 against the reflex's 421.88 on the training seeds).

- **Settings** (``SETTINGS_16``): the tuned entry; ``reflex_as_action`` with round 14's row (R at k_q, the
  reflex's fixed action at f k_q); and with ``reflex_action_lead`` μ = 0.1 k_q and μ = 0.5 k_q (in units of
  the entry's own k_q, as round 12's ω, since the tasks' returns differ in scale: 0.1 k_q about round 15's
  chosen lead relative to its k_q, 0.3 / 4.33; 0.5 k_q between it and round 14's k_q (1 − f)). Listed
  nearest the paper first. Pendulum-v1 and MountainCarContinuous-v0 are not run: their tuned entries are
  residual forms, whose reflex is the zero correction, one of the fixed actions already.
- **Screen** (``screen --round 16 --env ENV_ID``): the training seeds 1000-1004, 10 evaluation episodes
  each; the choice is the highest mean evaluation return, ties to the setting listed first. Written to
  ``gym-screen-cartpole-16.md`` / ``gym-screen-lunarlander-16.md``.
- **Confirm** (``confirm --round 16 --env ENV_ID --choice NAME``, run only if the choice is not the tuned
  entry): the choice and the tuned entry on held-out seeds never used before, 2010-2019, confirmed if its
  mean evaluation return is higher at Welch's p < 0.05; the issue's target (above the reflex at p < 0.05,
  paired on the same starting states) read from the same table. A confirmed setting is then shipped in
  that task's ``-conf tuned`` entry.

The protocol of round 35 (``--round 35``; Pendulum-v1 and MountainCarContinuous-v0), fixed in this docstring's
commit before either task was run with the option, after learner_options rounds 33-34. There, on the
wall-following robot, executing the best action exactly (``blend_scale`` κ = 0) in place of the section-3.2
blend cut the steering below the reflex's, and raised the reward. The two Gymnasium entries in continuous
mode (both residual forms, whose fixed actions are corrections to the reflex's action) blend with the paper's
κ = 1. On Pendulum the issue found the symmetric blend keeps the executed correction near 0, so κ can act
there both ways.

- **Settings** (``_ROUND_35``): the tuned entry, κ = 0.5 and κ = 0 (round 1's grid without its schedule),
  nearest the paper first. CartPole-v1 and LunarLanderContinuous-v3 are not run: their entries are in
  discrete mode, which has no blend.
- **Screen** (``screen --round 35 --env ENV_ID``): the training seeds 1000-1004, 10 evaluation episodes
  each. The choice is the highest mean evaluation return, ties to the setting listed first. Written to
  ``gym-screen-35.md`` / ``gym-screen-mountaincar-35.md``.
- **Confirm** (``confirm --round 35 --env ENV_ID --choice NAME``, run only if the choice is not the tuned
  entry): the choice and the tuned entry on held-out seeds never used before, 2020-2029. It is confirmed if
  its mean evaluation return is higher at Welch's p < 0.05. The issue's targets are read from the same
  table: Pendulum at least 80 above the reflex on the same starting states, MountainCar no worse than today.
  A confirmed setting ships in that task's ``-conf tuned`` entry; nothing else does.

The protocol of round 37 (``--round 37``; LunarLanderContinuous-v3), fixed in this docstring's commit before
the task was run with the wrapper, after round 36 (CartPole). LunarLander's tuned entry also ends below its
reflex in the gym-tasks suite (188.11 against 193.01), and round 16's R there equals the reflex. Its
terminations are not all failures: a crash or a flight off the screen pays −100, a landing at rest +100
(the task's documentation). ``TerminationFailure(env, failure_below=-50)`` reports only the crashes, with
the threshold read from that reward definition.

- **Settings** (``_ROUND_37``): round 36's, with the crash wrapper in place of the fall wrapper.
- **Screen** (``screen --round 37 --env LunarLanderContinuous-v3``): training seeds 1000-1004, 10 evaluation
  episodes each, the highest mean evaluation return, ties to the setting listed first. Written to
  ``gym-screen-lunarlander-37.md``.
- **Confirm** (only if the choice is not the tuned entry): the choice and the tuned entry on held-out seeds
  never used before, 2040-2049. Confirmed at Welch's p < 0.05, higher mean. The issue's target (above the
  reflex at p < 0.05, paired) is read from the same table. A confirmed setting ships in the task's entry, its
  wrapper after the entry's own GridActionWrapper.

The protocol of round 36 (``--round 36``; CartPole-v1), fixed in this docstring's commit before the task was
run with the wrapper. CartPole-v1's tuned entry ends below its reflex in the gym-tasks suite (219 against
403), and round 16's reflex's column R equals the reflex exactly. The reason: the reward is +1 a step, so
Q(i, R) only grows and no fixed action is ever preferred. The task reports no failures, so
``reflex_yields_at_failures``, which lets R's lead go where the reflex failed (learner_options round 20),
never acts. Every CartPole termination is a failure (the pole fell or the cart left the track), and
``sb3_cq.TerminationFailure`` reports it in ``info["failure"]``.

- **Settings** (``_ROUND_36``): the tuned entry; round 16's R (the reflex's own return, for reference); R
  with the yield at falls (through the wrapper); and the same with R's lead μ = 0.1 k_q and 0.5 k_q (round
  16's grid: with the yield, μ says how long R holds where it does not fail). Nearest the paper first.
- **Screen** (``screen --round 36 --env CartPole-v1``): the training seeds 1000-1004, 10 evaluation episodes
  each. The choice is the highest mean evaluation return, ties to the setting listed first. Written to
  ``gym-screen-cartpole-36.md``.
- **Confirm** (``confirm --round 36 --env CartPole-v1 --choice NAME``, only if the choice is not the tuned
  entry): the choice and the tuned entry on held-out seeds never used before, 2030-2039. It is confirmed if
  its mean evaluation return is higher at Welch's p < 0.05. The issue's target is read from the same table:
  above the reflex at p < 0.05, paired. A confirmed setting ships in CartPole-v1's ``-conf tuned`` entry,
  its wrapper with it; nothing else does.

The protocol of round 38 (``--round 38``; Pendulum-v1), fixed in this docstring's commit before the task was
run with the option. The measured reason Pendulum stays about 37 above its reflex (round 35, +80 asked): the
map keeps the reflex's zero correction in most units (55 of 64, issue 20), and continuous mode never
explores, so TD never values the corrections the reflex does not take. The reflex's own docstring measures
what one of them is worth: pumping with the full torque 2 scores -161.9 where the reflex's half torque
scores -262.6 (100 episodes), and with the entry's ``ResidualReflexWrapper`` (scale 0.5) that is the fixed
correction +1 along θ̇ while pumping. ``fixed_action_exploration`` ε_f (learner_options round 24: one of the
M fixed actions at random, executed exactly, in place of the greedy choice) tries them; in the room it made
failure units that turned, and Pendulum has no failures. It needs the reflex's column R, which on the
residual form is the zero correction.

- **Settings** (``_ROUND_38``): the tuned entry; R alone (the reference: R starts k_q (1 − f) above every
  fixed action, so it is the tuned map's start with one more column); R with ε_f = 0.05, 0.1 and 0.2 (round
  24's grid without its schedule, which the zoo's YAML cannot write). Nearest the paper first.
- **Screen** (``screen --round 38 --env Pendulum-v1``): the training seeds 1000-1004, 10 evaluation episodes
  each. The choice is the highest mean evaluation return, ties to the setting listed first. Written to
  ``gym-screen-38.md``.
- **Confirm** (only if the choice is not the tuned entry): the choice and the tuned entry on held-out seeds
  never used before, 2050-2059, confirmed at Welch's p < 0.05 with the higher mean. The issue's target (at
  least 80 above the reflex on the same starting states) is read from the same table. A confirmed setting
  ships in Pendulum-v1's ``-conf tuned`` entry; nothing else does.

The protocol of round 39 (``--round 39``; LunarLanderContinuous-v3), fixed in the same commit, before the task
was run with a changed receptive field. The measured reason LunarLander stays at its reflex: its map holds
1,556-2,109 units after 50,000 steps (round 37), so a unit sees about 24-32 decisions for its 25 actions and
no fixed action can be valued against the reflex in it. A coarser map (a larger k_r) gives each unit more
decisions; with the reflex's column R the reflex's own action is executed exactly wherever R leads, however
coarse the map, so coarseness does not cost the reflex's competence (round 16: R alone scores the reflex's
return exactly). The entry's discrete ε is 0: with R the fixed actions are tried only once R has fallen
below them, so the same coarser maps are also run with section 3.1's ε = 0.05 (the ε-greedy over the M + 1
values).

- **Settings** (``_ROUND_39``): the tuned entry; round 37's choice (R lead μ = 0.1 k_q, yields at crashes) at
  the entry's k_r; the same at k_r × 2 and × 3 (in units of the entry's own k_r); and the same two with
  ε = 0.05. Nearest the paper first.
- **Screen** (``screen --round 39 --env LunarLanderContinuous-v3``): the training seeds 1000-1004, 10
  evaluation episodes each, the highest mean evaluation return, ties to the setting listed first. Written to
  ``gym-screen-lunarlander-39.md``.
- **Confirm** (only if the choice is not the tuned entry): the choice and the tuned entry on held-out seeds
  never used before, 2060-2069. Confirmed at Welch's p < 0.05, higher mean. The issue's target (above the
  reflex at p < 0.05, paired) is read from the same table. A confirmed setting ships in the task's entry
  (k_r written as a number), its wrapper after the entry's own.

The protocol of round 40 (``--round 40``; Pendulum-v1), fixed in this docstring's commit before the task was
run with the option, after round 38. ``diagnose --round 40 --env Pendulum-v1`` (the tuned entry alone on
the training seeds, :func:`diagnose`; written to ``gym-diagnose-40.md``) measures why ε_f did not help:
after 50,000 decisions the zero correction's Q-value has grown with the task's returns (the offset of the
entry's ``AffineReward`` makes the reflex's reward about 0 a step, and the learnt policy's above it) while
the other corrections stay near their start in [0, f k_q]; an ε_f draw moves one by α = 0.019 of its TD
error, so a correction tried a few dozen times in a unit stays far below R and is never the unit's choice.
The option beyond the paper that acts on that, ``fixed_action_optimism`` (new, issue 20's "optimistic values
for untried actions relative to the unit's own"), lifts a fixed action to the unit's Q(i, R) on its first
ε_f draw there, so greedy steps take it until TD has valued it below R.

- **Settings** (``_ROUND_40``): the tuned entry; round 38's R with ε_f = 0.1 (the reference without the
  lift); R with ε_f = 0.05, 0.1 and 0.2 and the lift. Nearest the paper first.
- **Screen** (``screen --round 40 --env Pendulum-v1``): the training seeds 1000-1004, 10 evaluation episodes
  each; the choice is the highest mean evaluation return, ties to the setting listed first. Written to
  ``gym-screen-40.md``.
- **Confirm** (only if the choice is not the tuned entry): the choice and the tuned entry on held-out seeds
  never used before, 2070-2079, confirmed at Welch's p < 0.05 with the higher mean; the issue's target (at
  least 80 above the reflex on the same starting states) read from the same table. A confirmed setting
  ships in Pendulum-v1's ``-conf tuned`` entry; nothing else does.

The protocol of round 42 (``--round 42``; LunarLanderContinuous-v3), fixed in this docstring's commit before
the task was run with a longer budget, after round 39. The measured reason LunarLander stays at its reflex is
the number of decisions a unit sees (about 21-32 for its 25 actions at the entry's k_r, rounds 37 and 39);
round 39's coarser map gave each unit more of them but also coarser fields, and was not confirmed. A longer
budget gives each unit more decisions at the same resolution. With the reflex's column R the reflex's own
action is executed wherever R leads, so more learning costs nothing of the reflex's competence; and CAQ's
steps are cheap (round 37: about 6,600-7,200 learn() decisions a second with R, against residual SAC's 54
steps a second in the gym-tasks suite), so four times the budget still costs a small part of one SAC run.

- **Settings** (``_ROUND_42``): the tuned entry at its budget (50,000 steps); the tuned entry at 200,000
  steps (four times: what the budget alone does to the paper's form); round 37's R lead μ = 0.1 k_q with the
  yield at crashes at 200,000 steps; and the same with round 39's k_r × 2 at 200,000 steps. Nearest the
  paper first.
- **Screen** (``screen --round 42 --env LunarLanderContinuous-v3``): the training seeds 1000-1004, 10
  evaluation episodes each, the highest mean evaluation return, ties to the setting listed first. Written to
  ``gym-screen-lunarlander-42.md``.
- **Confirm** (only if the choice is not the tuned entry): the choice and the tuned entry (at its own budget)
  on held-out seeds never used before, 2080-2089. Confirmed at Welch's p < 0.05, higher mean; the issue's
  target (above the reflex at p < 0.05, paired) read from the same table. A confirmed setting ships in the
  task's entry with its budget (``n_timesteps``), its wrapper after the entry's own.

The protocol of round 43 (``--round 43``; Pendulum-v1), fixed in this docstring's commit before the task was
run with the setting, after rounds 38 and 40. ``gym-diagnose-40.md`` measured the value scale: under the
entry's discounted rule (γ = 0.995 a decision) the zero correction's Q-value grows to 33-40 while a new
unit's other corrections start in [0, f k_q] = [0, 0.067], so the section-3.2 blend weights 1 / (2 + ΔQ²)
give them about nothing and they are never tried; lifting them to R's value (round 40) made the map take
them untested. The paper's own average-reward rule (R-learning, section 3.3) learns values relative to the
average reward ρ, so a unit's Q-values stay near the scale of one decision's reward minus ρ, which a new
unit's start [0, f k_q] is on. The tune_gym search never sampled ``reward_mode`` (``sb3_cq.zoo``'s sampler:
the variant is chosen in the YAML), so the paper's other variant is unmeasured on this task.

- **Settings** (``_ROUND_43``): the tuned entry; ``reward_mode="average"`` with Table 1's β0 = 0.1 and with
  β0 = 0.01 (a ρ that moves ten times slower, as the entry's α = 0.019 is about a fifth of Table 1's 0.1).
  Nearest the paper first.
- **Screen** (``screen --round 43 --env Pendulum-v1``): the training seeds 1000-1004, 10 evaluation episodes
  each; the choice is the highest mean evaluation return, ties to the setting listed first. Written to
  ``gym-screen-43.md``.
- **Confirm** (only if the choice is not the tuned entry): the choice and the tuned entry on held-out seeds
  never used before, 2090-2099, confirmed at Welch's p < 0.05 with the higher mean; the issue's target (at
  least 80 above the reflex on the same starting states) read from the same table. A confirmed setting
  ships in Pendulum-v1's ``-conf tuned`` entry; nothing else does.

The protocol of round 44 (``--round 44``; Pendulum-v1), fixed in this docstring's commit before the task was
run with the option, after rounds 38, 40 and 43. Round 38's ε_f draws were valued at α = 0.019 of their TD
error, so a correction tried a dozen times in a unit stayed near its start ([0, f k_q], while R's value
reached 33-40: ``gym-diagnose-40.md``). Round 40 lifted it to R's value and the map then took it untested.
``fixed_action_sample_average`` (new) values an ε_f step by the mean of its TD targets (δ / N) for its
first 1 / α updates, so each tried correction is compared with R on its measured value and nothing is taken
greedily before it has been tried.

- **Settings** (``_ROUND_44``): the tuned entry; round 38's R with ε_f = 0.1 (the reference without the
  option); R with ε_f = 0.05, 0.1 and 0.2 and the option. Nearest the paper first.
- **Screen** (``screen --round 44 --env Pendulum-v1``): the training seeds 1000-1004, 10 evaluation episodes
  each; the choice is the highest mean evaluation return, ties to the setting listed first. Written to
  ``gym-screen-44.md``. ``diagnose --round 44`` then reads the maps.
- **Confirm** (only if the choice is not the tuned entry): the choice and the tuned entry on held-out seeds
  never used before, 2100-2109, confirmed at Welch's p < 0.05 with the higher mean; the issue's target (at
  least 80 above the reflex on the same starting states) read from the same table. A confirmed setting
  ships in Pendulum-v1's ``-conf tuned`` entry; nothing else does.

``ship --round N --env ENV_ID --choice NAME`` writes a confirmed setting into that task's entry of
``caq_tuned.yml``'s Gymnasium part (:func:`shipped_block`), with a comment naming the round and its
report; it refuses a setting whose confirmation report does not say it was confirmed. Running
``benchmarks.scripts.tune_gym`` for that task again rewrites its entry without it.
"""

from __future__ import annotations

import argparse
import importlib
import multiprocessing as mp
import sys
import time
from typing import Any

import numpy as np
from scipy import stats

from benchmarks.scripts.learner_options import OUT

ENV_ID = "Pendulum-v1"  # the default task (round 11)
EVAL_EPISODES = 10
SCREEN_SEEDS = range(1000, 1005)
CONFIRM_SEEDS = range(2000, 2010)
BASELINE = "tuned"
ADVICE_OF_K_Q = "reflex_advice of k_q"  # a setting's ω as a multiple of the entry's initial_q (run_one)
LEAD_OF_K_Q = "reflex_action_lead of k_q"  # a setting's μ as a multiple of the entry's initial_q
FIELD_OF_K_R = "receptive_field of k_r"  # a setting's k_r as a multiple of the entry's receptive_field
#: (a setting's key, the ContinuousActionQ argument it resolves to, the entry's argument it multiplies)
MULTIPLES = (
    (ADVICE_OF_K_Q, "reflex_advice", "initial_q"),
    (LEAD_OF_K_Q, "reflex_action_lead", "initial_q"),
    (FIELD_OF_K_R, "receptive_field", "receptive_field"),
)

_ROUND_11: dict[str, dict[str, Any]] = {
    BASELINE: {},
    "c=0.5": {"exploration_bonus": 0.5},
    "c=1.5": {"exploration_bonus": 1.5},
    "ς=0.5": {"neighbor_smoothing": 0.5},
    "ς=1": {"neighbor_smoothing": 1.0},
    "replay K=10000 n=4": {"replay_size": 10_000, "replay_updates": 4},
}
_ROUND_12 = {**_ROUND_11, "ω=0.25 k_q": {ADVICE_OF_K_Q: 0.25}, "ω=k_q": {ADVICE_OF_K_Q: 1.0}}

#: task -> setting name -> the ContinuousActionQ arguments changed from its tuned entry (nearest the paper
#: first)
SETTINGS: dict[str, dict[str, dict[str, Any]]] = {
    "Pendulum-v1": _ROUND_11,
    "CartPole-v1": _ROUND_12,
    "LunarLanderContinuous-v3": _ROUND_12,
}
_ROUND_16: dict[str, dict[str, Any]] = {
    BASELINE: {},
    "R": {"reflex_as_action": True},
    "R lead μ=0.1 k_q": {"reflex_as_action": True, LEAD_OF_K_Q: 0.1},
    "R lead μ=0.5 k_q": {"reflex_as_action": True, LEAD_OF_K_Q: 0.5},
}
#: round 35: the section-3.2 blend scaled down (κ) on the two continuous-mode entries, nearest the paper first
_ROUND_35: dict[str, dict[str, Any]] = {
    BASELINE: {},
    "κ=0.5": {"blend_scale": 0.5},
    "κ=0": {"blend_scale": 0.0},
}
#: a setting's wrappers around the task's tuned env, as the zoo's ``env_wrapper`` names them (not a
#: ContinuousActionQ argument: ``run_one`` wraps the env with them, ``ship`` writes them into the entry)
ENV_WRAPPER = "env_wrapper"
#: a setting's budget in steps, when not its tuned entry's ``n_timesteps`` (``run_one`` learns it, ``ship``
#: writes it as the entry's n_timesteps)
BUDGET = "n_timesteps"
_FALLS = {ENV_WRAPPER: ["sb3_cq.wrappers.failures.TerminationFailure"], "reflex_yields_at_failures": True}
#: round 37: LunarLander's crashes (not its landings) are its failures: failure_below −50
_CRASHES = {
    ENV_WRAPPER: [{"sb3_cq.wrappers.failures.TerminationFailure": {"failure_below": -50.0}}],
    "reflex_yields_at_failures": True,
}


def _yields_at(events: str, failures: dict[str, Any]) -> dict[str, dict[str, Any]]:
    # rounds 36-37: the tuned entry, round 16's R, and R with the yield at the task's failures (``events``,
    # reported by ``failures``' wrapper) with R's lead μ at none, 0.1 k_q and 0.5 k_q; nearest the paper first
    return {
        BASELINE: {},
        "R": {"reflex_as_action": True},
        f"R, yields at {events}": {"reflex_as_action": True, **failures},
        **{
            f"R lead μ={mu:g} k_q, yields at {events}": {
                "reflex_as_action": True,
                LEAD_OF_K_Q: mu,
                **failures,
            }
            for mu in (0.1, 0.5)
        },
    }


#: round 36: the reflex's column with the yield at CartPole's falls (``sb3_cq.TerminationFailure``)
_ROUND_36 = _yields_at("falls", _FALLS)
#: round 37: the same at LunarLander's crashes
_ROUND_37 = _yields_at("crashes", _CRASHES)
#: round 38: the reflex's column R on Pendulum's residual form, with ε_f over the fixed corrections
_ROUND_38: dict[str, dict[str, Any]] = {
    BASELINE: {},
    "R": {"reflex_as_action": True},
    **{
        f"R, ε_f={eps:g}": {"reflex_as_action": True, "fixed_action_exploration": eps}
        for eps in (0.05, 0.1, 0.2)
    },
}
_LEAD_37 = "R lead μ=0.1 k_q, yields at crashes"
#: round 39: round 37's choice on coarser maps (k_r in units of the entry's), without and with ε = 0.05
_ROUND_39: dict[str, dict[str, Any]] = {
    BASELINE: {},
    _LEAD_37: _ROUND_37[_LEAD_37],
    **{f"{_LEAD_37}, k_r×{k:g}": {**_ROUND_37[_LEAD_37], FIELD_OF_K_R: float(k)} for k in (2, 3)},
    **{
        f"{_LEAD_37}, k_r×{k:g}, ε=0.05": {
            **_ROUND_37[_LEAD_37],
            FIELD_OF_K_R: float(k),
            "exploration_rate": 0.05,
        }
        for k in (2, 3)
    },
}


def _with_draws(option: str, label: str) -> dict[str, dict[str, Any]]:
    # rounds 40 and 44: the tuned entry, round 38's R with ε_f = 0.1 (the reference without ``option``), and
    # R with ε_f = 0.05, 0.1 and 0.2 and ``option`` (named "..., label"); nearest the paper first
    return {
        BASELINE: {},
        "R, ε_f=0.1": _ROUND_38["R, ε_f=0.1"],
        **{
            f"R, ε_f={eps:g}, {label}": {
                "reflex_as_action": True,
                "fixed_action_exploration": eps,
                option: True,
            }
            for eps in (0.05, 0.1, 0.2)
        },
    }


#: round 40: ε_f with the lift of a fixed action to the unit's Q(i, R) on its first draw
_ROUND_40 = _with_draws("fixed_action_optimism", "optimism")
#: round 42: LunarLander's tuned entry and round 37's / 39's R settings at four times the entry's budget
_LONG = {BUDGET: 200_000}
_ROUND_42: dict[str, dict[str, Any]] = {
    BASELINE: {},
    "tuned, 200k steps": dict(_LONG),
    f"{_LEAD_37}, 200k steps": {**_ROUND_37[_LEAD_37], **_LONG},
    f"{_LEAD_37}, k_r×2, 200k steps": {**_ROUND_39[f"{_LEAD_37}, k_r×2"], **_LONG},
}
#: round 43: the paper's average-reward rule (R-learning, section 3.3) on Pendulum's tuned entry
_ROUND_43: dict[str, dict[str, Any]] = {
    BASELINE: {},
    **{
        f"R-learning, β0={beta:g}": {"reward_mode": "average", "average_reward_lr": beta}
        for beta in (0.1, 0.01)
    },
}
#: round 44: ε_f with the sample-average rate for each tried correction's first updates
_ROUND_44 = _with_draws("fixed_action_sample_average", "sample average")
#: round -> task -> setting name -> arguments (``SETTINGS`` is rounds 11 and 12, one task each)
ROUNDS: dict[int, dict[str, dict[str, dict[str, Any]]]] = {
    11: SETTINGS,
    12: SETTINGS,
    16: {"CartPole-v1": _ROUND_16, "LunarLanderContinuous-v3": _ROUND_16},
    35: {"Pendulum-v1": _ROUND_35, "MountainCarContinuous-v0": _ROUND_35},
    36: {"CartPole-v1": _ROUND_36},
    37: {"LunarLanderContinuous-v3": _ROUND_37},
    38: {"Pendulum-v1": _ROUND_38},
    39: {"LunarLanderContinuous-v3": _ROUND_39},
    40: {"Pendulum-v1": _ROUND_40},
    42: {"LunarLanderContinuous-v3": _ROUND_42},
    43: {"Pendulum-v1": _ROUND_43},
    44: {"Pendulum-v1": _ROUND_44},
}
#: held-out seeds of a round, when not CONFIRM_SEEDS
CONFIRM_SEEDS_BY_ROUND = {
    16: range(2010, 2020),
    35: range(2020, 2030),
    36: range(2030, 2040),
    37: range(2040, 2050),
    38: range(2050, 2060),
    39: range(2060, 2070),
    40: range(2070, 2080),
    42: range(2080, 2090),
    43: range(2090, 2100),
    44: range(2100, 2110),
}
#: task -> what its report files' names add to gym-screen / gym-confirm
REPORT_SUFFIX = {
    "Pendulum-v1": "",
    "CartPole-v1": "-cartpole",
    "LunarLanderContinuous-v3": "-lunarlander",
    "MountainCarContinuous-v0": "-mountaincar",
}


def setting_kwargs(env_id: str, name: str, number: int = 12) -> dict[str, Any]:
    """The ContinuousActionQ arguments of setting ``name`` of round ``number`` on ``env_id``: its tuned
    entry's, with the setting's changes (ω and μ given as multiples of the entry's initial_q, k_r as a
    multiple of its receptive_field, resolved to numbers: ``MULTIPLES``)."""
    from sb3_cq.zoo import hyperparameters

    kwargs = hyperparameters("caq", env_id, "tuned")
    kwargs.pop("policy", None)
    changes = dict(ROUNDS[number][env_id][name])
    changes.pop(ENV_WRAPPER, None)  # wrappers, not arguments: run_one applies them
    changes.pop(BUDGET, None)  # the budget, not an argument: run_one learns it
    for key, argument, base in MULTIPLES:
        if key in changes:
            changes[argument] = changes.pop(key) * float(kwargs[base])
    return {**kwargs, **changes}


def run_one(job: tuple[str, str, int] | tuple[str, str, int, int]) -> dict[str, Any]:
    """One setting on one seed (of round 12's tables, or of the round given fourth): learn the tuned entry's
    budget, then the evaluation episodes of CAQ and of the reflex alone from the same starting states (the
    env's own returns); learn()'s CPU seconds."""
    env_id, name, seed, number = (*job, 12) if len(job) == 3 else job
    import warnings

    import gymnasium as gym

    from benchmarks.scripts.tune_gym import evaluate
    from sb3_cq import ContinuousActionQ
    from sb3_cq.zoo import entry, wrap_env

    kwargs = setting_kwargs(env_id, name, number)
    setting = ROUNDS[number][env_id][name]
    budget = int(setting.get(BUDGET, entry("caq", env_id, "tuned")["n_timesteps"]))  # round 42: its own
    env = wrap_env(gym.make(env_id), "caq", env_id, "tuned")
    for item in ROUNDS[number][env_id][name].get(ENV_WRAPPER, []):  # a setting's own wrappers, outermost
        path, arguments = (item, {}) if isinstance(item, str) else next(iter(item.items()))
        module, _, cls = path.rpartition(".")
        env = getattr(importlib.import_module(module), cls)(env, **arguments)
    model = ContinuousActionQ("ITPMPolicy", env, seed=seed, **kwargs)
    start = time.process_time()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model.learn(budget)
    cpu = time.process_time() - start
    caq, reflex = evaluate(model, env_id, "tuned", seed, EVAL_EPISODES)
    return {
        "setting": name,
        "seed": seed,
        "caq": caq,
        "reflex": reflex,
        "units": model.policy.itpm.n_units,
        "decisions_per_s": budget / cpu,
    }


def map_values(job: tuple[str, str, int, int]) -> dict[str, Any]:
    """Setting ``name`` of round ``number`` on a residual-form task (``env_id``) learnt for the tuned entry's
    budget on ``seed``: per unit, the Q-value of the reflex's own action (R's column with
    ``reflex_as_action``, else the zero correction, the middle one of the M) and the largest of the other
    fixed actions', and how many units have the reflex's action best."""
    import warnings

    import gymnasium as gym

    from sb3_cq import ContinuousActionQ
    from sb3_cq.zoo import entry, wrap_env

    env_id, name, seed, number = job
    kwargs = setting_kwargs(env_id, name, number)
    env = wrap_env(gym.make(env_id), "caq", env_id, "tuned")
    model = ContinuousActionQ("ITPMPolicy", env, seed=seed, **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model.learn(int(entry("caq", env_id, "tuned")["n_timesteps"]))
    q = np.array(model.policy.itpm.q_values)
    m = int(kwargs.get("n_actions", 5))
    own = m if kwargs.get("reflex_as_action") else m // 2  # R's column, or the zero correction
    others = np.delete(q, own, axis=1)
    return {
        "setting": name,
        "seed": seed,
        "own": q[:, own].tolist(),
        "others": others.max(axis=1).tolist(),
        "own_best": int(np.sum(q.argmax(axis=1) == own)),
        "f_k_q": float(kwargs["other_q_fraction"]) * float(kwargs["initial_q"]),
    }


def diagnose(env_id: str, number: int, workers: int) -> list[str]:
    """``diagnose``'s report lines: :func:`map_values` for each setting of round ``number`` on the training
    seeds, one row a setting and seed."""
    from sb3_cq.zoo import entry

    wrappers = [
        next(iter(w)) if isinstance(w, dict) else w for w in entry("caq", env_id, "tuned")["env_wrapper"]
    ]
    if not any(w.endswith("ResidualReflexWrapper") for w in wrappers):
        raise ValueError(
            f"{env_id}'s tuned entry is not a residual form: its reflex is not the zero correction"
        )
    with mp.get_context("spawn").Pool(workers) as pool:
        jobs = [(env_id, name, seed, number) for name in ROUNDS[number][env_id] for seed in SCREEN_SEEDS]
        rows = pool.map(map_values, jobs)
    lines = [
        "| setting | seed | units | the reflex's action best | its Q: min / median / max"
        " | the other fixed actions' largest Q: min / median / max | their start [0, f k_q] |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        own, others = np.array(row["own"]), np.array(row["others"])
        lines.append(
            f"| {row['setting']} | {row['seed']} | {len(own)} | {row['own_best']}"
            f" | {own.min():.2f} / {np.median(own):.2f} / {own.max():.2f}"
            f" | {others.min():.2f} / {np.median(others):.2f} / {others.max():.2f}"
            f" | [0, {row['f_k_q']:.3f}] |"
        )
    return lines


def table(results: list[dict[str, Any]], names: list[str]) -> list[str]:
    """One row per setting: mean evaluation return ± std over seeds, its gain over the reflex on the same
    starting states and the paired t-test's two-sided p of that gain over the seeds (the reflex's returns are
    the same for every setting of a seed; "above the reflex at p < 0.05" reads it with the gain's sign),
    Welch's p against the tuned entry, units and learn()'s CPU decisions/s."""
    base = np.array([r["caq"] for r in results if r["setting"] == BASELINE])
    lines = [
        "| setting | eval return | gain over the reflex | p (vs reflex, paired) | p (vs tuned) | units"
        " | learn() CPU decisions/s |",
        "|---|---|---|---|---|---|---|",
    ]
    for name in names:
        rows = [r for r in results if r["setting"] == name]
        caq = np.array([r["caq"] for r in rows])
        reflex = np.array([r["reflex"] for r in rows])
        gain = caq - reflex
        paired = f"{stats.ttest_rel(caq, reflex).pvalue:.3g}" if np.any(gain != gain[0]) else ""
        p = "" if name == BASELINE else f"{stats.ttest_ind(caq, base, equal_var=False).pvalue:.3g}"
        lines.append(
            f"| {name} | {caq.mean():.2f} ± {caq.std(ddof=1):.2f} | {gain.mean():+.2f} | {paired} | {p}"
            f" | {np.mean([r['units'] for r in rows]):.0f}"
            f" | {np.mean([r['decisions_per_s'] for r in rows]):,.0f} |"
        )
    reflex = np.array([r["reflex"] for r in results if r["setting"] == BASELINE])
    return [f"The reflex alone on the same evaluation episodes: return {reflex.mean():.2f}.", "", *lines]


def confirm_report(env_id: str, number: int) -> Any:
    """The path of round ``number``'s confirmation report on ``env_id``."""
    numbered = "" if number in (11, 12) else f"-{number}"
    return OUT / f"gym-confirm{REPORT_SUFFIX[env_id]}{numbered}.md"


def _key_groups(body: list[str]) -> list[tuple[str, list[str]]]:
    # an entry's YAML lines grouped by top-level key: "  key: ..." and its "  - ..." / "    ..." lines
    groups: list[tuple[str, list[str]]] = []
    for line in body:
        if line.startswith("  ") and not line.startswith(("  - ", "   ")) and groups:
            groups.append((line.strip().split(":", 1)[0], [line]))
        elif groups:
            groups[-1][1].append(line)
        else:
            groups.append(("", [line]))  # the entry's own "env_id:" line
    return groups


def shipped_block(block: list[str], env_id: str, number: int, name: str) -> list[str]:
    """A task's entry (its comment lines and YAML lines, as ``tune_gym`` writes them) with round ``number``'s
    setting ``name`` shipped: the setting's arguments set at the end of the entry (replacing any of the same
    name, a list with its items) and one comment line saying so; shipping again gives the same lines."""
    import yaml

    changes = shipped_changes(env_id, number, name)
    report = confirm_report(env_id, number).name
    note = f"# + {name} shipped by learner_gym round {number} ({report}: confirmed)"
    head = [line for line in block if line.startswith("#") and line != note]
    groups = _key_groups([line for line in block if not line.startswith("#")])
    entry = yaml.safe_load("\n".join(line for group in groups for line in group[1]))[env_id]
    if ENV_WRAPPER in changes:  # the entry's own wrappers first (innermost), then the setting's not there yet
        own = list(entry.get(ENV_WRAPPER, []))
        changes[ENV_WRAPPER] = own + [w for w in changes[ENV_WRAPPER] if w not in own]
    kept = [line for key, lines in groups if key not in changes for line in lines]
    added = yaml.safe_dump(dict(changes), sort_keys=True, default_flow_style=False).rstrip("\n").splitlines()
    return [*head, note, *kept, *(f"  {line}" for line in added)]


def shipped_changes(env_id: str, number: int, name: str) -> dict[str, Any]:
    """Setting ``name``'s changes as the entry writes them: μ and ω in units of the entry's k_q and k_r in
    units of its own, resolved to numbers (``setting_kwargs``); its wrappers under the zoo's
    ``env_wrapper``."""
    changes = dict(ROUNDS[number][env_id][name])
    resolved = setting_kwargs(env_id, name, number)
    for key, argument, _ in MULTIPLES:
        if key in changes:
            del changes[key]
            changes[argument] = resolved[argument]
    return changes


def ship(env_id: str, number: int, name: str) -> None:
    """Write round ``number``'s confirmed setting ``name`` into ``env_id``'s ``-conf tuned`` entry."""
    from benchmarks.scripts.tune_caq import GYM_PART, TUNED_YAML, read_part, write_part
    from benchmarks.scripts.tune_gym import _entry_blocks

    report = confirm_report(env_id, number)
    if not report.exists() or f"**{name}: confirmed.**" not in report.read_text():
        raise ValueError(f"{report.name} does not confirm {name!r} on {env_id}: nothing to ship")
    part = read_part(TUNED_YAML, GYM_PART)
    chunks = part.strip("\n").split("\n\n")
    for k, chunk in enumerate(chunks):
        blocks = _entry_blocks(chunk)
        if blocks and blocks[0][0] == env_id:
            chunks[k] = "\n".join(shipped_block(chunk.splitlines(), env_id, number, name))
            break
    else:
        raise ValueError(f"{TUNED_YAML}: no {env_id} entry in the Gymnasium part")
    write_part(TUNED_YAML, GYM_PART, "\n\n".join(chunks) + "\n")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("phase", choices=("screen", "confirm", "ship", "diagnose"))
    parser.add_argument("--choice", help="confirm: the setting chosen by screen")
    tasks = sorted({task for tables in ROUNDS.values() for task in tables})
    parser.add_argument("--env", default=ENV_ID, choices=tasks, help=f"the task (default: {ENV_ID})")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--round", type=int, choices=sorted(ROUNDS), default=12, help="11, 12: one table")
    command = sys.argv[1:] if argv is None else argv
    args = parser.parse_args(command)
    if args.env not in ROUNDS[args.round]:
        parser.error(f"round {args.round} runs {sorted(ROUNDS[args.round])}, not {args.env}")
    settings = ROUNDS[args.round][args.env]
    if args.phase in ("confirm", "ship") and args.choice not in settings:
        parser.error(f"--choice must be one of {list(settings)} on {args.env}")
    if args.workers < 1:
        parser.error("--workers must be a positive integer")
    if args.phase == "ship":
        if args.choice is None:
            parser.error("ship needs --choice NAME")
        try:
            ship(args.env, args.round, args.choice)
        except ValueError as error:
            parser.error(str(error))
        print(f"shipped {args.choice} (round {args.round}) in {args.env}'s -conf tuned entry")
        return 0
    if args.phase == "diagnose":
        t0 = time.perf_counter()
        try:
            rows = diagnose(args.env, args.round, args.workers)
        except ValueError as error:
            parser.error(str(error))
        lines = [
            f"# The tuned entry's map on {args.env}: where its Q-values stand after learning",
            "",
            f"Written by `python -m benchmarks.scripts.learner_gym {' '.join(command)}`"
            f" ({time.perf_counter() - t0:.0f} s): each setting of the round for the tuned entry's budget on"
            f" the training seeds {SCREEN_SEEDS.start}-{SCREEN_SEEDS.stop - 1}; per unit, the Q-value of the"
            " reflex's own action (R's column with the reflex's column, else the zero correction of the"
            " residual form) and the largest of the other fixed actions' (with R: all M).",
            "",
            *rows,
        ]
        path = OUT / f"gym-diagnose{REPORT_SUFFIX[args.env]}-{args.round}.md"
        path.write_text("\n".join(lines) + "\n")
        print("\n".join(lines))
        return 0
    names = list(settings) if args.phase == "screen" else [BASELINE, args.choice]
    seeds = SCREEN_SEEDS if args.phase == "screen" else CONFIRM_SEEDS_BY_ROUND.get(args.round, CONFIRM_SEEDS)
    t0 = time.perf_counter()
    jobs = [(args.env, name, seed, args.round) for name in names for seed in seeds]
    with mp.get_context("spawn").Pool(args.workers) as pool:
        results = pool.map(run_one, jobs)
    lines = [
        f"# Learner options on {args.env}: {args.phase}",
        "",
        f"Written by `python -m benchmarks.scripts.learner_gym {' '.join(command)}`"
        f" ({time.perf_counter() - t0:.0f} s): the tuned entry's budget (a setting named with its steps:"
        f" those), seeds {seeds.start}-{seeds.stop - 1}, {EVAL_EPISODES} evaluation episodes a seed; means"
        " over seeds. The protocol is the script's docstring.",
        "",
        *table(results, names),
    ]
    if args.phase == "screen":
        best = max(
            names, key=lambda n: (np.mean([r["caq"] for r in results if r["setting"] == n]), -names.index(n))
        )
        lines += ["", f"Choice by the protocol's rule: **{best}**."]
    else:
        caq = [r["caq"] for r in results if r["setting"] == args.choice]
        base = [r["caq"] for r in results if r["setting"] == BASELINE]
        p = stats.ttest_ind(caq, base, equal_var=False).pvalue
        verdict = "confirmed" if np.mean(caq) > np.mean(base) and p < 0.05 else "not confirmed"
        lines += [
            "",
            f"Confirmation rule: return higher at Welch's p < 0.05 (p {p:.3g})."
            f" **{args.choice}: {verdict}.**",
        ]
    numbered = "" if args.round in (11, 12) else f"-{args.round}"  # rounds 11-12 wrote the unnumbered files
    path = OUT / f"gym-{args.phase}{REPORT_SUFFIX[args.env]}{numbered}.md"
    path.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
