"""What ``python -m sb3_cq.zoo`` tells a user at its command line: unknown ids, what -n counts."""

from __future__ import annotations

import pytest

from sb3_cq import zoo


def test_an_unregistered_id_with_a_named_configuration_suggests_the_registered_one():
    zoo.register()  # the wallfollow ids
    with pytest.raises(
        SystemExit,
        match=r"WallFollowing-v2 is not a registered Gymnasium id, did you mean "
        r"WallFollowing-v1",
    ):
        zoo._with_default_config(["--algo", "caq", "--env", "WallFollowing-v2", "-conf", "tuned"])


def test_a_registered_id_without_that_configuration_says_so():
    with pytest.raises(SystemExit, match=r"no shipped configuration 'tuned' for --algo caq --env Acrobot-v1"):
        zoo._with_default_config(["--algo", "caq", "--env", "Acrobot-v1", "-conf", "tuned"])


def test_the_usage_says_what_n_counts(capsys):
    zoo.main(["--help"])
    assert "-n` counts the algorithm's steps" in capsys.readouterr().out
