"""Plan validation with KCL VAL (``Validate -v DOMAIN PROBLEM PLAN``)."""
from __future__ import annotations

import re
import subprocess
import tempfile
from pathlib import Path
from typing import Optional, Union

from farmbot_rosplan.errors import PddlError, PlannerError
from farmbot_rosplan.pddl.plan import TIMED_EPSILON, Plan
from farmbot_rosplan.pddl.reader import declares_processes
from farmbot_rosplan.planners import tools
from farmbot_rosplan.planners.results import Validation

_FINAL_VALUE = re.compile(r"Final value:\s*([-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?)")


def interpret_val_output(output: str, exit_code: int) -> Validation:
    """VAL's verdict from its output: valid only with exit 0 *and* 'Plan valid'.

    (VAL exits 0 on an action it does not know, printing 'Bad plan description!'.)
    """
    valid = exit_code == 0 and re.search(r"^Plan valid\s*$", output, re.MULTILINE) is not None
    match = _FINAL_VALUE.search(output)
    value = float(match.group(1)) if match and valid else None
    if valid:
        return Validation(True, value, "Plan valid")
    return Validation(False, None, _failure_reason(output, exit_code))


def _failure_reason(output: str, exit_code: int) -> str:
    for marker in ("Bad plan description!", "Problem in domain definition!", "Problem in problem definition!",
                   "Bad domain file!", "Bad problem file!"):
        if marker in output:
            return marker.rstrip("!").lower().capitalize()
    verdict = next(
        (line.strip() for line in output.splitlines()
         if line.strip() in ("Plan failed to execute", "Goal not satisfied", "Plan invalid")),
        None,
    )
    advice = ""
    if "Plan Repair Advice:" in output:
        advice = output.split("Plan Repair Advice:", 1)[1].split("Failed plans:", 1)[0]
        advice = " ".join(advice.split())
    if verdict and advice:
        return f"{verdict}: {advice}"
    if verdict:
        return verdict
    tail = " ".join(output.split()[-30:])
    return f"VAL exit {exit_code}: {tail}" if tail else f"VAL exit {exit_code} without output"


#: A problem file larger than this is given to VAL as the plan needs it (``pddl.trim.for_plan``):
#: the cost domains' move distances of a 500-position garden are 13 MB, which VAL reads in 0.7 s
TRIM_ABOVE_BYTES = 1 << 20


def _problem_for(domain: Path, problem: Path, plan: Plan, tmp: str) -> Path:
    """``problem``, or a copy in ``tmp`` without the static values ``plan`` does not read when the
    file is large; a problem this package cannot read goes to VAL as it is (VAL says what is wrong)."""
    from farmbot_rosplan.pddl.reader import load_domain, load_problem
    from farmbot_rosplan.pddl.trim import for_plan
    from farmbot_rosplan.pddl.writer import write_problem

    try:
        if problem.stat().st_size <= TRIM_ABOVE_BYTES:
            return problem
        domain_model = load_domain(domain)
        trimmed = for_plan(domain_model, load_problem(problem, domain_model), plan)
    except (OSError, PddlError):
        return problem
    return problem if trimmed is None else write_problem(trimmed, domain_model, Path(tmp) / "problem.pddl")


def validate(domain: Union[str, Path], problem: Union[str, Path], plan: Union[Plan, str, Path],
             *, timeout: float = 120.0, val: Optional[Path] = None) -> Validation:
    """Validate ``plan`` (a Plan, or a plan file's path) with VAL. A large problem file goes to VAL
    without the static function values the plan does not read (``TRIM_ABOVE_BYTES``).

    Raises ``PlannerError`` when VAL is not installed or does not finish.
    """
    binary = val or tools.val_binary()
    with tempfile.TemporaryDirectory(prefix="farmbot_rosplan-val-") as tmp:
        timed = declares_processes(domain)   # a PDDL+ domain's processes run between the actions
        if isinstance(plan, Plan):
            plan_path = Path(tmp) / "plan"
            plan_path.write_text(plan.timed_text() if timed else plan.to_text())
            problem = _problem_for(Path(domain), Path(problem), plan, tmp)
        else:
            plan_path = Path(plan)
        try:
            run = subprocess.run(
                [str(binary), "-v", *(("-t", f"{TIMED_EPSILON:g}") if timed else ()), str(Path(domain).resolve()), str(Path(problem).resolve()), str(plan_path.resolve())],
                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                timeout=timeout, cwd=tmp, check=False,
            )
        except subprocess.TimeoutExpired:
            raise PlannerError(f"VAL did not finish within {timeout:g} s on {plan_path}") from None
        except OSError as err:
            raise PlannerError(f"VAL at {binary} cannot run: {err}") from None
    return interpret_val_output(run.stdout.decode("utf-8", "replace"), run.returncode)
