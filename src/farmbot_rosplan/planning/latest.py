"""Which problem or plan is the newest: the last latched message or the file beside it.

A node that takes its input from a latched topic (the planner interface its
problem, the parsing interface the planner's output) may be asked to work
before that message arrives: the node that publishes it writes the file first,
and a quick client calls at once. One rule for both: a file modified after the
last message came (after the node started, if none came) is the newer input;
an older file, say from an earlier session, is never used.
"""
from __future__ import annotations

from pathlib import Path
from typing import Optional

from farmbot_rosplan.errors import FarmbotRosplanError, RequestError
from farmbot_rosplan.pddl.plan import Plan
from farmbot_rosplan.planners.parsers import PlanParseError, parse_plan_file, split_plans


def newer_than(path: str, since: float) -> Optional[Path]:
    """``path`` when it names a file modified after ``since`` (a ``time.time()``), else None."""
    file = Path(path) if path else None
    if file is not None and file.is_file() and file.stat().st_mtime > since:
        return file
    return None


class NoProblem(FarmbotRosplanError):
    """use_problem_topic is set but neither a message nor a newer problem file is there."""


def problem_from_topic(text: Optional[str], since: float, problem_path: str) -> Optional[str]:
    """The topic's problem to plan, or None to plan the file at ``problem_path`` as it is.

    ``since``: when the last message came (when the node started, if none came).
    problem_generation_server writes the file before it answers, but its latched
    message may reach the planner after a quick client has already asked for a plan:
    a file newer than the last message is the newer problem (ROSPlan plans the
    stale message then).
    """
    if newer_than(problem_path, since) is not None:
        return None
    if text is None:
        raise NoProblem("no problem received on the problem topic yet: call problem_generation_server first, "
                        "or set use_problem_topic false")
    return text


def plan_from_output(text: str, source: str) -> Plan:
    """The plan in a plan file, or the last (best) plan of a planner's whole output
    (FF, Fast Downward, POPF style); PlanParseError when there is none."""
    try:
        return parse_plan_file(text, source)
    except PlanParseError:
        plans = split_plans(text, source)
        if not plans:
            raise
        return plans[-1]


#: A plan file bigger than this is not a plan (and is not read into memory).
MAX_PLAN_BYTES = 64 * 1024 * 1024


def read_plan_file(path: Path) -> str:
    """The text of a plan file; RequestError (naming the file, never its content) when
    it cannot be read as one."""
    try:
        if not path.is_file():
            raise RequestError(f"no plan file {str(path)!r}", "parse_plan_from_file plan_path")
        if path.stat().st_size > MAX_PLAN_BYTES:
            raise RequestError(f"{str(path)!r} is larger than {MAX_PLAN_BYTES} bytes", "parse_plan_from_file plan_path")
        return path.read_text()
    except (OSError, UnicodeDecodeError) as err:
        raise RequestError(f"cannot read {str(path)!r}: {type(err).__name__}",
                           "parse_plan_from_file plan_path") from None
