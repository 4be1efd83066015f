"""Fixtures of the integration tests: `two_hosts` (two network namespaces, see deployed)."""

from deployed import two_hosts  # noqa: F401 (a fixture, found by name)
