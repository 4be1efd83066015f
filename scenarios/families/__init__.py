"""Encounter families: seeded generators of scenario cases for safety campaigns.

A *family* is a rule that makes scenarios: a frozen dataclass of typed parameters and a
case function ``(params, rng, case_id) -> (scenario, draws)``. ``uavsim generate FAMILY
--seed N --count K`` (``scenarios.generate_cli``) writes cases ``0 .. K-1`` of a family as
scenario files, each valid on its own.

* :class:`Family`: the families by name; :data:`REGISTRY` maps each to its
  :class:`FamilySpec` (params type, case function, one-line summary).
* :func:`params_from`: typed parameters from a mapping of names to numbers or strings
  (the command line's ``--set name=value``); an unknown name or a bad value is a
  ``ValueError`` with one line naming the parameter and what is allowed.
* :func:`generate_case`: case ``index`` of a family for a seed, a :class:`Case`.

Randomness: case ``index`` of seed ``seed`` draws from
``numpy.random.default_rng(numpy.random.SeedSequence(seed, spawn_key=(index,)))``, its own
stream, so a case never depends on the other cases, on their number or on the order they
are made in: ``--count 10`` and ``--first 7 --count 1`` give the same case 7.

The families:

* ``pairwise`` (:mod:`scenarios.families.pairwise`): one UAV and one other aircraft (a
  UAV or a scripted intruder) set up by their closest approach;
* ``converging`` (:mod:`scenarios.families.converging`): a crowd converging on the
  middle of a field, with scripted intruders (the library's ``converging20`` is one case);
* ``super`` (:mod:`scenarios.families.super`): BlueSky's ``SUPER n`` ring, optionally
  jittered;
* ``traffic`` (:mod:`scenarios.families.traffic`): random origin-destination traffic
  in steady state at a given density, with Poisson departures (``uavs[i].depart_s``).

Adding a family: a module ``scenarios/families/<name>.py`` with its params dataclass and
case function, a member of :class:`Family` and an entry of :data:`REGISTRY` (the two
places are marked below); nothing else (the CLI, its help and the tests of every family
read the registry).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import numpy as np

from broadcaster.config import field_docs, from_data, to_data
from scenarios.families.converging import ConvergingParams, converging_case
from scenarios.families.pairwise import PairwiseParams, Partner, pairwise_case
from scenarios.families.params import Span, plain_values
from scenarios.families.super import SuperParams, super_case
from scenarios.families.traffic import TrafficParams, traffic_scenario

__all__ = [
    "REGISTRY",
    "Case",
    "ConvergingParams",
    "Family",
    "FamilySpec",
    "PairwiseParams",
    "Partner",
    "Span",
    "SuperParams",
    "TrafficParams",
    "case_id",
    "family_of",
    "generate_case",
    "params_docs",
    "params_from",
]


class Family(StrEnum):
    """The encounter families, by the name ``uavsim generate`` takes."""

    PAIRWISE = "pairwise"
    SUPER = "super"
    TRAFFIC = "traffic"
    CONVERGING = "converging"
    # A new family is a member here and an entry of REGISTRY below
    # (the traffic family of scenarios/families/traffic.py joins this way).


CaseFunction = Callable[[Any, np.random.Generator, str], tuple[dict[str, Any], dict[str, Any]]]


@dataclass(frozen=True)
class FamilySpec:
    """What the registry knows of a family.

    ``params``: its frozen params dataclass (fields made with ``broadcaster.config.setting``
    or ``scenarios.families.params.span``, an optional ``config_finish``);
    ``case``: ``(params, rng, case_id) -> (scenario as plain data, what it drew)``;
    ``summary``: one line for the help.
    """

    params: type[Any]
    case: CaseFunction
    summary: str


REGISTRY: dict[Family, FamilySpec] = {
    Family.PAIRWISE: FamilySpec(
        PairwiseParams,
        pairwise_case,
        "one UAV and a UAV or scripted intruder, set up by a drawn closest approach",
    ),
    Family.CONVERGING: FamilySpec(
        ConvergingParams,
        converging_case,
        "a seeded crowd of UAVs converging on a field's middle, with scripted intruders",
    ),
    Family.SUPER: FamilySpec(
        SuperParams,
        super_case,
        "BlueSky's SUPER n: n UAVs on a ring aimed at its centre (deterministic unless jittered)",
    ),
    Family.TRAFFIC: FamilySpec(
        TrafficParams,
        traffic_scenario,
        "steady-state random traffic over a square at a density (aircraft per 10,000 km^2)",
    ),
    # A new family's entry goes here: Family.<NAME>: FamilySpec(<Params>, <case>, "<summary>").
}


@dataclass(frozen=True)
class Case:
    """One generated case.

    ``case_id``: ``<family>-s<seed>-<index, 4 digits or more>``, also the scenario's name;
    ``params``: the family's parameters as plain data (derived ones made explicit);
    ``scenario``: the scenario as plain data, the form ``scenarios.schema.scenario_from_dict``
    reads; ``draws``: what the case drew from its stream (family-specific, plain data).
    """

    case_id: str
    family: Family
    seed: int
    index: int
    params: dict[str, Any]
    scenario: dict[str, Any]
    draws: dict[str, Any] = field(default_factory=dict)


def family_of(name: str | Family) -> Family:
    """The family of a name; ``ValueError`` naming the allowed ones otherwise."""
    try:
        return Family(name)
    except ValueError:
        allowed = ", ".join(f.value for f in Family)
        raise ValueError(f"{name!r} is not a family; allowed: {allowed}") from None


def params_from(family: str | Family, mapping: Mapping[str, Any] | None = None) -> Any:
    """The family's typed parameters: its defaults, overridden by ``mapping``.

    Values may be numbers, strings (as ``--set`` gives them) or, for a span, a pair.
    Raises ``ValueError`` (``broadcaster.config.ConfigError``) with one line,
    ``<family>: <parameter>: <what is wrong and what is allowed>``, for an unknown
    parameter, a value of the wrong kind or out of range, or a broken rule between
    parameters.
    """
    fam = family_of(family)
    cls = REGISTRY[fam].params
    data = plain_values(cls, dict(mapping or {}))
    return from_data(cls, data, source=fam.value)


def params_docs(family: str | Family) -> list[str]:
    """One line per parameter: ``name: what is allowed [default] (unit) description``."""
    return field_docs(REGISTRY[family_of(family)].params)


def case_id(family: str | Family, seed: int, index: int) -> str:
    """The id (and scenario name) of case ``index`` of ``family`` for ``seed``."""
    return f"{family_of(family).value}-s{seed}-{index:04d}"


def _count(name: str, value: object) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 0:
        raise ValueError(f"{name}: {value!r} must be an integer >= 0")
    return int(value)


def generate_case(family: str | Family, seed: int, index: int, params: Any = None) -> Case:
    """Case ``index`` of ``family`` for ``seed`` (see the module docstring for the stream).

    ``params``: the family's params dataclass (as :func:`params_from` makes it), a mapping
    of overrides, or None for the defaults; they are read again through the strict reader
    either way, so hand-built params are checked as well. Raises ``ValueError`` for an
    unknown family, a negative seed or index, bad parameters, or a case the parameters
    make impossible (one line, naming what to change).
    """
    fam = family_of(family)
    spec = REGISTRY[fam]
    seed, index = _count("seed", seed), _count("index", index)
    if params is None or isinstance(params, Mapping):
        typed = params_from(fam, params)
    elif isinstance(params, spec.params):
        typed = from_data(spec.params, to_data(params), source=fam.value)
    else:
        raise ValueError(
            f"{fam.value}: params must be {spec.params.__name__}, a mapping or None, "
            f"got {type(params).__name__}"
        )
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(index,)))
    cid = case_id(fam, seed, index)
    scenario, draws = spec.case(typed, rng, cid)
    return Case(cid, fam, seed, index, to_data(typed), scenario, draws)
