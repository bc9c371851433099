"""Shared test configuration: hypothesis profiles chosen by the HYPOTHESIS_PROFILE variable.

``ci`` (the default) keeps the suite within a few minutes on 2 cores; ``thorough`` runs
ten times as many examples for a deeper search.
"""

import os

from hypothesis import HealthCheck, settings

settings.register_profile("ci", max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("thorough", max_examples=400, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("dev", max_examples=10, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
