"""The registry of rigs that crane files, the CLI and sweeps build by name.

A new rig is one builder (in its own module of ``plants/`` where it is more than a line)
and one :class:`PlantType` line in ``PLANTS``. The entry says everything a caller needs:
the fields its builder takes (a crane file's ``[payload]`` keys, ``hook_mass`` from
``[hook] mass``), their units, ranges and defaults, the command-line flags that set them
and which of them select the rig, and the field a sweep's ``payload`` axis varies.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

from ..constants import LENGTH_RANGE, MAX_MASS
from .base import STANDARD_GRAVITY
from .chain import Link, PendulumChain
from .point_mass import PointMassCrane
from .rigged import rigged_rod
from .slender import SlenderPayloadCrane

__all__ = ["REQUIRED", "Field", "PlantType", "PLANTS", "build_plant", "LINK_KEYS"]

REQUIRED = object()

#: Keys of one ``[[payload.link]]`` table, with their units.
LINK_KEYS = {"length": "m", "mass": "kg", "centre": "m from the link's top joint",
             "inertia": "kg m^2 about its centre of mass", "damping": "N m s/rad at its top joint"}


@dataclass(frozen=True)
class Field:
    """One parameter of a rig.

    Parameters
    ----------
    unit : str
    default : object
        ``REQUIRED`` for a field without a default.
    kind : {"length", "mass", "hook", "samples", "links"}
        A length (> 0 m), a load mass (> 0 kg), a hook mass (>= 0 kg), density samples (at
        least three numbers >= 0, kg/m, evenly spaced top to bottom), or a list of link
        tables (``LINK_KEYS``).
    flag : str, optional
        The command-line flag that sets it.
    from_flag : callable, optional
        Converts the flag's value (as argparse gives it) to the field's value.
    """

    unit: str
    default: object = REQUIRED
    kind: str = "length"
    flag: str | None = None
    from_flag: Callable | None = None

    @property
    def section(self) -> str:
        """The crane-file section that holds it (``hook`` for the hook block's mass)."""
        return "hook" if self.kind == "hook" else "payload"

    def limits(self) -> tuple[float, float, bool]:
        """(low, high, low end open) of a number of this kind: lengths and load masses
        above 0, a hook block's mass from 0."""
        return 0.0, (LENGTH_RANGE[1] if self.kind == "length" else MAX_MASS), self.kind != "hook"


@dataclass(frozen=True)
class PlantType:
    """One rig of the registry.

    Parameters
    ----------
    name : str
        Registry name (``point-mass``, ``slender``, ``hook-and-load``, ``profile``, ...).
    build : callable
        ``build(rope, g=..., **fields) -> PendulumChain``.
    fields : dict
        Field name -> :class:`Field`.
    example : dict
        Fields that build a typical rig.
    doc : str
        One line for help texts.
    selected_by : frozenset of str, or None
        Command-line flags that, given together, pick this rig (the rig with the most of
        them among those that take every flag given wins); None: crane files only.
    sweep_length : str, optional
        The field a sweep's ``payload`` axis varies (None: the axis does not apply).
    """

    name: str
    build: Callable
    fields: dict
    example: dict = field(default_factory=dict)
    doc: str = ""
    selected_by: frozenset | None = frozenset()
    sweep_length: str | None = None

    @property
    def flags(self) -> dict:
        """Command-line flag -> field name, for the fields that have one."""
        return {f.flag: k for k, f in self.fields.items() if f.flag}


def _slender(rope, length, mass=1.0, hook_mass=0.0, g=STANDARD_GRAVITY):
    if hook_mass == 0.0:  # the closed forms hold
        return SlenderPayloadCrane(rope, length, g, payload_mass=mass)
    return PendulumChain.slender(rope, length, mass, hook_mass, g)


def _linked(rope, link, hook_mass=0.0, g=STANDARD_GRAVITY):
    """The rope with the hook block at its end, then the listed links, top to bottom."""
    links = [Link(rope, hook_mass)]
    for k, spec in enumerate(link):
        try:
            links.append(Link(spec["length"], spec.get("mass", 0.0), spec.get("centre"),
                              spec.get("inertia", 0.0), spec.get("damping", 0.0)))
        except ValueError as err:
            raise ValueError(f"link[{k}].{err}") from None
    return PendulumChain(links, g)


def _taper(values):
    """Density samples from a flag: TOP,BOTTOM is a linear taper (three samples, on which
    Simpson's rule is exact); three or more values are the samples themselves."""
    values = [float(v) for v in values]
    if len(values) < 2:
        raise ValueError(f"--taper takes TOP,BOTTOM linear densities in kg/m, or three or more "
                         f"samples top to bottom (got {values!r})")
    if len(values) == 2:
        top, bottom = values
        return [top, 0.5 * (top + bottom), bottom]
    return values


_LENGTH = "--payload"
_MASS = Field("kg", 1.0, "mass", "--payload-mass")
_HOOK = Field("kg", 0.0, "hook", "--hook-mass")

PLANTS = {t.name: t for t in (
    PlantType("point-mass", lambda rope, mass=1.0, g=STANDARD_GRAVITY: PointMassCrane(rope, g, mass),
              {"mass": _MASS}, {}, "a compact load on the rope"),
    PlantType("slender", _slender,
              {"length": Field("m", flag=_LENGTH), "mass": _MASS, "hook_mass": _HOOK},
              {"length": 3.0}, "a uniform rigid rod pinned at the hook",
              frozenset({_LENGTH}), "length"),
    PlantType("hook-and-load",
              lambda rope, rigging, hook_mass, mass=1.0, g=STANDARD_GRAVITY:
              PendulumChain.hook_and_load(rope, hook_mass, rigging, mass, g),
              {"rigging": Field("m", flag="--rigging"),
               "hook_mass": Field("kg", REQUIRED, "hook", "--hook-mass"), "mass": _MASS},
              {"rigging": 2.0, "hook_mass": 0.3}, "hook block and load, two point masses",
              frozenset({"--rigging"}), "rigging"),
    PlantType("profile",
              lambda rope, length, density, hook_mass=0.0, g=STANDARD_GRAVITY:
              PendulumChain.profile(rope, length, density, hook_mass, g=g),
              {"length": Field("m", flag=_LENGTH),
               "density": Field("kg/m samples top to bottom", kind="samples", flag="--taper",
                                from_flag=_taper),
               "hook_mass": _HOOK},
              {"length": 4.0, "density": [2.0, 1.5, 1.0], "hook_mass": 0.2},
              "a rigid payload with any mass distribution along its axis",
              frozenset({_LENGTH, "--taper"}), "length"),
    PlantType("rigged-rod", rigged_rod,
              {"hook_mass": Field("kg", REQUIRED, "hook", "--hook-mass"),
               "rigging": Field("m", flag="--rigging"), "length": Field("m", flag=_LENGTH),
               "mass": _MASS},
              {"hook_mass": 0.5, "rigging": 2.0, "length": 6.0, "mass": 2.0},
              "hook block, rigging and a slender rod below it: three links",
              frozenset({"--rigging", _LENGTH}), "length"),
    PlantType("chain", _linked,
              {"link": Field("tables of " + ", ".join(LINK_KEYS), kind="links"), "hook_mass": _HOOK},
              {"link": [{"length": 1.5, "mass": 0.0}, {"length": 3.0, "mass": 2.0,
                                                      "centre": 1.5, "inertia": 1.5}],
               "hook_mass": 0.4},
              "any chain, link by link below the hook ([[payload.link]] tables)", None),
)}


def build_plant(kind: str, rope, g: float = STANDARD_GRAVITY, **fields):
    """Build a rig of the registry.

    Parameters
    ----------
    kind : str
        A key of ``PLANTS``.
    rope : float or array_like
        Rope length, m.
    g : float
        Gravity, m/s^2.
    **fields
        The rig's fields (``PLANTS[kind].fields``), SI units.

    Returns
    -------
    PendulumChain

    Raises
    ------
    ValueError
        Unknown kind, a missing or unknown field, or a value out of range.
    """
    if kind not in PLANTS:
        raise ValueError(f"payload type must be one of {', '.join(PLANTS)} (got {kind!r})")
    spec = PLANTS[kind]
    for k in fields:
        if k not in spec.fields:
            raise ValueError(f"{k} does not apply to payload type {kind!r} "
                             f"(allowed: {', '.join(spec.fields) or 'none'})")
    for k, f in spec.fields.items():
        if f.default is REQUIRED and k not in fields:
            raise ValueError(f"{k} ({f.unit}) is required for payload type {kind!r}")
    return spec.build(rope, g=g, **fields)
