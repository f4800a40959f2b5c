"""Run FF / lama-first / VAL directly (subprocess) for the PDDL & garden tests.

A helper module of test/unit (not a test): the planner adapters are tested
elsewhere; these tests check the domains and generated problems themselves.
"""
from __future__ import annotations

import os
import subprocess
from pathlib import Path
from typing import List, Tuple

import pytest

Step = Tuple[str, ...]
TIMEOUT = 300  # generous: the machine is shared


def _tools():
    from farmbot_rosplan.errors import PlannerError
    from farmbot_rosplan.planners import tools

    try:
        return tools
    except PlannerError as exc:  # pragma: no cover
        pytest.skip(str(exc))


def _binary(name: str) -> Path:
    from farmbot_rosplan.errors import PlannerError

    tools = _tools()
    try:
        return getattr(tools, name)()
    except PlannerError as exc:
        pytest.skip(str(exc))


def read_plan(path: Path) -> List[Step]:
    steps = []
    for line in path.read_text().splitlines():
        line = line.split(";", 1)[0].strip()
        if line.startswith("("):
            steps.append(tuple(line.strip("()").lower().split()))
    return steps


def ff(domain: Path, problem: Path, workdir: Path) -> List[Step]:
    """FF 2.3 on a STRIPS problem; the plan's steps."""
    plan = workdir / f"{problem.stem}.ff.plan"
    # -P is needed: without it this FF build segfaults while printing.
    run = subprocess.run([str(_binary("ff_binary")), "-o", str(domain), "-f", str(problem), "-P", str(plan)],
                         cwd=workdir, capture_output=True, text=True, timeout=TIMEOUT)
    assert run.returncode == 0 and plan.exists(), f"FF failed ({run.returncode}): {run.stdout[-2000:]}{run.stderr[-2000:]}"
    return read_plan(plan)


def lama_first(domain: Path, problem: Path, workdir: Path) -> List[Step]:
    """Fast Downward 20.06 lama-first; the plan's steps."""
    out = workdir / f"{problem.stem}.fd"
    out.mkdir(exist_ok=True)
    run = subprocess.run([str(_binary("venv_python")), str(_binary("fast_downward_launcher")), "--alias",
                          "lama-first", "--plan-file", str(out / "plan"), str(domain), str(problem)],
                         cwd=out, capture_output=True, text=True, timeout=TIMEOUT,
                         env={**os.environ, "PYTHONDONTWRITEBYTECODE": "1"})
    assert run.returncode == 0, f"lama-first failed ({run.returncode}): {run.stdout[-2000:]}{run.stderr[-2000:]}"
    return read_plan(out / "plan")


def validate(domain: Path, problem: Path, steps: List[Step], workdir: Path) -> str:
    """VAL's Validate on the plan: asserts it parses both files and the plan is valid."""
    plan = workdir / f"{problem.stem}.val.plan"
    plan.write_text("".join("(" + " ".join(s) + ")\n" for s in steps))
    run = subprocess.run([str(_binary("val_binary")), str(domain), str(problem), str(plan)],
                         cwd=workdir, capture_output=True, text=True, timeout=TIMEOUT)
    assert run.returncode == 0 and "Plan valid" in run.stdout, f"VAL: {run.stdout[-3000:]}{run.stderr[-1000:]}"
    return run.stdout


def final_value(val_output: str) -> float:
    for line in val_output.splitlines():
        if line.startswith("Final value:"):
            return float(line.split(":", 1)[1])
    raise AssertionError(f"no Final value in VAL output: {val_output[-500:]}")
