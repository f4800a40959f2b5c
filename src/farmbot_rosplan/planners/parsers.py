"""Plan parsers for what the planners write, into the one shared Plan model.

Formats read:

- Fast Downward plan files (``sas_plan``, ``plan.1`` ...), FF's ``-P`` plan
  file and LAPKT's ``--plan_file``: one ``(name arg ...)`` per line, ``;``
  comments (``; cost = 2 (general cost)``).
- ROSPlan/POPF style lines ``0.000: (name arg ...)  [1.000]``.
- FF's standard output (``step    0: NAME ARG ...``).
- Fast Downward's standard output (``name arg (1)`` lines before
  ``Plan length: N step(s).``).

Names are lower-cased (PDDL is case-insensitive). A line that is neither an
action nor a comment is an error that names the source and the line.
"""
from __future__ import annotations

import re
from typing import List, Optional, Tuple

from farmbot_rosplan.errors import InputError, PddlError
from farmbot_rosplan.pddl.plan import Plan, PlanAction


class PlanParseError(InputError):
    """Planner output that is not a plan; says which file and line. A plan whose actions do not fit
    the domain is ``dispatch.PlanDomainError``."""


_NUMBER = r"[-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?"
_ACTION_LINE = re.compile(
    r"^\s*(?:(?P<time>" + _NUMBER + r")\s*:\s*)?"
    r"\(\s*(?P<body>[^()]*?)\s*\)"
    r"\s*(?:\[\s*(?P<duration>" + _NUMBER + r")\s*\])?\s*$"
)
_FF_STEP = re.compile(r"^\s*(?:step\s+)?(?P<index>\d+)\s*:\s*(?P<body>\S.*?)\s*$", re.IGNORECASE)
_FD_STDOUT_STEP = re.compile(r"^(?P<body>[^\s()\[\]][^()\[\]]*?) \((?P<cost>" + _NUMBER + r")\)$")
_FD_PLAN_LENGTH = re.compile(r"Plan length: \d+ step\(s\)\.")
_FF_START = "found legal plan as follows"
#: ENHSP's last line of a PDDL+ plan: ``1000.0: @PlanEND`` (the time the plan ends, after its waits)
_PLAN_END = re.compile(r"^\s*(?:" + _NUMBER + r"\s*:\s*)?@planend\s*$", re.IGNORECASE)


def _action(body: str, source: Optional[str], line: int, time: float = 0.0, duration: float = 0.0) -> PlanAction:
    tokens = body.lower().split()
    if not tokens:
        raise PlanParseError("empty action '()'", source, line)
    for token in tokens:
        if not re.fullmatch(r"[a-z_][\w\-.@]*", token):
            raise PlanParseError(f"'{token}' is not a PDDL name in action '({body})'", source, line)
    try:
        return PlanAction(tokens[0], tuple(tokens[1:]), start_time=time, duration=duration)
    except PddlError as err:
        raise PlanParseError(f"{err.reason} in action '({body})'", source, line) from None


def _strip_comment(text: str) -> str:
    return text.split(";", 1)[0].strip()


def parse_plan_file(text: str, source: Optional[str] = None) -> Plan:
    """A plan file of FD, FF (-P), LAPKT, ENHSP or ROSPlan: every line an action or a comment
    (ENHSP's ``@PlanEND`` line is skipped; times are kept as the actions' start times)."""
    actions: List[PlanAction] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = _strip_comment(raw)
        if not line or _PLAN_END.match(line):
            continue
        match = _ACTION_LINE.match(line)
        if not match:
            raise PlanParseError(f"not a plan action: {line!r}", source, number)
        time = float(match.group("time")) if match.group("time") else 0.0
        duration = float(match.group("duration")) if match.group("duration") else 0.0
        actions.append(_action(match.group("body"), source, number, time, duration))
    return Plan(tuple(actions))


def parse_ff_output(text: str, source: Optional[str] = None) -> Plan:
    """FF 2.3's standard output: the numbered steps after 'found legal plan as follows'."""
    lines = text.splitlines()
    for start, raw in enumerate(lines):
        if _FF_START in raw:
            break
    else:
        raise PlanParseError(f"no '{_FF_START}' in FF's output", source)
    actions: List[PlanAction] = []
    for number in range(start + 1, len(lines)):
        line = lines[number].strip()
        if not line:
            if actions:
                break
            continue
        match = _FF_STEP.match(line)
        if not match:
            if line.startswith("time spent"):
                break
            raise PlanParseError(f"not an FF plan step: {line!r}", source, number + 1)
        actions.append(_action(match.group("body"), source, number + 1))
    return Plan(tuple(actions))


def parse_fd_output(text: str, source: Optional[str] = None) -> List[Plan]:
    """Fast Downward's standard output: each block of ``name args (cost)`` before 'Plan length'."""
    plans: List[Plan] = []
    block: List[Tuple[int, str]] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        match = _FD_STDOUT_STEP.match(line)
        if match:
            block.append((number, match.group("body")))
        elif _FD_PLAN_LENGTH.search(line):
            plans.append(Plan(tuple(_action(body, source, n) for n, body in block)))
            block = []
        else:
            block = []
    return plans


def split_plans(text: str, source: Optional[str] = None) -> List[Plan]:
    """Every plan in a planner's standard output, in the order printed.

    FF output and FD output are recognised by their markers; otherwise each
    run of action lines (``(a b)`` or ``t: (a b) [d]``; comments and blank
    lines may sit between them) is one plan, and other lines separate plans.
    """
    if _FF_START in text:
        return [parse_ff_output(text, source)]
    if _FD_PLAN_LENGTH.search(text):
        plans = parse_fd_output(text, source)
        if plans:
            return plans
    plans: List[Plan] = []
    block: List[PlanAction] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        stripped = raw.strip()
        line = _strip_comment(raw)
        match = _ACTION_LINE.match(line) if line else None
        action = None
        if match:
            time = float(match.group("time")) if match.group("time") else 0.0
            duration = float(match.group("duration")) if match.group("duration") else 0.0
            try:
                action = _action(match.group("body"), source, number, time, duration)
            except PlanParseError:
                action = None  # a log line in parentheses, not an action
        if action is not None:
            block.append(action)
        elif stripped and not stripped.startswith(";"):
            if block:
                plans.append(Plan(tuple(block)))
            block = []
    if block:
        plans.append(Plan(tuple(block)))
    return plans


def plan_cost_comment(text: str) -> Optional[float]:
    """The ``; cost = N (...)`` comment Fast Downward and FF write, if any."""
    match = re.search(r";\s*cost\s*=\s*(" + _NUMBER + r")", text)
    return float(match.group(1)) if match else None
