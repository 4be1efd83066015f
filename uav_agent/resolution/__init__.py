"""Conflict resolution methods, selected by name.

* :mod:`~uav_agent.resolution.base`: the shared names (:class:`Strategy`, :class:`Cost`,
  :class:`ResolutionMethod`), the :class:`Advisory`, the :class:`ResolverConfig`, the
  :class:`Resolver` protocol and the ``none`` method (:class:`NoneResolver`);
* :mod:`~uav_agent.resolution.paper`: the paper's method (:func:`resolve`,
  :class:`PaperResolver`);
* :mod:`~uav_agent.resolution.cooperative`: the paper's method on reciprocal cones with
  the UAVs that run it too (:class:`CooperativeResolver`);
* :mod:`~uav_agent.resolution.geometry`: the exact velocity-space geometry it solves;
* :mod:`~uav_agent.resolution.mvp`: BlueSky's MVP (:class:`MvpResolver`, resumed past CPA,
  a :class:`Releasing` method);
* :mod:`~uav_agent.resolution.orca`: ORCA (:class:`OrcaResolver`, recomputed every tick, a
  :class:`Steering` method);
* :func:`make_resolver`: a method by name.
"""

from __future__ import annotations

from uav_agent.resolution.base import (
    COSTS,
    STRATEGIES,
    Advisory,
    Cost,
    NoneResolver,
    Releasing,
    ResolutionMethod,
    Resolver,
    ResolverConfig,
    Steering,
    Strategy,
)
from uav_agent.resolution.cooperative import UAV_EMITTER, CooperativeResolver, cooperating
from uav_agent.resolution.factory import make_resolver
from uav_agent.resolution.mvp import MvpMode, MvpResolver
from uav_agent.resolution.orca import OrcaResolver
from uav_agent.resolution.paper import PaperResolver, resolve

__all__ = [
    "COSTS",
    "STRATEGIES",
    "UAV_EMITTER",
    "Advisory",
    "CooperativeResolver",
    "Cost",
    "MvpMode",
    "MvpResolver",
    "NoneResolver",
    "OrcaResolver",
    "PaperResolver",
    "Releasing",
    "ResolutionMethod",
    "Resolver",
    "ResolverConfig",
    "Steering",
    "Strategy",
    "cooperating",
    "make_resolver",
    "resolve",
]
