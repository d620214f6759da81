"""The sections of a crane file, typed, each checking its own keys, units, ranges and
defaults.

Every section is a frozen dataclass whose defaults are written once, in its fields, and
whose ``read`` classmethod builds it from its TOML table or raises one
:class:`~antisway.cranefile.sections.checks.ConfigError` naming the key and what is allowed.
A section that needs another's values to check its own (the drive's hoisted lengths within
the crane's rope range, the runways against the reference move) takes them as arguments of
``read``. A field whose default is ``None`` takes its owner's default where it is used (the
sensor model's noise, the regulator's weights), so that no default is written twice.

:func:`antisway.cranefile.reader.parse` refuses unknown sections and keys, reads each
section, makes the checks that join sections, and builds the
:class:`~antisway.cranefile.reader.CraneFile` from them by keyword.
"""
from .checks import ConfigError, given
from .control_section import ControlSection
from .controller_section import ControllerSection
from .correction_section import CorrectionSection
from .crane_section import CraneSection
from .design_section import DesignSection
from .drive_section import DriveSection
from .log_section import LogSection
from .payload_section import HookSection, PayloadSection
from .plan_section import PlanSection
from .sensor_section import SensorSection

__all__ = ["ConfigError", "given", "CraneSection", "PayloadSection", "HookSection",
           "DriveSection", "DesignSection", "ControllerSection", "CorrectionSection",
           "PlanSection", "LogSection", "SensorSection", "ControlSection"]
