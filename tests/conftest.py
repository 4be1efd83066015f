"""Shared pytest set-up: the hypothesis profile of every property-based test, and Ctrl-C.

CI must be bounded and repeatable: at most 200 examples a test, no deadline (a loaded
2-core machine must not turn a slow example into a failure), derandomized (the same
examples every run, from a fixed seed), no example database written. Set
HYPOTHESIS_PROFILE=deep for a longer local search (2,000 examples, still seeded).

Tests send SIGINT to the processes they start, as a user's Ctrl-C. A suite started in
the background of a non-interactive shell (`cmd &`, nohup) inherits SIGINT ignored, and
so would every process it starts (Python keeps an ignored SIGINT ignored): the suite
takes SIGINT back to Python's default before each test, so its children get it as a
terminal gives it. (Seen: the Ctrl-C campaign test ran to the end, exit 0, in full runs of
the suite started that way, and passed alone.)
"""

from __future__ import annotations

import os
import signal

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "uavsim",
    max_examples=200,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("deep", settings.get_profile("uavsim"), max_examples=2000)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "uavsim"))


@pytest.fixture(autouse=True)
def _sigint_as_a_terminal_gives_it() -> None:
    """Before each test: SIGINT back to Python's default if the process ignores it
    (inherited from the shell, or left so by a library an earlier test used)."""
    if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)
