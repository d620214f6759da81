"""A hook block, rigging below it and a slender rod hanging from the rigging: three links.

The rig::

    ===o===
        \\  rope
         *  hook block (hook_mass)
          \\  rigging (slings, massless)
           o  the rod's top
           |
           |  uniform rod of ``length``, ``mass``
           |

A long load slung under a hook (a pile, a blade, a girder lifted at one end) swings in
three modes: the rope, the slings and the load itself.
"""
from __future__ import annotations

import numpy as np

from .base import STANDARD_GRAVITY
from .chain import Link, PendulumChain

__all__ = ["rigged_rod"]


def rigged_rod(rope, hook_mass, rigging, length, mass=1.0, g: float = STANDARD_GRAVITY):
    """The three-link chain of a hook block, rigging and a uniform rod.

    Parameters
    ----------
    rope : float or array_like
        Rope length to the hook block, m, > 0.
    hook_mass : float or array_like
        Hook block mass, kg, >= 0.
    rigging : float or array_like
        Sling length from the hook to the rod's top, m, > 0 (massless).
    length : float or array_like
        Rod length, m, > 0.
    mass : float or array_like
        Rod mass, kg, > 0.
    g : float
        Gravity, m/s^2.

    Returns
    -------
    PendulumChain
        Links rope, rigging, rod; arrays broadcast into a batch.

    Raises
    ------
    ValueError
        A length or mass out of range (named as the rig's field).
    """
    parts = {}
    for name, value in (("rope", rope), ("hook_mass", hook_mass), ("rigging", rigging),
                        ("length", length), ("mass", mass)):
        arr = np.asarray(value, dtype=float)
        if arr.size == 0 or not np.all(np.isfinite(arr)):
            raise ValueError(f"{name} must be finite and non-empty (got {value!r})")
        low_ok = arr >= 0 if name == "hook_mass" else arr > 0
        if not np.all(low_ok):
            unit = "kg" if "mass" in name else "m"
            raise ValueError(f"{name} must be {'>=' if name == 'hook_mass' else '>'} 0 {unit} "
                             f"(got {float(arr[~low_ok].flat[0])!r})")
        parts[name] = arr
    lp, m = parts["length"], parts["mass"]
    with np.errstate(over="ignore"):  # an overflowing inertia is refused by Link
        inertia = m * lp * lp / 12.0
    return PendulumChain([Link(parts["rope"], parts["hook_mass"]), Link(parts["rigging"], 0.0),
                          Link(lp, m, 0.5 * lp, inertia)], g)
