"""Build a resolution method by name."""

from __future__ import annotations

from uav_agent.resolution.base import NoneResolver, ResolutionMethod, Resolver, ResolverConfig
from uav_agent.resolution.cooperative import CooperativeResolver
from uav_agent.resolution.mvp import MvpResolver
from uav_agent.resolution.orca import OrcaResolver
from uav_agent.resolution.paper import PaperResolver

__all__ = ["make_resolver"]


def make_resolver(method: ResolutionMethod | str, config: ResolverConfig) -> Resolver:
    """The resolver of ``method`` (a :class:`ResolutionMethod` or its name) for ``config``.

    Raises:
        ValueError: ``method`` is not a known method (the message lists them), or a
            parameter of ``config`` is out of the range the method accepts.
    """
    try:
        kind = ResolutionMethod(method)
    except ValueError:
        allowed = ", ".join(m.value for m in ResolutionMethod)
        raise ValueError(f"method must be one of {allowed}, got {method!r}") from None
    if kind is ResolutionMethod.NONE:
        return NoneResolver(config)
    if kind is ResolutionMethod.MVP:
        return MvpResolver(config)
    if kind is ResolutionMethod.ORCA:
        return OrcaResolver(config)
    if kind is ResolutionMethod.COOPERATIVE:
        return CooperativeResolver(config)
    return PaperResolver(config)
