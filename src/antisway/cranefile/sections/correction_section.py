"""``[correction]``: measured over model frequency per mode (from ``antisway identify``)."""
from __future__ import annotations

from dataclasses import dataclass

from .checks import ConfigError, number

__all__ = ["CorrectionSection", "FACTOR_RANGE"]

#: A frequency factor, measured over model.
FACTOR_RANGE = (0.5, 2.0)


@dataclass(frozen=True)
class CorrectionSection:
    """``[correction]``.

    Parameters
    ----------
    factors : tuple of float, optional
        Measured over model frequency per mode, lowest first (``factors``, or ``a2`` for the
        lowest and ``a1`` for the higher of two); None: none given.
    """

    factors: tuple | None = None

    KEYS = ("factors", "a1", "a2")

    @classmethod
    def read(cls, table: dict, n_modes: int, family) -> "CorrectionSection":
        """The section from its TOML table, for a rig of ``n_modes`` and a shaper ``family``.

        Raises
        ------
        ConfigError
            A correction for a family designed on a box, the wrong number of factors, both
            forms, or a factor out of :data:`FACTOR_RANGE`.
        """
        if not table:
            return cls()
        if family.needs_box:
            raise ConfigError(f"correction applies to the shaper families designed on the modes, "
                              f"not design.shaper = {family.name!r} (its uncertainty box already "
                              "covers the frequency error)")
        if "factors" in table:
            if "a1" in table or "a2" in table:
                raise ConfigError("give correction.factors or correction.a1/a2, not both")
            raw = table["factors"]
            if not isinstance(raw, list) or len(raw) != n_modes:
                raise ConfigError(f"correction.factors must be a list of {n_modes} numbers, one "
                                  f"per mode of this rig, lowest first (got {raw!r})")
            return cls(tuple(_factor(f"correction.factors[{k}]", v) for k, v in enumerate(raw)))
        if n_modes == 1 and "a1" in table:
            raise ConfigError("correction.a1 applies only to a rig with two modes (this one has "
                              "one mode: use correction.a2)")
        if n_modes > 2:
            raise ConfigError(f"correction.a1 and a2 name the two modes of a two-link rig; this "
                              f"rig has {n_modes} modes: use correction.factors = [...] (lowest "
                              "first)")
        a2 = _factor("correction.a2", table.get("a2", 1.0))
        if n_modes == 1:
            return cls((a2,))
        return cls((a2, _factor("correction.a1", table.get("a1", 1.0))))


def _factor(key, value):
    return number(key, value, *FACTOR_RANGE, lo_open=False)
