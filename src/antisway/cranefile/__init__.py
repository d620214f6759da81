"""Crane files: the TOML parsed into a validated :class:`~antisway.cranefile.reader.CraneFile`
of typed sections (``reader``, ``sections``), the shaper a file designs and its
predictions (``design``), the report ``antisway design`` writes (``design_report``) and
the design-space sweeps of its ``[sweep]`` section (``sweep``).

The package carries the parser's face: :func:`load`, :func:`parse`, :class:`CraneFile`
and :class:`ConfigError`.
"""
from .reader import ConfigError, CraneFile, load, parse

__all__ = ["ConfigError", "CraneFile", "load", "parse"]
