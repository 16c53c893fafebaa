"""The growth benchmark's situation (issue 21, item 7): inputs outside every receptive field insert a unit
at every step, and max_units stops it. Only counts are checked here; benchmarks/scripts/growth.py measures
steps/s."""

from __future__ import annotations

import pytest

from benchmarks.scripts.growth import make_model, measure, summary, table


def test_every_step_inserts_a_unit_without_max_units():
    rows = measure(None, steps=300, window=100, seed=0)
    assert [row["steps"] for row in rows] == [100, 200, 300]
    assert [row["units"] for row in rows] == [101, 201, 301]  # the first observation's unit, then one a step


def test_max_units_stops_the_growth_with_one_warning():
    with pytest.warns(RuntimeWarning, match="max_units"):
        model = make_model(max_units=150, seed=0).learn(300)
    assert model.policy.itpm.n_units == 150
    rows = measure(150, steps=300, window=100, seed=0)
    assert [row["units"] for row in rows] == [101, 150, 150]


def test_the_table_has_a_row_per_reported_step_count():
    uncapped = measure(None, steps=200, window=100, seed=0)
    capped = measure(120, steps=200, window=100, seed=0)
    text = table(uncapped, capped, [100, 200], 120).splitlines()
    assert text[0].startswith("| steps | units (max_units=None) |") and "max_units=120" in text[0]
    assert [line.split("|")[1].strip() for line in text[2:]] == ["100", "200"]
    assert [line.split("|")[5].strip() for line in text[2:]] == ["101", "120"]


def test_the_summary_compares_the_first_and_last_reports():
    uncapped = measure(None, steps=200, window=100, seed=0)
    capped = measure(120, steps=200, window=100, seed=0)
    text = summary(uncapped, capped, [100, 200], 120)
    assert "Uncapped: 201 units after 200 steps (1.005 per step); from 101 to 201 units (2.0x)" in text
    assert "max_units=120: 120 units and" in text
