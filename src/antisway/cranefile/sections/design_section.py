"""``[design]``: the shaper family and what it is designed for."""
from __future__ import annotations

from dataclasses import dataclass

from ...shapers import FAMILIES
from .checks import ConfigError, no_unknown, number, table as as_table

__all__ = ["DesignSection"]


@dataclass(frozen=True)
class DesignSection:
    """``[design]``.

    Parameters
    ----------
    shaper : str
        A family of :data:`antisway.shapers.FAMILIES`.
    zeta : float
        The design's damping ratio, in [0, 1).
    vtol : float
        The residual tolerance, a fraction of the unshaped swing, in (0, 1).
    rope_uncertainty, payload_uncertainty : float
        Relative half-widths of the uncertainty box (``uncertainty = {rope, payload}``),
        in [0, 0.5).
    prune : float
        Multi-mode pruning threshold, in [0, 0.1].
    """

    shaper: str = "zvd"
    zeta: float = 0.0
    vtol: float = 0.05
    rope_uncertainty: float = 0.1
    payload_uncertainty: float = 0.1
    prune: float = 1e-3

    KEYS = ("shaper", "zeta", "vtol", "uncertainty", "prune")

    @classmethod
    def read(cls, table: dict) -> "DesignSection":
        """The section from its TOML table.

        Raises
        ------
        ConfigError
            An unknown family, or a number out of its range.
        """
        shaper = table.get("shaper", cls.shaper)
        if shaper not in FAMILIES:
            raise ConfigError(f"design.shaper must be one of {', '.join(FAMILIES)} "
                              f"(got {shaper!r})")
        unc = as_table("design.uncertainty", table.get("uncertainty", {}))
        no_unknown("design.uncertainty", unc, ("rope", "payload"))
        return cls(
            shaper,
            number("design.zeta", table.get("zeta", cls.zeta), 0, 1, lo_open=False, hi_open=True),
            number("design.vtol", table.get("vtol", cls.vtol), 0, 1, hi_open=True),
            number("design.uncertainty.rope", unc.get("rope", cls.rope_uncertainty), 0, 0.5,
                   lo_open=False, hi_open=True),
            number("design.uncertainty.payload", unc.get("payload", cls.payload_uncertainty),
                   0, 0.5, lo_open=False, hi_open=True),
            number("design.prune", table.get("prune", cls.prune), 0, 0.1, lo_open=False))

    @property
    def family(self):
        """The shaper family (:class:`antisway.shapers.Family`)."""
        return FAMILIES[self.shaper]
