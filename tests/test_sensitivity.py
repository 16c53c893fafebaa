"""benchmarks/scripts/sensitivity.py: the lane in input space, and a tiny k_r sweep end to end."""

import pytest

from benchmarks.scripts import sensitivity


def test_lane_distance_grows_away_from_the_centre():
    rows = sensitivity.lane_in_input_space((0.55, 0.65, 0.95, 1.05))
    sensed = [row[1] for row in rows]
    assert sensed == pytest.approx([0.55, 0.65, 0.95, 1.05], abs=1e-3)  # ideal sensing: geometry
    inner, outer = [row[2] for row in rows[:2]], [row[2] for row in rows[2:]]
    assert inner[0] > inner[1] > 0 and outer[1] > outer[0] > 0


def test_tiny_sweep_writes_a_report(tmp_path, monkeypatch):
    monkeypatch.setattr(sensitivity, "RECEPTIVE_FIELDS", (0.2,))
    argv = ["--seeds", "1", "--steps", "1250", "--workers", "1", "--out", str(tmp_path)]
    assert sensitivity.main(argv) == 0
    text = (tmp_path / "report.md").read_text()
    assert "| 0.2 (Table 1) |" in text and "| reflex only |" in text
    with pytest.raises(SystemExit):
        sensitivity.main(["--steps", "10"])
