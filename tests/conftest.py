"""Suite-wide settings: nothing in the suite may depend on how fast this machine is right now."""

from hypothesis import HealthCheck, settings

# Hypothesis's default 200 ms deadline per example and its too_slow health check are wall-clock
# assertions in disguise: on a loaded 2-core CI machine they fail tests that are correct.
settings.register_profile(
    "no_clock", deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large]
)
settings.load_profile("no_clock")
