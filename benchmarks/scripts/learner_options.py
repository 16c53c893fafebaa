"""The learner options beyond the paper, ablated on the wall-following robot (issue 20).

    python -m benchmarks.scripts.learner_options screen  [--workers 2]
    python -m benchmarks.scripts.learner_options confirm --choice NAME [--workers 2]
    python -m benchmarks.scripts.learner_options diagnose [--workers 2]
    python -m benchmarks.scripts.learner_options screen --round 4 [--workers 2]
    python -m benchmarks.scripts.learner_options confirm --round 4 --choice NAME [--env ID] [--workers 2]
    python -m benchmarks.scripts.learner_options diagnose --round 4 --choice NAME [--workers 2]
    python -m benchmarks.scripts.learner_options {screen,confirm,diagnose} --round 5 [--choice NAME]
    python -m benchmarks.scripts.learner_options {screen,confirm,diagnose} --round 6 [--choice NAME]
    python -m benchmarks.scripts.learner_options {screen,confirm} --round 7 [--choice NAME]
    python -m benchmarks.scripts.learner_options confirm --round 8 --choice ς=0.5 [--env ID]
    python -m benchmarks.scripts.learner_options {screen,diagnose} --round 9
    python -m benchmarks.scripts.learner_options confirm --round 9 --choice NAME [--env ID]
    python -m benchmarks.scripts.learner_options {screen,diagnose} --round 10
    python -m benchmarks.scripts.learner_options confirm --round 10 --choice NAME [--env ID]
    python -m benchmarks.scripts.learner_options {screen,diagnose} --round 13
    python -m benchmarks.scripts.learner_options confirm --round 13 --choice NAME [--env ID]
    python -m benchmarks.scripts.learner_options {screen,diagnose} --round 14
    python -m benchmarks.scripts.learner_options confirm --round 14 --choice NAME [--env ID]
    python -m benchmarks.scripts.learner_options {screen,diagnose} --round 15
    python -m benchmarks.scripts.learner_options confirm --round 15 --choice NAME [--env ID]
    python -m benchmarks.scripts.learner_options {screen,diagnose} --round 17
    python -m benchmarks.scripts.learner_options confirm --round 17 --choice NAME [--env ID]
    python -m benchmarks.scripts.learner_options confirm --round 18 --choice NAME [--env ID]
    python -m benchmarks.scripts.learner_options screen --round 19
    python -m benchmarks.scripts.learner_options confirm --round 19 --choice NAME [--env ID]

Each option is one ContinuousActionQ argument on top of the shipped ``-conf tuned`` entry of
WallFollowing-v1 (``sb3_cq.zoo.hyperparameters``), run for 10,000 learning steps in the room (the paper's
budget) through ``benchmarks.scripts.regime.run_one``: failures and collisions over all of learning, and
10 evaluation episodes of the stock deployment loop ``model.predict(obs, deterministic=True)`` on seeds
never used in training (``seed * 100 + 500000 + k``), with the reflex alone on the same episodes; learn()'s
CPU steps/s of each run is its cost.

The protocol, fixed before anything was measured (this docstring's commit precedes the reports):

- ``screen``: every setting of ``SETTINGS`` on the training seeds 1000-1004 (the tuning seeds; the suites
  use 0-14 and the confirmations 2000+). The choice is the setting with the highest mean evaluation reward
  among those whose mean failures while learning are at most the tuned entry's on the same seeds and that
  collide nowhere (learning and evaluation); ties go to the setting nearer the paper (larger κ). Written to
  ``benchmarks/results/learner/screen.md``.
- ``confirm --choice NAME``: the choice and the tuned entry on the held-out seeds 2000-2009; the choice
  replaces the shipped setting only if its evaluation reward is higher at Welch's p < 0.05, its failures
  while learning are not higher and it collides nowhere. Written to ``benchmarks/results/learner/confirm.md``.

``diagnose`` (a measurement, no choice): for the tuned entry and κ = 0 on the training seeds, where the
deployed robot's steering comes from: the share of evaluation steps whose action is straight (|a| <= 5°, the
only ones that earn the lane reward), the share whose discrete action l is the one the reflex would take
in the same situation, the reflex's own straight share in those situations, and the share of units whose
greedy action is still the reflex's choice at the unit's centre. Written to
``benchmarks/results/learner/diagnose.md``.

Round 2 (``--round 2``), fixed before it ran, after round 1's confirmation failed and ``diagnose`` pointed at
resolution: ``SETTINGS_2``, ``reflex_refinement`` τ in {0.25, 0.5, 0.75} on top of the tuned entry, with the
same seeds, the same rule of choice and the same confirmation rule; written to ``screen-2.md`` and
``confirm-2.md``.

Round 3 (``--round 3``), fixed before it ran, after round 2 and the diagnosis that the learner never finds
out that an action the reflex never chose is better (a new unit's other actions start in [0, f k_q]):
``SETTINGS_3``, the count-based ``exploration_bonus`` c (selection by Q + c / √(1 + N)) on top of the tuned
entry. The grid is chosen from the reward scale of the tuned entry, not from any measurement: the lane
reward is 0.1 a step, so Q-values lie below 0.1 / (1 − γ) ≈ 5.7 (γ = 0.982), the reflex's action starts at
k_q = 4.33 and the others in [0, f k_q] = [0, 0.65]. An untried action (bonus c) outscores a well-tried
reflex action (bonus near 0) where the reflex's Q-value is below about its own + c: c = 0.5 tries the other
actions only where the reflex's Q-value has fallen near theirs (after failures), c = 1.5 where it is below
about 2 (a third of the value range), c = 4.5 nearly everywhere; and c decayed linearly from 4.5 to 0 over
learning (SB3's ``LinearSchedule``: broad exploration first, the greedy policy at the end). The same seeds
(screen 1000-1004, confirm 2000-2009), the same rule of choice (ties to the smaller c, nearer the paper)
and the same confirmation rule; written to ``screen-3.md`` and ``confirm-3.md``. ``diagnose --round 3``
measures the diagnosis's shares for the tuned entry and every round-3 setting on the training seeds, with
the share of (unit, action) pairs ever selected (``diagnose-3.md``). If the confirmation passes, the choice
and the tuned entry are also compared on WallFollowingFurnished-v1 with the same seeds and rule
(``confirm --round 3 --env WallFollowingFurnished-v1``, ``confirm-3-WallFollowingFurnished-v1.md``).
Round 4 (``--round 4``; first written as round 3 in b5f7c9e, renumbered because the exploration bonus
branch took round 3), fixed before it ran (this docstring's commit precedes its reports), after rounds 1
and 2 found no setting that beats the tuned entry and the diagnosis added that the learner uses each
transition once: ``SETTINGS_4``, experience replay (``replay_size`` K, ``replay_updates`` n;
sb3_cq/learners/replay.py, Lin 1992) on top of the tuned entry, n in {1, 4, 16} x K in {1000, 10000}
(K = 10,000 keeps all of a 10,000-step run; K = 1,000 the last 25 episodes or so), listed cheapest first
(n, then K) so that a tie goes to fewer replays, the setting nearer the paper. The same seeds (screen
1000-1004, confirm 2000-2009), the same rule of choice and the same confirmation rule as round 1; reports
``screen-4.md``, ``confirm-4.md``.
Then, whatever the outcome: ``diagnose --round 4 --choice NAME`` for the tuned entry and NAME, the screen's
choice or, when the rule keeps the tuned entry, the replay setting with the highest mean screen reward
(``diagnose-4.md``: straight share and agreement with the reflex, beside each setting's evaluation steering in
the screen). Only if the confirmation passes: ``confirm --round 4 --choice NAME --env
WallFollowingFurnished-v1`` on the same held-out seeds (``confirm-4-WallFollowingFurnished-v1.md``, a check in
the other room, no choice), then Pendulum-v1 as time allows.

Round 5 (``--round 5``; written and committed as round 3 on the branch ``smooth`` before it ran, renumbered
when the exploration bonus's round 3 and replay's round 4 reached main first, then run again under its
number: the runs are deterministic), after round 2's τ made units where the reflex's choice changes but
failed more while learning: ``SETTINGS_5``, ``neighbor_smoothing`` ς in {0.25, 0.5, 1} on top of the tuned
entry (Q read as a normalised Gaussian blend over the nearest unit and its ITPM neighbours, σ = ς times the
unit's distance to its nearest neighbour: at the unit's centre a neighbour at that distance weighs exp(−1 /
(2ς²)) of the unit, 0.0003, 0.14 and 0.61 for the three values; halfway between them both weigh the same
whatever ς). The same seeds (screen 1000-1004, confirm 2000-2009), budgets (10,000 steps, 10 evaluation
episodes a seed), the same rule of choice (ties to the smaller ς, the one nearer the paper) and the same
confirmation rule; written to ``screen-5.md`` and ``confirm-5.md``. ``diagnose --round 5`` measures the
diagnosis's shares for the tuned entry and every round-5 setting on the training seeds (``diagnose-5.md``).
If and only if the confirmation passes, the choice and the tuned entry are also compared on
WallFollowingFurnished-v1 (``confirm --round 5 --env WallFollowingFurnished-v1``) and on Pendulum-v1.

Round 6 (``--round 6``), fixed before it ran (this docstring's commit precedes its reports), after rounds 3-5
found no setting that beats the tuned entry on held-out seeds and every diagnosis found the same gap: most
units keep the reflex's action at their centre, yet the deployed robot takes the reflex's action in only about
half of the situations it visits, where the reflex itself goes straight 85-91% of the time
(``diagnose-5.md``): ``SETTINGS_6``, ``reflex_advice`` ω (sb3_cq/learners/advice.py: look-ahead advice,
Wiewiora, Cottrell & Elkan 2003, the potential Φ(x, ϱ) = ω at the reflex's action in the situation x itself)
on top of the tuned entry. The grid comes from the reward scale of the tuned entry, as round 3's did, not from
any measurement: Q-values lie below 0.1 / (1 − γ) ≈ 5.7, a new unit's reflex action starts at k_q = 4.33 and
the others in [0, f k_q] = [0, 0.65]; the learnt Q must beat the reflex's action at x by ω to override it. ω =
0.5 (about five steps of lane reward: the unit's own greedy action still wins wherever it leads the reflex's
action at x by more, as in a fresh unit), ω = 1.5 (a third of the value range) and ω = 4.5 (about k_q: the
reflex's action at x wins over every untried action, TD overrides it only after it has failed). Listed
smallest first: a tie goes to the smaller ω, nearer the paper. The same seeds (screen 1000-1004, confirm
2000-2009), budgets (10,000 steps, 10 evaluation episodes a seed), rule of choice and confirmation rule as
round 1; reports ``screen-6.md``, ``confirm-6.md``, and ``diagnose --round 6`` for every round-6 setting on
the training seeds (``diagnose-6.md``). Whatever the confirmation says, the screen's choice is also run on
held-out seeds in WallFollowingFurnished-v1 (``confirm --round 6 --choice NAME --env
WallFollowingFurnished-v1``), a check in the other room, no choice. The issue's targets (reward >= 14.26 at
10,000 steps, steering at or below the reflex's, 0 collisions) are read from the same confirmation tables.

Round 7 (``--round 7``), fixed before it ran (this docstring's commit precedes its reports), after round 6:
no new option, the combinations of round 5's choice ς = 0.5 (the one setting whose held-out failures while
learning were lower at p < 0.05, with the highest straight share of the diagnoses, 57%) with the best
setting of the other two rounds that act on the same measured cause, the action inside a receptive field:
round 1's κ (κ = 0.5 and κ = 0: the blend's half step around a_l moves a straight a_l out of the ±5° band)
and round 2's τ = 0.75 (units where the reflex's choice changes inside a field). ``SETTINGS_7``: ς = 0.5
alone (the reference), ς = 0.5 with κ = 0.5, with κ = 0, and with τ = 0.75, listed nearest the paper
first. The same seeds, budgets, rule of choice (against the tuned entry) and confirmation rule as round 1;
reports ``screen-7.md``, ``confirm-7.md``; if and only if the confirmation passes, the choice is also run in
WallFollowingFurnished-v1 on the held-out seeds (``confirm --round 7 --choice NAME --env
WallFollowingFurnished-v1``).

Round 8 (``--round 8``), fixed before it ran (this docstring's commit precedes its reports), after round 7's
screen chose ς = 0.5 alone again: a second, larger test of the one setting whose held-out failures while
learning were lower at p < 0.05 (rounds 5 and 7: 67 against 146 per run) while its held-out evaluation reward
was higher but not at p < 0.05 (10.00 against 8.98, p 0.51, 10 seeds). ``SETTINGS_8``: the tuned entry and
ς = 0.5, on 30 held-out seeds never used before (2010-2039: the confirmations used 2000-2009, the tuning
2000-2009, the suites 0-14), ``confirm --round 8 --choice ς=0.5`` (``confirm-8.md``) in the room, then,
whatever the room says, ``confirm --round 8 --choice ς=0.5 --env WallFollowingFurnished-v1`` on the same seeds
(``confirm-8-WallFollowingFurnished-v1.md``). The rule to ship ς = 0.5 in ``-conf tuned`` (the continuous
room entries WallFollowing-v1 and WallFollowingFurnished-v1): in the room, the confirmation rule of round 1
(evaluation reward higher at Welch's p < 0.05, failures while learning not higher, no collision); in the
furnished room, failures while learning and evaluation failures not higher and no collision. Nothing else is
chosen in this round; after both confirmations, a measurement: ``diagnose --round 8 --choice ς=0.5 --env
WallFollowingFurnished-v1`` (the training seeds, ``diagnose-8-WallFollowingFurnished-v1.md``), where the
furnished room's failures come from. Then, in both rooms (``diagnose --round 8 --choice ς=0.5 [--env
WallFollowingFurnished-v1]``, rewriting the furnished report with them), four more measured columns, added
after the round's confirmations because the tables show about as many units as failures while learning
(step 4 inserts a unit at every failure state): the share of units made at a failure state, the share of the
deployed robot's steps that such a unit classifies, and the straight share on those steps and on the others.

Round 9 (``--round 9``), fixed before it ran (this docstring's commit precedes its reports), after round 8's
diagnoses: about 80% of the tuned map's units are made at failure states, they classify about half of the
deployed robot's steps in both rooms, and the robot goes straight on 10-12% of those steps against 59-69% on
the others. ``SETTINGS_9``: ``insert_at_failures=False`` (a failure state inserts a unit only outside every
receptive field) on top of the tuned entry, alone and with round 8's ς = 0.5, nearest the paper first. After
round 8 (a room's gain that the furnished room did not share), the screen runs **both rooms** on the training
seeds 1000-1004 (``screen --round 9``, one report ``screen-9.md`` with both tables), and the rule of choice
is round 1's with its condition in both rooms: the highest mean evaluation reward in the room among the
settings whose mean failures while learning are at most the tuned entry's in each room and that collide
nowhere in either. The choice is confirmed on 30 held-out seeds never used before (2040-2069) in both rooms
(``confirm --round 9 --choice NAME [--env WallFollowingFurnished-v1]``), and ships in ``-conf tuned`` under
round 8's rule (``benchmarks.scripts.learner_summary``). ``diagnose --round 9`` measures every round-9
setting on the training seeds in the room.

Round 10 (``--round 10``), fixed before it ran (this docstring's commit precedes its reports), after round 9
found the units made at failure states both what keeps the robot safe and what makes it steer:
``SETTINGS_10``, ``failure_field`` ϕ (sb3_cq/learners/fields.py: a unit made at a failure state has the
receptive field ϕ k_r, so that it keeps the situations near its failure and the lane's inside gets units of
its own from the reflex) on top of the tuned entry, ϕ in {0.75, 0.5, 0.25} (halving the field's reach twice
from a quarter off; no measurement chose them), nearest the paper first. The same two-room screen and rule
of choice as round 9 (``screen --round 10``, ``screen-10.md``), the choice confirmed on 30 held-out seeds
never used before (2070-2099) in both rooms (``confirm --round 10 --choice NAME [--env
WallFollowingFurnished-v1]``), shipped under round 8's rule; ``diagnose --round 10`` measures every round-10
setting on the training seeds in the room.

Round 13 (``--round 13``; rounds 11 and 12 are Gymnasium tasks, ``benchmarks.scripts.learner_gym``), fixed
before it ran (this docstring's commit precedes its reports), after round 10: the smaller fields of the units
made at failure states steered less, and every ϕ failed more while learning. ``SETTINGS_13``:
``predict_failure_field`` ϕ_p (``sb3_cq.learners.fields``: the field ϕ_p k_r in ``predict`` alone, learning
unchanged, so failures while learning are the tuned entry's, run for run) on top of the tuned entry, ϕ_p in
{0.75, 0.5, 0.25} (round 10's grid, no measurement chose it), nearest the paper first. The same two-room
screen and rule of choice as round 9 (``screen --round 13``, ``screen-13.md``), the choice confirmed on 30
held-out seeds never used before (2100-2129) in both rooms (``confirm --round 13 --choice NAME [--env
WallFollowingFurnished-v1]``), shipped under round 8's rule (in the furnished room: failures while learning
and evaluation failures not higher, no collision); ``diagnose --round 13`` measures every round-13 setting
on the training seeds in the room.

Round 14 (``--round 14``), fixed before it ran (this docstring's commit precedes its reports and the
option's code), after rounds 2, 6, 9, 10 and 13 measured one trade-off five ways: whatever makes the robot
act as the reflex does where it drives (τ, ω, smaller fields) also brings back the reflex's failures, because
each of those settings decides *by rule* where the reflex acts, while TD is left to learn where it is wrong
through Q-values that hold for whole receptive fields. ``SETTINGS_14``: ``reflex_as_action`` (an (M+1)-th
action in every unit, "act as the reflex acts in the situation x itself", whose value Q(i, R) TD learns as
any action's: a unit keeps following the reflex across its field until following it there has cost more
than a fixed action, so *where* the reflex acts is learnt per unit), alone and with κ = 0 (no blend: the
fixed actions executed exactly, as the reflex's are; round 1's κ = 0 alone, 7.86 against 8.98 held out, is
not repeated). No grid: the option has no number to choose. The same two-room screen and rule of choice as
round 9 (``screen --round 14``, ``screen-14.md``, training seeds 1000-1004), the choice confirmed on 30
held-out seeds never used before (2130-2159) in both rooms (``confirm --round 14 --choice NAME [--env
WallFollowingFurnished-v1]``), shipped under round 8's rule (in the furnished room: failures while learning
and evaluation failures not higher, no collision); ``diagnose --round 14`` measures every round-14 setting on
the training seeds in the room (a unit whose greedy action is the reflex's column counts as keeping the
reflex's action).

Round 15 (``--round 15``), fixed before it ran (this docstring's commit precedes its reports and the
option's code), after round 14: with the reflex's column R the robot drove as straight as the reflex (70.6%
of its steps) but failed about as often as half the reflex (4.1 an episode), and after 10,000 steps 99% of
its units still selected R (``diagnose-14.md``): a new unit's R started k_q (1 − f) = 3.7 above every fixed
action, while one failure lowers R by about α · 3 = 0.3 in the unit whose trace is 1 (α = 0.103, z = −3,
k_q = 4.33 of the tuned entry), so a unit gives R up only after about a dozen failures. ``SETTINGS_15``:
``reflex_as_action`` with ``reflex_action_lead`` μ: the paper's own row for the M fixed actions (the reflex's
action at the centre k_q, the others in [0, f k_q]) and R at k_q + μ, so that a unit follows the reflex
until R has lost μ, then falls back on the paper's unit. The grid comes from that scale, not from any
measurement: μ = 0.3 (R given up after about one failure in the unit), 1 (about three) and 3 (about ten,
near round 14's 3.7), smallest first (a tie goes to the smaller lead, nearer the paper's unit). The same
two-room screen and rule of choice as round 9 (``screen --round 15``, ``screen-15.md``, training seeds
1000-1004), the choice confirmed on 30 held-out seeds never used before (2160-2189) in both rooms
(``confirm --round 15 --choice NAME [--env WallFollowingFurnished-v1]``), shipped under round 8's rule;
``diagnose --round 15`` measures every round-15 setting on the training seeds in the room.

Round 17 (``--round 17``), fixed before it ran (this docstring's commit precedes its reports and the
code that lets the two options run together), after round 15: the two settings whose held-out gains were
significant each failed round 8's rule to ship in the other room. ς = 0.5 (round 8) raised the room's
evaluation reward at p < 0.05 and failed more in the furnished room; R with μ = 0.3 (round 15) raised the
furnished room's evaluation reward at p < 0.001 with fewer evaluation failures, and was not confirmed in the
room. They act on different parts of the measured cause: ς lets the action change inside a receptive field
(the values of neighbouring units blended), R lets a unit follow the reflex where TD has not found better.
``SETTINGS_17``: the tuned entry and the two combined at their rounds' choices (``neighbor_smoothing`` 0.5,
``reflex_as_action`` with ``reflex_action_lead`` 0.3), no new grid. The same two-room screen and rule of
choice as round 9 (``screen --round 17``, ``screen-17.md``, training seeds 1000-1004), the choice confirmed
on 30 held-out seeds never used before (2190-2219) in both rooms (``confirm --round 17 --choice NAME [--env
WallFollowingFurnished-v1]``), shipped under round 8's rule; ``diagnose --round 17`` in the room.

Round 18 (``--round 18``), fixed before it ran (this docstring's commit precedes its reports), after round
17's screen: in the room the combination of ς = 0.5 and R with μ = 0.3 had an evaluation reward of 14.79 on
the training seeds (the tuned entry 5.02, p 0.02), above issue 20's room target, while in the furnished room
it failed more than the tuned entry, while learning and deployed, so the two-room rule kept the tuned entry
and round 17 has nothing to confirm. Round 18 chooses nothing and ships nothing: it measures that setting on
30 held-out seeds never used before (2220-2249) against the issue's room targets (``confirm --round 18
--choice "ς=0.5, R lead μ=0.3"``, ``confirm-18.md``: the same table and the round-1 confirmation sentence,
read by ``learner_summary`` against the targets), then in the furnished room on the same seeds (``--env
WallFollowingFurnished-v1``, for the record), and ``diagnose --round 18 --choice NAME --env
WallFollowingFurnished-v1`` on the training seeds: where the furnished room's failures come from.

Round 19 (``--round 19``), fixed before it ran (this docstring's commit precedes its reports and the
option's code), after round 18: with R leading in every new unit the robot follows the reflex on 78% of its
steps in the furnished room, where the reflex fails 23-31 times an episode, and rounds 9-10 and 13 found the
units made at failure states to be what keeps the paper's learner safe (without them, or with their fields
smaller, it fails far more). ``SETTINGS_19``: ``reflex_lead_at_failures=False`` (a unit made at a failure
state gets the paper's own row with R at k_q − μ, so it starts as the paper's unit, the reflex's fixed
action at that state; the units made outside every field keep R at k_q + μ) with round 15's μ = 0.3, alone
and with round 8's ς = 0.5 (rounds 17-18's combination). No grid. The same two-room screen and rule of
choice as round 9 (``screen --round 19``, ``screen-19.md``, training seeds 1000-1004), the choice confirmed
on 30 held-out seeds never used before (2250-2279) in both rooms (``confirm --round 19 --choice NAME [--env
WallFollowingFurnished-v1]``), shipped under round 8's rule.

Round 20 (``--round 20``), fixed before it ran (this docstring's commit precedes its reports and the
option's code), after round 19: giving the units made at failure states the paper's row did not bring the
furnished room's safety back, so its failures come also from the units made outside every field, which
follow R (78% of the steps, ``diagnose-18-WallFollowingFurnished-v1.md``) where the reflex fails 23-31 times
an episode. There R is given up only as TD lowers it: with ς = 0.5 a failure's δ is shared among the blend's
units (w_j), and a unit with few visits (about 1,000 units in 10,000 steps there) keeps R's lead through
several failures. ``SETTINGS_20``: ``reflex_yields_at_failures`` (at a failure, after the TD update, every
unit that had a trace before x' closes R's lead over its best fixed action in proportion to its trace on R,
Q(j, R) ← Q(j, R) − e(j, R) max(0, Q(j, R) − max_a Q(j, a)): the unit that acted last gives the reflex up at
once, the earlier ones in part, each in the share of the failure that TD gives it) with round 15's μ = 0.3,
alone and with round 8's ς = 0.5, and with ς = 0.5 and round 15's next lead μ = 1 (with the lead given up at
failures, μ no longer counts failures; it says how long R holds where it does not fail). No other grid. The
same two-room screen and rule of choice as round 9 (``screen --round 20``, ``screen-20.md``, training seeds
1000-1004), the choice confirmed on 30 held-out seeds never used before (2280-2309) in both rooms
(``confirm --round 20 --choice NAME [--env WallFollowingFurnished-v1]``), shipped under round 8's rule;
``diagnose --round 20 --env WallFollowingFurnished-v1`` measures every round-20 setting there.

Round 21 (``--round 21``), fixed before it ran (this docstring's commit precedes its reports and the code
that writes its test), after round 20: issue 20's furnished-room target is to beat *the reflex* in failures
and reward at p < 0.05 (the tuning report's 10 seeds gave p 0.12 and 0.29 for the tuned entry), which no
report of this script has tested: they compare each setting with the tuned entry. Round 21 chooses and
ships nothing: it measures the tuned entry and round 20's choice (``R lead μ=0.3, yields``, the only setting
of these rounds whose held-out furnished-room failures while learning were not above the tuned entry's with
a higher evaluation reward) against the reflex alone on the same evaluation episodes, on 30 held-out seeds
never used before (2310-2339), in both rooms (``confirm --round 21 --choice "R lead μ=0.3, yields" [--env
WallFollowingFurnished-v1]``). The test, for each setting: the per-seed evaluation reward and evaluation
failures (means over the seed's 10 episodes) against the reflex's on the same episodes, paired t-test over
the 30 seeds, two-sided; the target is met when the reward is higher and the failures lower, each at
p < 0.05. The report's confirmation sentence (against the tuned entry) is kept for the record.

Round 22 (``--round 22``): a search of the map's hyperparameters with the reflex's column on; its protocol
is the docstring of ``benchmarks.scripts.learner_search``, which chooses the setting this script confirms
(``confirm --round 22 --choice "search #N" [--env WallFollowingFurnished-v1]``, seeds 2340-2369).

Round 23 (``--round 23``), fixed before it ran (this docstring's commit precedes its reports), after round
22's search (``search-22.md``) chose nothing by its rule: no trial gained reward in both rooms over the
tuned entry on the training seeds. Its best trial that meets round 9's conditions, trial 70 (ς = 0.25,
μ = 0.995, the yield on, k_r 0.467, α 0.394, λ 0.838, γ 0.9906, f 0.044), gained 10.85 in the room (15.87
against 5.02, failures while learning 39.8 against 133.6) and lost 3.50 in the furnished room (-14.00
against -10.50, within the standard error of the tuned entry's 5-seed mean there, 3.3; failures while
learning 534.6 against 682.2; evaluation failures 7.22 against 6.20). This is a new decision taken after
seeing round 22, said as such: round 23 takes that trial (``search #70``, its settings read from
``search-22.json``) to 30 held-out seeds never used before (2370-2399; round 22's reserved 2340-2369 stay
unused) in both rooms (``confirm --round 23 --choice "search #70" [--env WallFollowingFurnished-v1]``),
with round 21's paired test against the reflex, and ships it in ``-conf tuned`` only under round 8's rule
(confirmed in the room; in the furnished room failures while learning and evaluation failures not higher,
no collision), the same rule as every round.

Round 24 (``--round 24``), fixed before it ran (this docstring's commit precedes its reports and the
option's code), after round 23: ``search #70`` reached issue 20's room reward on held-out seeds (14.57) but
steers above the reflex (1,882 against 1,588 degrees an episode), and fails about a third as often as the
tuned entry while learning (50 against 137 a run), a budget it can spend on trying what the reflex's column
hides: in continuous mode the paper's selection never explores (ε is the discrete mode's), so a unit's
fixed actions other than the one it starts with are never valued by TD. ``SETTINGS_24``: search #70 itself
and with ``fixed_action_exploration`` ε_f (continuous mode with the reflex's column: with probability ε_f
a step takes one of the M fixed actions uniformly at random, executed exactly, in place of the greedy
choice: section 3.1's ε-greedy over the fixed actions) at 0.05, 0.1 and 0.2, and decayed linearly from 0.2
to 0 over learning (SB3's ``LinearSchedule``), smallest first. The same two-room screen on the training
seeds 1000-1004 (``screen --round 24``, ``screen-24.md``), with a rule of choice for steering: among the
settings that meet round 9's conditions (mean failures while learning at most the tuned entry's in each
room, no collision in either) and whose mean room reward is at least search #70's on the same seeds, the
one with the lowest mean evaluation steering in the room (a tie to the one listed first); search #70 itself
when no ε_f setting qualifies (then nothing to confirm). The choice is confirmed on 30 held-out seeds never
used before (2400-2429) in both rooms against the tuned entry (``confirm --round 24 --choice NAME [--env
WallFollowingFurnished-v1]``), with round 21's paired test against the reflex, and shipped under round 8's
rule; its steering is read against the reflex's by ``learner_summary``.

Round 25 (``--round 25``), fixed before it ran (this docstring's commit precedes its reports and the code
that writes its test), after rounds 23-24: search #70 met the room's reward target on held-out seeds and did
not ship for 3 collisions while learning on one of 30 furnished-room seeds (all on recovery steps, where
the env's reflex acts), while the tuned entry itself collided in 4 of the 7 furnished-room held-out reports
(``learner_summary``). Round 25 chooses and ships nothing: it measures the tuned entry and search #70 on 60
held-out seeds never used before (2430-2489) in both rooms (``confirm --round 25 --choice "search #70"
[--env WallFollowingFurnished-v1]``), to say whether search #70 collides more often than the tuned entry and
whether its room reward holds on a second set of seeds. The test: the number of runs with at least one
collision (learning or evaluation) of each setting, Fisher's exact test (two-sided) between the two; the
report's confirmation sentence and round 21's paired test are kept for the record. Round 8's rule to ship
is not changed by it.

Round 26 (``--round 26``), fixed before it ran (this docstring's commit precedes its reports). Round 8's
rule asks a candidate for no collision in its 30 furnished-room runs; ``learner_summary`` counts the tuned
entry's own collisions there: it collided in 5 of its 8 held-out furnished-room reports, so that condition
rejects the shipped entry itself more often than not, and cannot tell a safer setting from a riskier one.
Round 26 revises that one condition, before measuring anything with it, and keeps every other: the
candidate's runs with a collision (learning or evaluation, ``learner_tables.collision_runs``) must be no
more than the tuned entry's on the same seeds. It tests search #70 (rounds 22-25; its settings from
``search-22.json``) against the tuned entry on 60 held-out seeds never used before (2490-2549) in both rooms
(``confirm --round 26 --choice "search #70" [--env WallFollowingFurnished-v1]``). Search #70 ships in
``-conf tuned`` for WallFollowing-v1 and WallFollowingFurnished-v1 if (1) in the room its evaluation reward
is higher at Welch's p < 0.05, its failures while learning are not higher and it collides nowhere (the
report's confirmation sentence), and (2) in the furnished room its failures while learning and its
evaluation failures are not higher and its runs with a collision are no more than the tuned entry's. The
discrete entries (WallFollowingDiscrete-v1, WallFollowingFurnishedDiscrete-v1) keep their settings, search
#70 never having been measured in discrete mode. Otherwise nothing ships.

Round 27 is a second search (``benchmarks.scripts.learner_search --round 27``, its protocol in that
script's docstring); round 28 (``--round 28``) confirms its choice, if it has one (``confirm --round 28
--choice "search 27 #N" [--env WallFollowingFurnished-v1]``, seeds 2550-2609), under round 26's rule.

Round 29 (``--round 29``), fixed before it ran (this docstring's commit precedes its reports), after a
measurement of where search #70's deployed steering comes from on the training seeds 1000-1004 (a diagnosis,
no choice: ``benchmarks.scripts.steering_sources``, ``steering-29.md``): 15.6% of its evaluation steps in the
room (27.6% in the furnished room) take the fixed action −15° in a unit made at a failure state where the
reflex would go straight; executing the reflex wherever it goes straight brings the reflex's failures back
(room reward 15.87 → −7.48, failures 0.28 → 8.34 an episode), and so does replacing the ±15° turns by ±5°,
7.5° or 10° (−16.34, 7.63, 13.97): the turns are what keeps it safe, and the five actions offer no turn
inside the straight band |a| <= 5°, the only steps that earn the lane reward, while SAC's 1,244 degrees
an episode at 80% straight steps is a correction near ±5° on most steps. ``SETTINGS_29``: search #70 with
``n_actions`` M = 9, 13 and 25 (7.5°, 5° and 2.5° apart over [−30°, 30°]; each keeps the reflex's five
actions among its own, so R and a new unit's row are unchanged; M = 13 has ±5°, the band's edge, as fixed
actions and the section-3.2 blend reaches between them), fewest actions first. No other grid. The same
two-room screen and rule of choice as round 9 (``screen --round 29``, ``screen-29.md``, training seeds
1000-1004: the highest mean room reward among the settings whose mean failures while learning are at most
the tuned entry's in each room and that collide in neither). The choice, if it is not the tuned entry, is
confirmed on 60 held-out seeds never used before (2610-2669) in both rooms (``confirm --round 29 --choice
NAME [--env WallFollowingFurnished-v1]``) and ships in ``-conf tuned`` for the two continuous entries only
under round 26's rule.

Round 30 (``--round 30``), fixed before it ran (this docstring's commit precedes its reports), after round
29: finer fixed actions alone do not let the map find the corrections inside the straight band, because a
new unit favours only the reflex's choice and the paper's continuous selection never explores, while round
24's ε_f, drawing uniformly among all M, turned up to 60° away from the executed action and each draw that
ended in a failure made a unit. ``SETTINGS_30``: ``fixed_action_exploration_radius`` r_f, ε_f drawn among
the fixed actions next to the one the greedy choice executes (the issue's "noise around the blended action
in continuous mode"): on the five actions with r_f = 1 (the next action, 15° away) at ε_f = 0.1 (round 24's
middle value), and on round 29's M = 25 with r_f = 2 (within 5° of the executed action, the straight band's
width) at ε_f = 0.05, 0.1 and 0.2 (round 24's grid); with search #70 and round 29's M = 25 alone for
reference. Listed nearest the paper first. No other grid. The same two-room screen and rule of choice as
round 9 (``screen --round 30``, ``screen-30.md``, training seeds 1000-1004). The choice, if it is not the
tuned entry, is confirmed on 60 held-out seeds never used before (2670-2729) in both rooms (``confirm
--round 30 --choice NAME [--env WallFollowingFurnished-v1]``) and ships in ``-conf tuned`` for the two
continuous entries only under round 26's rule. Its cost in learn() steps/s is in the screen's table.

Round 31 (``--round 31``), fixed before it ran (this docstring's commit precedes its reports), after rounds
24 and 30. Both measured the same cost of exploration: each explored step that ends in a failure makes a
unit at the failure state (the paper's step 4), and those units turn over their whole field (46 units
without ε_f, 130-703 with round 24's draws, 73-147 with round 30's). ``SETTINGS_31``: search #70 with
``insert_at_exploratory_failures=False`` (a failure reached by a non-greedy action inserts a unit only
outside every field; TD still learns from it) and ε_f = 0.05 and 0.1, ε_f decayed linearly from 0.2 to 0
(round 24's schedule), and round 30's M = 25 with ε_f = 0.1, r_f = 2. One condition of the rule is
revised before measuring, and the reason is issue 20's own target. Round 9's rule caps the failures while
learning at the tuned entry's on the same seeds. Since round 26 that is search #70, which fails about a
third as often while learning as the entry before it (40 against 134 in the room on these seeds). The
issue's target is "no more than today's tuned CAQ", the entry before round 26. Capped at search #70's
figure, every setting that explores is excluded before its final policy is read. So round 31 caps the
failures while learning at the entry before round 26's: tune_caq's trial caq-furnished-v1-f#57, which
the discrete entries keep (``learner_rounds.BEFORE_26``), measured in the same runs. Every other
condition is kept. The screen (``screen --round 31``, ``screen-31.md``, both rooms, training seeds
1000-1004) chooses the highest mean room reward among the settings other than that reference whose mean
failures while learning are at most the reference's in each room and that collide in neither. If the
choice is not the tuned entry, it is confirmed on 60 held-out seeds never used before (2730-2789) in both
rooms, with the tuned entry and the reference (``confirm --round 31 --choice NAME [--env
WallFollowingFurnished-v1]``). It ships in ``-conf tuned`` for the two continuous entries only if both hold:
(1) in the room its evaluation reward is higher than the tuned entry's at Welch's p < 0.05, its failures
while learning are not higher than the reference's, and it collides nowhere; (2) in the furnished room its
failures while learning are not higher than the reference's, its evaluation failures are not higher than
the tuned entry's, and its runs with a collision are no more than the tuned entry's.

Round 32 (``--round 32``), fixed before it ran (this docstring's commit precedes its reports): a measurement
that round 26 left open. Round 26 shipped search #70 in the continuous wall-following entries only, because
it had never run in discrete mode; the discrete entries (WallFollowingDiscrete-v1,
WallFollowingFurnishedDiscrete-v1) keep the settings from before round 26. ``SETTINGS_32``: the discrete
entry and search #70's settings over it (its action_mode stays discrete: ε-greedy over the five actions
and R, with Table 1's ε = 0). The same two-room screen and rule of choice as round 9, on the discrete
rooms (``screen --round 32 --env WallFollowingDiscrete-v1``, ``screen-32-WallFollowingDiscrete-v1.md``,
training seeds 1000-1004). If the choice is search #70, it is confirmed on 60 held-out seeds never used
before (2790-2849) in both discrete rooms (``confirm --round 32 --choice "search #70" --env
WallFollowingDiscrete-v1`` and ``--env WallFollowingFurnishedDiscrete-v1``). It ships in the two discrete
entries of ``-conf tuned`` under round 26's rule, read with the discrete rooms in place of the continuous
ones.

Round 33 (``--round 33``), fixed before it ran (this docstring's commit precedes its reports), after round 32:
in discrete mode search #70 steered below the reflex on held-out seeds (1,556 against 1,574 degrees an
episode), where in continuous mode it steers 1,879-1,985 against the reflex's 1,576-1,588 (rounds 25, 26,
29, 30). The difference between the two is the section-3.2 blend, which moves the executed action up to
half a step from the best action (the paper's own "slightly over 1° more per step", section 4); κ = 0
executes the best action exactly, as discrete mode with ε = 0 does. ``SETTINGS_33``: the tuned entry and
``search #70, κ=0``. No screen: the training seeds are those search #70 was chosen on (round 22), where its
reward is above its held-out mean (15.87 against 14.11), so a screen there favours it. The one setting goes
straight to 60 held-out seeds never used before (2850-2909) in both rooms (``confirm --round 33 --choice
"search #70, κ=0" [--env WallFollowingFurnished-v1]``). Its rule is for the steering target, since a change
aimed at steering need not raise the reward: in the room, evaluation steering lower than the tuned entry's at
Welch's p < 0.05, the mean evaluation reward not lower, failures while learning not higher, and no
collision (``learner_tables.confirmed_straighter``); in the furnished room, round 26's conditions (failures
while learning and evaluation failures not higher, runs with a collision no more than the tuned entry's).
If both hold, it ships in ``-conf tuned`` for the two continuous entries; otherwise nothing ships.

Round 34 (``--round 34``), a decision taken after seeing round 33 and said as such here, fixed before round
34 ran (this docstring's commit precedes its reports). Round 33's setting met every condition of its rule in
both rooms but one: in the room it failed 59.9 times while learning against the tuned entry's 50.5 (p
0.048). Both figures lie far below issue 20's cap, "no more than today's tuned CAQ" (the entry before round
26, 134 on the training seeds), which round 31 already made the cap for the same reason: capped at search
#70's own figure, a change that trades a few failures while learning for a better final policy is rejected
before that policy is read. Round 33's seeds are not reused. Round 34 takes the same setting (``search #70,
κ=0``) to 60 held-out seeds never used before (2910-2969) in both rooms, with the tuned entry and round 31's
reference (``learner_rounds.BEFORE_26``) measured in the same runs (``confirm --round 34 --choice "search
#70, κ=0" [--env WallFollowingFurnished-v1]``). The rule is round 33's, with round 31's cap on the failures
while learning in both rooms. In the room: evaluation steering lower than the tuned entry's at Welch's
p < 0.05, the mean evaluation reward not lower, failures while learning not higher than the reference's, and
no collision. In the furnished room: failures while learning not higher than the reference's, evaluation
failures not higher than the tuned entry's, and runs with a collision no more than the tuned entry's. If
both hold, it ships in ``-conf tuned`` for the two continuous entries; otherwise nothing ships.

Round 41 (``--round 41``), fixed before it ran (this docstring's commit precedes its reports), after round 34
shipped κ = 0. Round 29 screened finer fixed actions (M = 9, 13, 25) under κ = 1. There the section-3.2
blend moved the executed action up to half a step from the best action, so a fixed ±5° (M = 13) or ±2.5°
(M = 25) was executed only blended with its neighbours. The measured reason the room's reward stops near 16
(``steering-29.md``, ``steering-34.md``) is that the five actions offer no correction inside the straight
band |a| <= 5°. Under κ = 0 a finer fixed action is executed exactly. ``SETTINGS_41``: the tuned entry
(search #70, κ = 0), round 31's reference (``learner_rounds.BEFORE_26``), and the tuned entry with M = 9,
13 and 25 (round 29's grid: each keeps the reflex's five actions among its own), fewest actions first. No
other grid. The screen (``screen --round 41``, ``screen-41.md``, both rooms, training seeds 1000-1004)
chooses by round 31's rule: the highest mean room reward among the settings other than the reference whose
mean failures while learning are at most the reference's in each room and that collide in neither. If the
choice is not the tuned entry, it is confirmed on 60 held-out seeds never used before (2970-3029) in both
rooms, with the tuned entry and the reference (``confirm --round 41 --choice NAME [--env
WallFollowingFurnished-v1]``). It ships in ``-conf tuned`` for the two continuous entries only under round
31's rule: (1) in the room its evaluation reward is higher than the tuned entry's at Welch's p < 0.05, its
failures while learning are not higher than the reference's, and it collides nowhere; (2) in the furnished
room its failures while learning are not higher than the reference's, its evaluation failures are not
higher than the tuned entry's, and its runs with a collision are no more than the tuned entry's.

``SETTINGS``: κ (``blend_scale``) constant at 1 (the tuned entry today, the paper's blend), 0.5, 0.25 and 0,
and decayed linearly from 1 to 0 over learning (SB3's ``LinearSchedule``).
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.paths import ROOT
from benchmarks.scripts.learner_rounds import (
    BASELINE,
    FAILURE_REFERENCE,
    ROUND_CONFIRM_SEEDS,
    ROUNDS,
    TWO_ROOM_SCREENS,
)
from benchmarks.scripts.learner_tables import (
    COLLISIONS_FROM_ROUND,
    PAIRED_FROM_ROUND,
    STEERING_CONFIRMATIONS,
    STEERING_RULE,
    STEPS,
    against_reflex,
    choose,
    choose_straighter,
    collision_runs,
    confirmed,
    confirmed_straighter,
    diagnosis_table,
    table,
)
from benchmarks.scripts.regime import run_one

ENV_ID = "WallFollowing-v1"
SCREEN_SEEDS = range(1000, 1005)
CONFIRM_SEEDS = range(2000, 2010)
OUT = ROOT / "benchmarks" / "results" / "learner"


def _linear_decay(start: float = 1.0) -> Any:
    from stable_baselines3.common.utils import LinearSchedule

    return LinearSchedule(start, 0.0, 1.0)  # from start at the beginning to 0 at the end of learning


def _kwargs(name: str, env_id: str = ENV_ID) -> dict[str, Any]:
    from sb3_cq.zoo import hyperparameters

    kwargs = hyperparameters("caq", env_id, conf="tuned")
    kwargs.pop("policy", None)
    every = {name: value for settings in ROUNDS.values() for name, value in settings.items()}
    for key, value in every[name].items():
        if value == "linear":
            value = _linear_decay()
        elif isinstance(value, tuple):  # ("linear", start)
            value = _linear_decay(value[1])
        kwargs[key] = value
    return kwargs


def _job(job: tuple[str, int, str]) -> dict[str, Any]:
    name, seed, env_id = job
    return run_one((name, _kwargs(name, env_id), env_id, seed, STEPS))


def _diagnosis(job: tuple[str, int, str]) -> dict[str, Any]:
    # one run learnt as run_one learns it, then its evaluation episodes stepped with the reflex consulted
    name, seed, env_id = job
    import gymnasium as gym
    import wallfollow  # noqa: F401

    from benchmarks.scripts.regime import EVAL_SEED_OFFSET, EVAL_SEEDS
    from sb3_cq import ContinuousActionQ

    model = ContinuousActionQ("ITPMPolicy", gym.make(env_id), seed=seed, **_kwargs(name, env_id))
    learner = model.policy.learner
    made_at_failure = _record_insertions(learner)
    model.learn(STEPS)
    env = gym.make(env_id)
    reflex = env.unwrapped.reflex
    actions = np.asarray(learner.actions)
    steps = straight = agree = reflex_straight = 0
    failure_unit_steps = failure_unit_straight = 0  # steps classified by a unit made at a failure
    for k in range(EVAL_SEEDS):
        obs, _ = env.reset(seed=seed * 100 + EVAL_SEED_OFFSET + k)
        done = False
        while not done:
            action, _ = model.predict(obs, deterministic=True)
            _, best, inside = learner.greedy_actions(obs[None].astype(np.float64))
            chosen = int(best[0]) if inside[0] else int(np.argmin(np.abs(actions - float(action[0]))))
            by_reflex = int(np.argmin(np.abs(actions - float(np.asarray(reflex(obs)).reshape(-1)[0]))))
            steps += 1
            straight += abs(float(action[0])) <= 5.0 / 30.0
            nearest = int(learner.itpm.nearest_batch(learner._map_input(obs[None].astype(np.float64)))[0][0])
            if made_at_failure.get(nearest, False):
                failure_unit_steps += 1
                failure_unit_straight += abs(float(action[0])) <= 5.0 / 30.0
            agree += chosen == by_reflex
            reflex_straight += abs(float(actions[by_reflex])) <= 5.0 / 30.0
            obs, _, terminated, truncated, _ = env.step(action)
            done = terminated or truncated
    centres = learner.itpm.positions.astype(np.float32)
    greedy = learner.itpm.q_values.argmax(axis=1)
    at_centre = [
        int(np.argmin(np.abs(actions - float(np.asarray(reflex(c)).reshape(-1)[0])))) for c in centres
    ]
    return {
        "setting": name,
        "seed": seed,
        "straight": straight / steps,
        "agree": agree / steps,
        "reflex_straight": reflex_straight / steps,
        # a unit on the reflex's column R (reflex_as_action; else -1, never an argmax) keeps its action
        "units_reflex": float(np.mean((greedy == np.array(at_centre)) | (greedy == learner.reflex_column))),
        "units": len(centres),
        "units_at_failures": float(np.mean([made_at_failure.get(u, False) for u in range(len(centres))])),
        "failure_unit_steps": failure_unit_steps / steps,
        "failure_unit_straight": failure_unit_straight / max(failure_unit_steps, 1),
        "other_straight": (straight - failure_unit_straight) / max(steps - failure_unit_steps, 1),
        # the share of (unit, action) pairs ever selected (counted with the exploration bonus only)
        "tried": float(np.mean(learner.itpm.visits > 0)) if learner.counts_visits else float("nan"),
    }


def _record_insertions(learner: Any) -> dict[int, bool]:
    # which units step 4 inserts at a failure state (True) or outside every receptive field (False): every
    # insertion goes through the learner's _perceive (start, and the general path the compiled step defers to)
    made: dict[int, bool] = {}
    perceive = learner._perceive

    def recording(x: np.ndarray, failure: bool, x_env: np.ndarray) -> Any:
        seen = perceive(x, failure, x_env)
        if seen.new_unit >= 0:
            made[seen.new_unit] = bool(failure)
        return seen

    learner._perceive = recording
    return made


def measure(
    names: list[str], seeds: range, workers: int, job: Any = _job, env_id: str = ENV_ID
) -> list[dict[str, Any]]:
    jobs = [(name, seed, env_id) for name in names for seed in seeds]
    if workers <= 1:
        return [job(one) for one in jobs]
    with mp.get_context("spawn").Pool(workers) as pool:
        return pool.map(job, jobs)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("phase", choices=("screen", "confirm", "diagnose"))
    parser.add_argument("--choice", help="confirm: the setting chosen by screen")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--round", type=int, choices=sorted(ROUNDS), default=1, help="the settings' round")
    parser.add_argument("--env", default=ENV_ID, help=f"the env id (default {ENV_ID})")
    command = sys.argv[1:] if argv is None else argv
    args = parser.parse_args(command)
    t0 = time.perf_counter()
    if args.phase == "diagnose" and args.round == 1:
        names, seeds = [BASELINE, "κ=0"], SCREEN_SEEDS
    elif args.phase == "diagnose" and args.choice is None:  # every setting of the round (round 3)
        names, seeds = list(ROUNDS[args.round]), SCREEN_SEEDS
    elif args.phase == "diagnose":  # the tuned entry and one setting (round 4)
        if args.choice not in ROUNDS[args.round]:
            parser.error(f"--choice must be one of {list(ROUNDS[args.round])}")
        names, seeds = [BASELINE, args.choice], SCREEN_SEEDS
    elif args.phase == "screen":
        names, seeds = list(ROUNDS[args.round]), SCREEN_SEEDS
    else:
        if args.choice not in ROUNDS[args.round]:
            parser.error(f"--choice must be one of {list(ROUNDS[args.round])}")
        names, seeds = [BASELINE, args.choice], ROUND_CONFIRM_SEEDS.get(args.round, CONFIRM_SEEDS)
        if args.round in FAILURE_REFERENCE:  # round 31: the failures' limit measured on the same seeds
            names.insert(1, FAILURE_REFERENCE[args.round])
    job = _diagnosis if args.phase == "diagnose" else _job
    reference = FAILURE_REFERENCE.get(args.round, BASELINE)  # whose failures while learning are the limit
    results = measure(names, seeds, args.workers, job, args.env)
    lines = [
        f"# Learner options on {args.env}: {args.phase}",
        "",
        f"Written by `python -m benchmarks.scripts.learner_options {' '.join(command)}`"
        f" ({time.perf_counter() - t0:.0f} s): {STEPS:,} learning steps,"
        f" seeds {seeds.start}-{seeds.stop - 1},"
        " 10 evaluation episodes a seed; means ± std over seeds; p: Welch's t-test against the tuned entry;"
        " failures while learning: the total of a run. The protocol is the script's docstring.",
        *(diagnosis_table if args.phase == "diagnose" else table)(results, names),
    ]
    if args.phase == "screen" and args.round in TWO_ROOM_SCREENS:  # the rule's conditions in both rooms
        other = TWO_ROOM_SCREENS[args.round]
        also = measure(names, seeds, args.workers, job, other)
        lines += ["", f"## {other}", *table(also, names)]
        if args.round in STEERING_RULE:  # round 24: the straightest at the reference's reward
            chosen = choose_straighter(results, names, also, STEERING_RULE[args.round])
        else:
            chosen = choose(results, names, also, reference)
        lines += ["", f"Choice by the protocol's rule (both rooms): **{chosen}**."]
    elif args.phase == "screen":
        lines += ["", f"Choice by the protocol's rule: **{choose(results, names)}**."]
    if args.phase == "confirm" and args.round in STEERING_CONFIRMATIONS:  # round 33: for steering
        lines += ["", confirmed_straighter(results, args.choice, reference)]
    elif args.phase == "confirm" and args.round >= 3:
        lines += ["", confirmed(results, args.choice, reference)]
    if args.phase == "confirm" and args.round >= PAIRED_FROM_ROUND:
        lines += against_reflex(results, names)
    if args.phase == "confirm" and args.round >= COLLISIONS_FROM_ROUND:
        lines += collision_runs(results, names)
    OUT.mkdir(parents=True, exist_ok=True)
    stem = args.phase if args.round == 1 else f"{args.phase}-{args.round}"
    path = Path(OUT / (f"{stem}.md" if args.env == ENV_ID else f"{stem}-{args.env}.md"))
    path.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
