"""``farm_report REPORT.json``: prints a finished farm run's report (farmbot_rosplan.app.report).

The progress line of every transition, then the Table IV breakdown; the last line says how the
run ended (completed N of N / stopped after N of M: why, and what the stop interrupted / failed: why).
"""
from __future__ import annotations

import argparse
import json
import sys

from farmbot_rosplan.app.report import from_json, progress_line, table


def main(argv=None) -> int:
    """``farm_report REPORT.json``: prints a finished run's progress lines and Table IV breakdown."""
    parser = argparse.ArgumentParser(prog="farm_report", description=main.__doc__)
    parser.add_argument("report")
    args = parser.parse_args(argv)
    try:
        text = open(args.report).read()
        report = from_json(text)
        limit = json.loads(text).get("config", {}).get("transitions")   # None: a report without its config
    except (OSError, ValueError, TypeError, KeyError) as err:
        print(f"farm_report: {args.report}: {err}", file=sys.stderr)
        return 1
    for r in report.transitions:
        print(progress_line(r))
    print()
    print(table(report, limit if isinstance(limit, int) else None))
    return 0 if report.completed else 2
