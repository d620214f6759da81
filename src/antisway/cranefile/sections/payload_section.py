"""``[payload]`` and ``[hook]``: the rig hanging from the rope, checked against its type's
fields (:data:`antisway.plants.PLANTS`)."""
from __future__ import annotations

from dataclasses import dataclass

from ...constants import LENGTH_RANGE, MAX_MASS
from ...plants import PLANTS
from ...plants.rigs import LINK_KEYS, REQUIRED
from .checks import MAX_LENGTH, ConfigError, no_unknown, number

__all__ = ["PayloadSection", "HookSection", "payload_keys", "rig_fields", "MAX_LINKS"]

#: Ranges of the numbers of one ``[[payload.link]]`` table: (low, high, low end open).
_LINK_RANGES = {"length": (LENGTH_RANGE[0], MAX_LENGTH, False), "mass": (0.0, MAX_MASS, False),
                "centre": (0.0, MAX_LENGTH, False),
                "inertia": (0.0, MAX_MASS * MAX_LENGTH ** 2, False), "damping": (0.0, 1e12, False)}
#: Most links a chain may list.
MAX_LINKS = 16


def payload_keys() -> tuple:
    """Every key a ``[payload]`` section may hold.

    Returns
    -------
    tuple of str
        ``type`` and each registered rig's payload fields.
    """
    keys = ["type"]
    for spec in PLANTS.values():
        keys += [k for k, f in spec.fields.items() if f.section == "payload" and k not in keys]
    return tuple(keys)


@dataclass(frozen=True)
class PayloadSection:
    """``[payload]``: the rig's type and its payload fields.

    Parameters
    ----------
    type : str
        A key of :data:`antisway.plants.PLANTS`.
    fields : tuple of (str, object)
        The payload fields the file gives, hashable (tuples for lists and link tables),
        in the units of the rig's fields.
    """

    type: str = "point-mass"
    fields: tuple = ()

    @classmethod
    def read(cls, table: dict) -> "PayloadSection":
        """The section from its TOML table.

        Raises
        ------
        ConfigError
            An unknown type, a field the type does not take, a required one missing, or a
            value out of its range.
        """
        kind = table.get("type", cls.type)
        if kind not in PLANTS:
            raise ConfigError(f"payload.type must be one of {', '.join(repr(k) for k in PLANTS)} "
                              f"(got {kind!r})")
        spec = PLANTS[kind].fields
        out = []
        for key, value in table.items():
            if key == "type":
                continue
            if key not in spec or spec[key].section != "payload":
                raise ConfigError(f"payload.{key} does not apply to payload.type = {kind!r} "
                                  f"(it takes: {', '.join(spec) or 'no fields'})")
            out.append((key, _field_value(f"payload.{key}", spec[key], value)))
        for key, f in spec.items():
            if f.section == "payload" and f.default is REQUIRED and key not in table:
                raise ConfigError(f"payload.{key} is required for payload.type = {kind!r} "
                                  f"({f.unit})")
        return cls(kind, tuple(out))

    @property
    def plant_type(self):
        """The rig's registry entry (:class:`antisway.plants.PlantType`)."""
        return PLANTS[self.type]

    @property
    def sweep_length(self) -> float | None:
        """The length a sweep's payload axis varies (the rig's ``sweep_length``), m; None
        for a rig without one, or where the file leaves it to the rig's default."""
        key = self.plant_type.sweep_length
        return None if key is None else dict(self.fields).get(key)


@dataclass(frozen=True)
class HookSection:
    """``[hook]``: the hook block at the rope's end.

    Parameters
    ----------
    mass : float, optional
        kg (None: the rig's default, for a rig that has a hook).
    """

    mass: float | None = None  # kg

    KEYS = ("mass",)

    @classmethod
    def read(cls, table: dict, payload: PayloadSection) -> "HookSection":
        """The section from its TOML table, checked against the payload's rig.

        Raises
        ------
        ConfigError
            A mass for a rig without a hook, a required one missing, or out of range.
        """
        spec = payload.plant_type.fields
        f = spec.get("hook_mass")
        if "mass" in table and f is None:
            raise ConfigError(f"hook.mass does not apply to payload.type = {payload.type!r} "
                              f"(it takes: {', '.join(spec) or 'no fields'})")
        if f is not None and f.default is REQUIRED and "mass" not in table:
            raise ConfigError(f"hook.mass is required for payload.type = {payload.type!r} "
                              f"({f.unit})")
        if "mass" not in table:
            return cls()
        lo, hi, lo_open = f.limits()
        return cls(number("hook.mass", table["mass"], lo, hi, lo_open=lo_open))


def _field_value(where, f, value):
    """One rig field from the file, checked by its kind; hashable (tuples for lists)."""
    if f.kind == "samples":
        if not (isinstance(value, list) and len(value) >= 3):
            raise ConfigError(f"{where} must be a list of at least 3 numbers in {f.unit}, "
                              f"evenly spaced from the payload's top to its bottom (got {value!r})")
        return tuple(number(f"{where}[{i}]", v, 0, MAX_MASS, lo_open=False)
                     for i, v in enumerate(value))
    if f.kind == "links":
        if not (isinstance(value, list) and value and all(isinstance(x, dict) for x in value)):
            raise ConfigError(f"{where} must be one or more [[{where}]] tables ({f.unit})")
        if len(value) > MAX_LINKS:
            raise ConfigError(f"{where} takes at most {MAX_LINKS} links (got {len(value)})")
        links = []
        for k, link in enumerate(value):
            no_unknown(f"{where}[{k}]", link, tuple(LINK_KEYS))
            if "length" not in link:
                raise ConfigError(f"{where}[{k}].length is required (m)")
            links.append(tuple((key, number(f"{where}[{k}].{key}", link[key], lo, hi, lo_open=op))
                               for key, (lo, hi, op) in _LINK_RANGES.items() if key in link))
        return tuple(links)
    lo, hi, lo_open = f.limits()
    return number(where, value, lo, hi, lo_open=lo_open)


def rig_fields(payload: PayloadSection, hook: HookSection) -> dict:
    """The rig's fields as its builder (:func:`antisway.plants.build_plant`) takes them:
    the payload's (lists, and dicts for link tables) and the hook's mass.

    Parameters
    ----------
    payload : PayloadSection
    hook : HookSection

    Returns
    -------
    dict
    """
    kinds = {k: f.kind for k, f in payload.plant_type.fields.items()}
    out = {k: ([dict(p) for p in v] if kinds[k] == "links" else
               list(v) if isinstance(v, tuple) else v) for k, v in payload.fields}
    if hook.mass is not None:
        out["hook_mass"] = hook.mass
    return out
