"""benchmarks/suites/: the suites' spec lists."""

from __future__ import annotations

# ------------------------------------------------------------------------------------------------
# the suites' spec lists
# ------------------------------------------------------------------------------------------------


def test_baselines_old_groups_keep_their_run_ids_and_new_groups_exist():
    from benchmarks.runner.zoo import search_trial, tune_caq_choice, zoo_hyperparams
    from benchmarks.suites.baselines import baseline_specs
    from benchmarks.suites.paper import ROOM
    from benchmarks.suites.run import SUITES

    specs = baseline_specs(SUITES["baselines"][1])
    ids = {s.run_id for s in specs}
    old = {
        f"{g}-{b}-s{s}"
        for b in ("10k", "100k")
        for g, n in (("caq", 15), ("reflex", 5), ("dqn", 5), ("ppo", 5), ("sac", 5))
        for s in range(n)
    }
    assert old <= ids
    by_group = {}
    for s in specs:
        by_group.setdefault((s.group, s.budget), []).append(s)
    assert set(by_group) == {
        (g, b)
        for g in (
            "caq",
            "reflex",
            "dqn",
            "ppo",
            "sac",
            "caq-tuned",
            "residual-sac",
            "caq-tuned-26",
            "caq-tuned-34",
        )
        for b in ("10k", "100k")
    }
    tuned, _, tuned_source = zoo_hyperparams("caq", ROOM, conf="tuned")
    sac, sac_envs, _ = zoo_hyperparams("sac", ROOM)
    # caq-tuned keeps the settings it ran with (tune_caq's choice, as its report records it: the room's entry
    # until round 26, the discrete entries' until round 32), caq-tuned-26 search #70's (rounds 26-34), and the
    # shipped entry (search #70 with κ = 0 since round 34) is caq-tuned-34
    _, choice = tune_caq_choice()
    entry = {"policy": "ITPMPolicy", "action_mode": "continuous", "reward_mode": "discounted"}
    before = {**entry, **choice}
    search_70 = {**entry, **search_trial(22, 70)}
    assert before["receptive_field"] == 0.306704 and tuned["reflex_as_action"] is True
    assert tuned == {**search_70, "blend_scale": 0.0}
    for budget, steps in (("10k", 10_000), ("100k", 100_000)):
        r = by_group[("residual-sac", budget)]
        assert [s.seed for s in r] == list(range(5))
        for group, settings in (("caq-tuned", before), ("caq-tuned-26", search_70), ("caq-tuned-34", tuned)):
            t = by_group[(group, budget)]
            assert [s.seed for s in t] == list(range(15))
            for s in t:
                assert s.algo == "caq" and dict(s.hyperparams) == settings and s.total_steps == steps
                assert s.hyperparams_source.startswith(tuned_source)
                assert tuned_source == "sb3_cq/zoo/hyperparams/caq_tuned.yml"
                assert s.phases[0].env_id == ROOM and s.eval_episodes == 10
        for s in r:
            assert s.algo == "residual_sac" and dict(s.hyperparams) == sac and s.n_envs == sac_envs
            assert s.total_steps == steps and s.phases[0].env_id == ROOM and s.eval_episodes == 10
        # the Table-1 CAQ group is unchanged
        caq = by_group[("caq", budget)]
        assert all(
            dict(s.hyperparams) == {"action_mode": "continuous", "reward_mode": "discounted"} for s in caq
        )


def test_paper_suite_has_a_safe_reflex_column_and_an_explored_column():
    from benchmarks.suites.paper import paper_specs
    from benchmarks.suites.run import SUITES

    specs = paper_specs(SUITES["paper"][0])
    groups = {}
    for s in specs:
        groups.setdefault(s.group, []).append(s)
    paper_groups = [
        "reflex-room",
        "reflex-furnished",
        "caq-discrete-discounted",
        "caq-continuous-discounted",
        "caq-discrete-average",
        "caq-continuous-average",
        "retrain-furnished",
        "scratch-furnished",
    ]
    assert set(groups) == {*paper_groups, *(g + sfx for g in paper_groups for sfx in ("-safe", "-explored"))}
    for g in paper_groups:
        paper, safe = groups[g], groups[g + "-safe"]
        assert [s.run_id for s in paper] == [f"{g}-s{k}" for k in range(15)]
        assert [s.seed for s in safe] == list(range(15))
        for a, b in zip(paper, safe, strict=True):
            assert all(p.env_kwargs == () for p in a.phases)
            assert all(p.env_kwargs == (("reflex", "safe"),) for p in b.phases)
            # the same experiment otherwise
            assert [p.env_id for p in a.phases] == [p.env_id for p in b.phases]
            assert (a.algo, a.hyperparams, a.total_steps) == (b.algo, b.hyperparams, b.total_steps)

    # the third column: the paper reflex, each learner with its explored settings (from the YAML)
    from benchmarks.suites.paper import VARIANTS, explored_settings, variant_group

    settings = explored_settings()
    for am, rm in VARIANTS:
        extra, source = settings[(am, rm)]
        assert extra and {k for k, _ in extra} <= set(table1_names())
        assert source.startswith("the exploratory phase, trial ") and "paper_explored.yml" in source
        g = variant_group(am, rm)
        for a, b in zip(groups[g], groups[g + "-explored"], strict=True):
            assert (a.seed, a.total_steps, a.eval_episodes) == (b.seed, b.total_steps, b.eval_episodes)
            assert all(p.env_kwargs == () for p in b.phases)
            assert dict(b.hyperparams) == {"action_mode": am, "reward_mode": rm, **dict(extra)}
            assert b.hyperparams_source == source
    best = dict(settings[("continuous", "discounted")][0])
    for g in ("retrain-furnished", "scratch-furnished"):
        for a, b in zip(groups[g], groups[g + "-explored"], strict=True):
            assert [p.env_id for p in a.phases] == [p.env_id for p in b.phases]
            assert dict(b.hyperparams) == {"action_mode": "continuous", "reward_mode": "discounted", **best}
    for g in ("reflex-room", "reflex-furnished"):
        assert [s.algo for s in groups[g + "-explored"]] == ["reflex"] * 15


def table1_names() -> tuple[str, ...]:
    """Table 1's learner parameters, as ContinuousActionQ names them (the only ones the search may set)."""
    from benchmarks.scripts.paper_explore import TABLE_1

    return tuple(TABLE_1)
