"""farm.launch's arguments checked before any node starts, and the verdict on a run.

``prepare_world --what check NAME:=VALUE ...`` is farm.launch's first
``<param command=...>``: roslaunch runs it while it reads the file, so a non-zero
exit stops roslaunch (non-zero) before any process is started. It checks

- every value with the parser of the node parameter it becomes (``FARM_ARGS``: the
  nodes' tables, ``*/node_params.py`` and ``params.STORE``), so a value one node would
  refuse is refused here, naming the argument;
- the planner and the fallback: known names (``FF`` -> "did you mean ff?") that read
  the domain's requirements (each adapter declares ``requirements``);
- ``sim:=false``: that credentials are there (never what they are);
- an argument farm.launch does not declare (``transitons:=3``), with the closest one.

``farm_launch`` checks the undeclared names itself before roslaunch starts. With
plain ``roslaunch``, the check reads its parent's argv (``/proc/<ppid>/cmdline``):
``roslaunch_assignments`` gives the ``NAME:=VALUE`` tokens only when that parent is
roslaunch started on farm.launch alone with options it understands, and None
otherwise (farm.launch included from another file, several launch files, rostest,
the roslaunch API), so a name meant for another file is never refused.

``run_verdict`` decides farm_launch's exit status from the run's report.json.
"""
from __future__ import annotations

import difflib
import os
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

from farmbot_rosplan.app.controller import USER_STOPS
from farmbot_rosplan.app.node_params import APP_CONTROLLER
from farmbot_rosplan.errors import FarmbotRosplanError, InputError, clip
from farmbot_rosplan.garden.choice import AUTO
from farmbot_rosplan.dispatch.node_params import PLAN_DISPATCHER
from farmbot_rosplan.farmbot.node_params import MQTT_CLIENT
from farmbot_rosplan.params import BOOL, STORE, TEXT, Float, Param, ParamError
from farmbot_rosplan.paths import DOMAIN_FILES, PACKAGE_ROOT
from farmbot_rosplan.planning.node_params import PLANNER_INTERFACE
from farmbot_rosplan.sim.node_params import FARMBOT_SIM
from farmbot_rosplan.view.node_params import FARM_VIEW

LAUNCH_DIR = PACKAGE_ROOT / "launch"
FARM_LAUNCH = LAUNCH_DIR / "farm.launch"
#: farm_launch names a file here in which the check writes what farm_launch needs after the
#: run (the report's path) and each refusal; unset = nothing is written
INFO_ENV = "FARMBOT_ROSPLAN_LAUNCH_INFO"


def _spec(specs: Sequence[Param], name: str) -> Callable[[Any, str], Any]:
    return next(s.parse for s in specs if s.name == name)


def _unset_or(parse: Callable[[Any, str], Any]) -> Callable[[Any, str], Any]:
    """``parse``, with "" meaning "the node's default" (the argument passes no parameter)."""
    return lambda value, name: None if value == "" else parse(value, name)


def _domain(value: Any, name: str) -> str:
    if value not in DOMAIN_FILES and value != AUTO:     # auto: by the garden's size (garden/choice.py)
        raise ParamError(name, value, f"a domain ({', '.join(sorted(DOMAIN_FILES))} or {AUTO})")
    return value


#: farm.launch argument -> the parser of the parameter it becomes (the node's own).
FARM_ARGS: Dict[str, Callable[[Any, str], Any]] = {
    "broker": BOOL, "view": BOOL,                # whether a node starts (launch file only)
    "sim": _spec(MQTT_CLIENT, "sim"), "route": _spec(PLANNER_INTERFACE, "route_optimizer"),
    "resume": _spec(STORE, "resume"),
    "shutdown_on_finish": _spec(APP_CONTROLLER, "shutdown_on_finish"),
    "domain": _domain,
    "transitions": _spec(APP_CONTROLLER, "transitions"),
    "planner_time_limit": _unset_or(_spec(APP_CONTROLLER, "planner_time_limit")),   # "" = PLANNER_TIME_LIMIT
    "max_replans": _spec(APP_CONTROLLER, "max_replans"),
    "wait_for_applicable": _spec(APP_CONTROLLER, "wait_for_applicable"),
    "stop_grace": _spec(APP_CONTROLLER, "stop_grace"),
    "time_scale": _spec(APP_CONTROLLER, "time_scale"),     # the simulator's is the same TIME_SCALE
    "start_time": _spec(APP_CONTROLLER, "start_time"),     # the garden's clock (docs/calendar.md)
    "seed": _spec(FARMBOT_SIM, "seed"),
    "mqtt_port": _spec(FARMBOT_SIM, "mqtt_port"),
    "moisture_initial": _unset_or(_spec(FARMBOT_SIM, "moisture_initial")),
    "moisture_loss_per_second": _unset_or(_spec(FARMBOT_SIM, "moisture_loss_per_second")),
    "moisture_per_watering": _unset_or(_spec(FARMBOT_SIM, "moisture_per_watering")),
    "weed_period": _unset_or(_spec(FARMBOT_SIM, "weed_period")),
    "weed_spawn_probability": _unset_or(_spec(FARMBOT_SIM, "weed_spawn_probability")),
    "weed_spawn_radius": _unset_or(_spec(FARMBOT_SIM, "weed_spawn_radius")),
    "action_timeout": _spec(PLAN_DISPATCHER, "action_timeout"),
    "view_port": _spec(FARM_VIEW, "port"),
    "log_max_mb": Float(above=0.0),              # each node's log rotates at this size
    "ns": TEXT, "garden": TEXT, "device": TEXT, "mqtt_host": TEXT, "work_dir": TEXT, "report_path": TEXT,
    "app": TEXT, "state_db": TEXT, "view_host": TEXT, "planner": TEXT, "fallback_planner": TEXT,
}


# -- declared arguments ------------------------------------------------------------------

def declared_args(launch_file: Path) -> Tuple[str, ...]:
    """The arguments a user may set: the top-level ``<arg>`` without a fixed ``value``."""
    try:
        root = ET.parse(str(launch_file)).getroot()
    except (OSError, ET.ParseError) as err:
        raise InputError(f"cannot read the launch file: {err}", str(launch_file)) from None
    return tuple(a.get("name") for a in root.findall("arg") if a.get("name") and a.get("value") is None)


def assignments(argv: Sequence[str]) -> Dict[str, str]:
    """The ``NAME:=VALUE`` tokens of a roslaunch command line (``__name:=`` and the like left out)."""
    out = {}
    for token in argv:
        name, sep, value = token.partition(":=")
        if sep and name and not name.startswith("_"):
            out[name] = value
    return out


def undeclared(given: Sequence[str], declared: Sequence[str], launch: str = "farm.launch") -> List[str]:
    """A refusal line for each name in ``given`` that ``declared`` lacks, with the closest declared one."""
    lines = []
    for name in given:
        if name in declared:
            continue
        close = difflib.get_close_matches(name, declared, n=1, cutoff=0.6)
        hint = f"did you mean {close[0]}:=?" if close else f"it declares {', '.join(sorted(declared))}"
        lines.append(f"{launch}: {clip(name, 60)}:= is not an argument of {launch}; {hint}")
    return lines


#: roslaunch's options that take a value (optparse: ``-p 11311`` or ``--port=11311``)
_VALUE_OPTIONS = {"-p", "--port", "-u", "--server_uri", "--run_id", "--pid", "-c", "--child",
                  "--master-logger-level", "-w", "--numworkers", "-t", "--timeout", "--sigint-timeout",
                  "--sigterm-timeout"}
#: its options without a value that still launch (or evaluate) the file
_FLAG_OPTIONS = {"--local", "--screen", "--log", "-v", "--core", "--wait", "--disable-title",
                 "--skip-log-check", "--no-summary", "--dump-params", "--required", "--ros-args"}


def roslaunch_assignments(cmdline: Sequence[str], launch_file: Path = FARM_LAUNCH,
                          package: str = "farmbot_rosplan") -> Optional[Dict[str, str]]:
    """The ``NAME:=VALUE`` arguments of ``cmdline`` (a process's argv) when it is roslaunch
    started on ``launch_file`` alone; None when it is anything else or not understood."""
    starts = [i for i, token in enumerate(cmdline) if os.path.basename(token) == "roslaunch"]
    if not starts:
        return None
    rest, positional, i = list(cmdline[starts[0] + 1:]), [], 0
    while i < len(rest):
        token = rest[i]
        if ":=" in token:
            pass
        elif token.startswith("-"):
            option = token.split("=", 1)[0]
            if option in _VALUE_OPTIONS:
                i += 0 if "=" in token else 1
            elif option not in _FLAG_OPTIONS:
                return None             # --args, --nodes, --files, ... or one this does not know
        else:
            positional.append(token)
        i += 1
    target = os.path.realpath(launch_file)
    if positional == [package, launch_file.name] or (
            len(positional) == 1 and os.path.realpath(positional[0]) == target):
        return assignments(rest)
    return None


def parent_assignments(launch_file: Path = FARM_LAUNCH, ppid: Optional[int] = None) -> Optional[Dict[str, str]]:
    """``roslaunch_assignments`` of this process's parent (Linux /proc); None when unreadable."""
    try:
        raw = Path(f"/proc/{ppid or os.getppid()}/cmdline").read_bytes()
    except OSError:
        return None
    return roslaunch_assignments([t.decode(errors="replace") for t in raw.split(b"\0") if t], launch_file)


# -- values ----------------------------------------------------------------------------

def _planner_lines(values: Mapping[str, str]) -> List[str]:
    from farmbot_rosplan.planners import PLANNER_NAMES, make_planner
    from farmbot_rosplan.pddl.reader import load_domain
    domain_kind = values.get("domain", "")
    planners = [(arg, values.get(arg, "")) for arg in ("planner", "fallback_planner")]
    lines, known = [], []
    for arg, name in planners:
        if arg == "fallback_planner" and name == "":
            continue                     # "" = no fallback
        if name not in PLANNER_NAMES:
            close = difflib.get_close_matches(name.lower(), PLANNER_NAMES, n=1, cutoff=0.6)
            hint = f"did you mean {arg}:={close[0]}? " if close else ""
            lines.append(f"farm.launch: {arg}:={clip(name, 60)} is not a planner; {hint}"
                         f"the known planners are {', '.join(PLANNER_NAMES)}")
        else:
            known.append((arg, name))
    if not known or domain_kind not in DOMAIN_FILES:
        return lines
    try:
        requirements = load_domain(DOMAIN_FILES[domain_kind]).requirements
    except FarmbotRosplanError as err:
        return lines + [f"farm.launch: domain:={domain_kind}: cannot read it: {clip(err, 300)}"]
    for arg, name in known:
        try:       # a planner that cannot start (ENHSP without Java) is said now, never found out mid-run
            make_planner(name).check_installed()
        except FarmbotRosplanError as err:
            lines.append(f"farm.launch: {arg}:={name} cannot start: {clip(err, 400)}")
            continue
        unread = make_planner(name).unread_requirements(requirements)
        if not unread:
            continue
        others = [d for d in sorted(DOMAIN_FILES) if d != domain_kind and _reads(name, DOMAIN_FILES[d])]
        fits = [p for p in PLANNER_NAMES if not make_planner(p).unread_requirements(requirements)]
        ways = ([f"domain:={others[0]}"] if others else []) + \
               ([f"a planner that reads {' '.join(unread)} ({arg}:={', '.join(fits)})"] if fits else [])
        lines.append(f"farm.launch: {arg}:={name} cannot read the {domain_kind} domain ({name} does not read "
                     f"{' '.join(unread)}); use {', or '.join(ways)}")
    return lines


def _reads(planner: str, domain_file: Path) -> bool:
    """Whether ``planner`` reads every requirement ``domain_file`` declares."""
    from farmbot_rosplan.planners import make_planner
    from farmbot_rosplan.pddl.reader import load_domain
    try:
        return not make_planner(planner).unread_requirements(load_domain(domain_file).requirements)
    except FarmbotRosplanError:
        return False


def credentials_missing(environ: Mapping[str, str]) -> Optional[str]:
    """Why a real FarmBot could not be logged in to: no credentials in ``environ`` (as
    ``farmbot.account.credentials_from_env`` reads them; only their presence is looked at)."""
    if environ.get("FARMBOT_TOKEN") or (environ.get("FARMBOT_EMAIL") and environ.get("FARMBOT_PASSWORD")):
        return None
    path = environ.get("FARMBOT_CREDENTIALS")
    if path:
        return None if os.path.exists(path) else f"FARMBOT_CREDENTIALS names {clip(path, 200)!r}, which does not exist"
    return ("no FarmBot credentials: set FARMBOT_TOKEN, or FARMBOT_EMAIL and FARMBOT_PASSWORD, or "
            "FARMBOT_CREDENTIALS (a JSON file outside the repository), and start with farm_launch")


def check_farm_args(values: Mapping[str, str], environ: Optional[Mapping[str, str]] = None) -> List[str]:
    """One refusal line for each argument of farm.launch (resolved ``values``) no node would accept."""
    environ = os.environ if environ is None else environ
    lines = []
    parsed: Dict[str, Any] = {}
    for name, value in values.items():
        parse = FARM_ARGS.get(name)
        if parse is None:
            continue
        try:
            parsed[name] = parse(value, name)
        except ParamError as err:
            lines.append(f"farm.launch: {name}:={clip(value, 80)} is not {err.expected}")
    lines += _planner_lines(values)
    if parsed.get("sim") is False:
        missing = credentials_missing(environ)
        if missing:
            lines.append(f"farm.launch: sim:=false needs a real FarmBot's credentials: {missing}; "
                         f"or run the simulated one (sim:=true)")
    return lines


def write_info(info: Mapping[str, Any], environ: Optional[Mapping[str, str]] = None) -> None:
    """What farm_launch reads after the run, into the file its INFO_ENV names (if any)."""
    import json
    path = (os.environ if environ is None else environ).get(INFO_ENV)
    if path:
        Path(path).write_text(json.dumps(dict(info)))


# -- the verdict -----------------------------------------------------------------------

#: how the APP controller's report says the user stopped the run (app_controller, AppController)


@dataclass(frozen=True)
class Verdict:
    """farm_launch's exit status and the line that says why (printed last)."""

    code: int
    reason: str


#: roslaunch's line when a node with required="true" ends: ``REQUIRED process [kb-3] has died!``
REQUIRED_DIED = re.compile(r"REQUIRED process \[([^\]]+?)(?:-\d+)?\] has died")


def died_nodes(lines: Iterable[str]) -> Tuple[str, ...]:
    """The required nodes roslaunch saw die, in order, but the APP controller (its end is the run's end)."""
    names = []
    for line in lines:
        for name in REQUIRED_DIED.findall(line):
            if name != "app_controller" and name not in names:
                names.append(name)
    return tuple(names)


def run_verdict(report: Optional[Mapping[str, Any]], report_path: str, roslaunch_code: int = 0,
                died: Sequence[str] = ()) -> Verdict:
    """0 when the run did what it was asked: every transition done, or (``transitions:=0``)
    a stop the user asked for; non-zero otherwise. ``report``: this launch's report.json
    (None = none was written by this launch); ``died``: required nodes that died (died_nodes),
    named in a failure's reason, since their death is what stopped the run."""
    verdict = _run_verdict(report, report_path, roslaunch_code)
    # a run that finished its transitions did what it was asked; any other run that saw a required node
    # die failed, also one without end (transitions:=0), whose shutdown would otherwise read as the user's
    finished = bool(report and report.get("completed") and (report.get("config") or {}).get("transitions"))
    if died and not finished:
        return Verdict(verdict.code or 1, f"{verdict.reason if verdict.code else 'farm_launch: failed'}; "
                                          f"required node(s) died: {', '.join(died)} (their log: ROS_HOME/log/latest/)")
    return verdict


def _run_verdict(report: Optional[Mapping[str, Any]], report_path: str, roslaunch_code: int) -> Verdict:
    if report is None:
        why = f"roslaunch exited {roslaunch_code}" if roslaunch_code else "the run did not start or did not end"
        return Verdict(roslaunch_code or 1, f"farm_launch: failed: no report written by this launch "
                                           f"({report_path}); {why}")
    count = int(report.get("transition_count", len(report.get("transitions") or ())))
    asked = (report.get("config") or {}).get("transitions")
    stop_reason = str(report.get("stop_reason") or "")
    # a run without end (transitions:=0) that the user stopped reads "completed" too (AppController)
    if asked == 0 and stop_reason.startswith(USER_STOPS):
        return Verdict(0, f"farm_launch: stopped as asked after {count} transition(s); report {report_path}")
    if report.get("completed"):
        return Verdict(0, f"farm_launch: completed: {count} transition(s); report {report_path}")
    of = f" of {asked}" if asked else ""
    return Verdict(1, f"farm_launch: failed: the run stopped after {count}{of} transition(s): "
                      f"{clip(stop_reason or 'no reason given', 400)}; report {report_path}")


def read_fresh_report(path: str, since: float) -> Optional[Mapping[str, Any]]:
    """The report at ``path`` when it was written at or after ``since`` (time.time()); else None."""
    import json
    try:
        if os.stat(path).st_mtime < since:
            return None
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


__all__ = ["FARM_ARGS", "FARM_LAUNCH", "INFO_ENV", "Verdict", "assignments", "check_farm_args",
           "credentials_missing", "declared_args", "died_nodes", "parent_assignments", "read_fresh_report",
           "roslaunch_assignments", "run_verdict", "undeclared", "write_info"]
