"""The planned moves' tables a command needs: made with a progress bar, on the executor
its flags ask for, and kept in antisway's cache folder between runs."""
from __future__ import annotations

from ..control.from_file import check_plan_choices, plan_tables_of, plans_on_the_drive
from ..progress import progress_bar
from ._common import cache_dir, executor_from

__all__ = ["planned_tables"]


def planned_tables(cf, args, quiet: bool = False):
    """The file's planned moves' tables where it plans on the drive, else None.

    Parameters
    ----------
    cf : CraneFile
    args : argparse.Namespace
        With the executor flags (:func:`~antisway.cli._common.add_executor_flags`).
    quiet : bool
        No progress bar.

    Returns
    -------
    PlanTables or None
        Read from ``<cache>/plan-tables`` when made before from the same inputs
        (:func:`~antisway.cli._common.cache_dir`).
    """
    if not plans_on_the_drive(cf):
        return None
    check_plan_choices(cf)
    ropes = 1 if cf.crane.rope_min == cf.crane.rope_max else cf.control.plan_points
    with executor_from(args) as ex, progress_bar("planned moves (table ropes)", ropes, quiet) as bar:
        return plan_tables_of(cf, progress=bar, executor=ex, cache=cache_dir() / "plan-tables")
