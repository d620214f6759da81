"""``antisway export c CONFIG.toml``: the shaper, the plan table and the runtime controller
of a crane file as C for the drive."""
from __future__ import annotations

from ..cranefile.reader import load
from ..control.from_file import runtime_design_of
from ..export.c_runtime import export_control
from ..export.c_shaper import export_c
from ..files import transactional_dir

__all__ = ["cmd_export", "register"]


def cmd_export(args) -> int:
    cf = load(args.config)
    rd = runtime_design_of(cf) if cf.control is not None else None
    with transactional_dir(args.out, args.force) as tmp:
        facts = export_c(cf, tmp)
        if rd is not None:
            facts["files"] += export_control(rd, tmp, cf.name or "a crane")
    print(f"wrote {', '.join(facts['files'])} to {args.out}/ (a shaper of {facts['taps']} taps, "
          f"tabulated at {facts['table_points']} rope lengths; {facts['history']} samples of "
          f"command history)")
    if rd is not None:
        print(f"runtime controller: {rd.design.ropes.size}-point feedback table over "
              f"{rd.rope_range[0]:g}-{rd.rope_range[1]:g} m, runway {rd.runway[0]:g}-{rd.runway[1]:g} m, "
              f"{'sway sensor' if rd.design.sensors.sway is not None else 'encoders only'}; "
              f"while the hoist moves, the trolley's profile keeps to 1/{rd.speed_factor:.3f} of "
              f"v_max and 1/{rd.accel_factor:.3f} of a_max (room for the rope-following shaper)")
    return 0


def register(sub):
    p = sub.add_parser("export", help="generate controller code for a crane file")
    p.add_argument("language", choices=["c"], help="target language (c: dependency-free C99)")
    p.add_argument("config", metavar="CONFIG.toml")
    p.add_argument("--out", metavar="DIR", required=True, help="output directory")
    p.add_argument("--force", action="store_true", help="replace a non-empty output directory")
    p.set_defaults(func=cmd_export)
