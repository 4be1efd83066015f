"""Conflict resolution methods, selected by name.

* :mod:`~uav_agent.resolution.base`: the shared names (:class:`Strategy`, :class:`Cost`,
  :class:`ResolutionMethod`), the :class:`Advisory`, the :class:`ResolverConfig`, the
  :class:`Resolver` protocol and the ``none`` method (:class:`NoneResolver`);
* :mod:`~uav_agent.resolution.paper`: the paper's method (:func:`resolve`,
  :class:`PaperResolver`);
* :mod:`~uav_agent.resolution.geometry`: the exact velocity-space geometry it solves;
* :func:`make_resolver`: a method by name.
"""

from __future__ import annotations

from uav_agent.resolution.base import (
    COSTS,
    STRATEGIES,
    Advisory,
    Cost,
    NoneResolver,
    ResolutionMethod,
    Resolver,
    ResolverConfig,
    Strategy,
)
from uav_agent.resolution.factory import make_resolver
from uav_agent.resolution.paper import PaperResolver, resolve

__all__ = [
    "COSTS",
    "STRATEGIES",
    "Advisory",
    "Cost",
    "NoneResolver",
    "PaperResolver",
    "ResolutionMethod",
    "Resolver",
    "ResolverConfig",
    "Strategy",
    "make_resolver",
    "resolve",
]
