"""Test settings: hypothesis profiles.

``ci`` (the default) runs a few hundred fuzz examples in all; ``fuzz`` runs
the long campaign: ``HYPOTHESIS_PROFILE=fuzz python -m pytest tests/test_fuzz.py``.
"""

import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci", max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile(
    "fuzz", max_examples=2000, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much]
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
