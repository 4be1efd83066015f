"""Conflict resolution methods, selected by name.

* :mod:`~uav_agent.resolution.base`: the shared names (:class:`Strategy`, :class:`Cost`,
  :class:`ResolutionMethod`), the :class:`Advisory`, the :class:`ResolverConfig`, the
  :class:`Resolver` protocol and the ``none`` method (:class:`NoneResolver`);
* :mod:`~uav_agent.resolution.paper`: the paper's method (:func:`resolve`,
  :class:`PaperResolver`);
* :mod:`~uav_agent.resolution.cooperative`: the paper's method on reciprocal cones with
  the UAVs that run it too (:class:`CooperativeResolver`);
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
from uav_agent.resolution.cooperative import UAV_EMITTER, CooperativeResolver, cooperating
from uav_agent.resolution.factory import make_resolver
from uav_agent.resolution.paper import PaperResolver, resolve

__all__ = [
    "COSTS",
    "STRATEGIES",
    "UAV_EMITTER",
    "Advisory",
    "CooperativeResolver",
    "Cost",
    "NoneResolver",
    "PaperResolver",
    "ResolutionMethod",
    "Resolver",
    "ResolverConfig",
    "Strategy",
    "cooperating",
    "make_resolver",
    "resolve",
]
