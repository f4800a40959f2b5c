"""``farm_report REPORT.json``: prints a finished farm run's report (farmbot_rosplan.app.report).

The progress line of every transition, then the Table IV breakdown.
"""
from __future__ import annotations

import argparse
import sys

from farmbot_rosplan.app.report import from_json, progress_line, table


def main(argv=None) -> int:
    """``farm_report REPORT.json``: prints a finished run's progress lines and Table IV breakdown."""
    parser = argparse.ArgumentParser(prog="farm_report", description=main.__doc__)
    parser.add_argument("report")
    args = parser.parse_args(argv)
    try:
        report = from_json(open(args.report).read())
    except (OSError, ValueError, TypeError) as err:
        print(f"farm_report: {args.report}: {err}", file=sys.stderr)
        return 1
    for r in report.transitions:
        print(progress_line(r))
    print()
    print(table(report))
    return 0 if report.completed else 2
