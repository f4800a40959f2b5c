"""farm.launch's arguments made into each node's parameters, in one place (issue 19.3).

farm.launch passes every argument once, to ``prepare_world --what check -o WORK_DIR/params.yaml``
(``launchcheck``): after the check, ``write_node_params`` writes the parameters of every node
as ``FEEDS`` makes them from the arguments, and farm.launch loads that file with
``<rosparam command="load">`` after its includes, so it takes the place of the includes' own
defaults (an include run on its own, or from planning_system.launch, still uses its arguments).

Each value is the argument as the node's own parser reads it (``launchcheck.FARM_ARGS``); an
argument that is "" where it means "the node's default" (``planner_time_limit``, but on a domain of
``params.DOMAIN_TIME_LIMITS``; the garden model's ``moisture_*`` and ``weed_*``) sets no parameter; an event time scale stays the text
``inf``. Keys are relative (the file is loaded inside farm.launch's ``ns``) but the broker's,
``/mqtt_broker``, which is shared by every namespace and written only when this launch starts it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Dict, Mapping, Optional, Tuple

from farmbot_rosplan.fileio import atomic_write_text
from farmbot_rosplan.garden.choice import AUTO, CHOSEN_DOMAIN_FILE
from farmbot_rosplan.params import DOMAIN_TIME_LIMITS
from farmbot_rosplan.paths import DOMAIN_FILES

#: the files the launch check writes into work_dir (prepare_world): the nodes' parameters, the APP's
#: initial world for the KB, the APP instantiated on the garden
PARAMS_FILE, WORLD_FILE, APP_FILE = "params.yaml", "initial-world.pddl", "app.json"
#: the node whose parameters are absolute (outside farm.launch's ns)
BROKER = "/mqtt_broker"
#: the parameter the APP controller waits on before its first plan (the action interface's device sync)
SYNC_PARAM = "farmbot_action_interface/synced"


@dataclass(frozen=True)
class Feed:
    """``node``'s ``~param`` is made from the arguments ``args`` by ``make`` (the parsed arguments
    and the derived values of ``derived``; default: the one argument's value)."""

    node: str
    param: str
    args: Tuple[str, ...]
    make: Optional[Callable[[Mapping[str, Any]], Any]] = None

    def value(self, values: Mapping[str, Any]) -> Any:
        return self.make(values) if self.make else values[self.args[0]]


def _work(v, name: str) -> str:
    return f"{str(v['work_dir']).rstrip('/')}/{name}"


def _domain_path(v) -> str:
    # domain:=auto: the domain the check picked, written into work_dir (garden/choice.py)
    return _work(v, CHOSEN_DOMAIN_FILE) if v["domain"] == AUTO else str(DOMAIN_FILES[v["domain"]])


def _time_limit(v):
    # "" = the nodes' PLANNER_TIME_LIMIT, or the domain's own when it has one (DOMAIN_TIME_LIMITS)
    given = v["planner_time_limit"]
    return given if given is not None else DOMAIN_TIME_LIMITS.get(v["domain"])


def store_path(state_db: str) -> str:
    """farm.launch's ``state_db`` as the nodes' ``~state_db``: ``none`` = no store ("")."""
    return "" if str(state_db).lower() == "none" else state_db


def _store(v) -> str:
    return store_path(v["state_db"])


def _client_port(v) -> int:
    # with this launch's own broker: the port its node publishes, after its per-run credentials,
    # so a client given mqtt_port:= never reads them before they exist
    return 0 if (v["sim"] and v["broker"]) else v["mqtt_port"]


def _f(node: str, param: str, *args: str, make=None) -> Feed:
    return Feed(node, param, args or (() if make else (param,)), make)   # make without args: a constant


KB, PI, PL, PA, DI = ("rosplan_knowledge_base", "rosplan_problem_interface", "rosplan_planner_interface",
                      "rosplan_parsing_interface", "rosplan_plan_dispatcher")
SIM, ACT, APP, VIEW = "farmbot_sim", "farmbot_action_interface", "app_controller", "farm_view"
_DOMAIN = dict(make=_domain_path)
_WORLD = dict(make=lambda v: _work(v, WORLD_FILE))
_PROBLEM = dict(make=lambda v: _work(v, "problem.pddl"))
_DATA = dict(make=lambda v: _work(v, ""))
_STORE = dict(make=_store)
_PORT = dict(make=_client_port)
_LIMIT = dict(make=_time_limit)

#: every node parameter farm.launch sets, and the arguments it is made from
FEEDS: Tuple[Feed, ...] = (
    _f(BROKER, "port", "mqtt_port"), _f(BROKER, "host", "mqtt_host"),
    # the planning system (launch/planning_system.launch's nodes)
    _f(KB, "domain_path", "domain", "work_dir", **_DOMAIN), _f(KB, "problem_path", "work_dir", **_WORLD),
    _f(KB, "state_db", "state_db", **_STORE), _f(KB, "resume"), _f(KB, "work_dir"),   # work_dir: its run lock
    _f(PI, "domain_path", "domain", "work_dir", **_DOMAIN), _f(PI, "problem_path", "work_dir", **_PROBLEM),
    _f(PI, "data_path", "work_dir", **_DATA),
    _f(PL, "domain_path", "domain", "work_dir", **_DOMAIN), _f(PL, "problem_path", "work_dir", **_PROBLEM),
    _f(PL, "data_path", "work_dir", **_DATA), _f(PL, "planner"),
    _f(PL, "planner_time_limit", "planner_time_limit", "domain", **_LIMIT),
    _f(PL, "route_optimizer", "route"), _f(PL, "route_garden", "garden"),
    _f(PA, "plan_path", "work_dir", make=lambda v: _work(v, "plan.pddl")), _f(PA, "data_path", "work_dir", **_DATA),
    _f(DI, "action_timeout"),
    # the simulated FarmBot
    _f(SIM, "garden"), _f(SIM, "device"), _f(SIM, "mqtt_host"), _f(SIM, "mqtt_port", "mqtt_port", "sim", "broker", **_PORT),
    _f(SIM, "time_scale"), _f(SIM, "seed"),
    _f(SIM, "moisture_initial"), _f(SIM, "moisture_loss_per_second"), _f(SIM, "moisture_per_watering"),
    _f(SIM, "weed_period"), _f(SIM, "weed_spawn_probability"), _f(SIM, "weed_spawn_radius"),
    _f(SIM, "state_db", "state_db", **_STORE), _f(SIM, "resume"),
    # the FarmBot action interface
    _f(ACT, "garden"), _f(ACT, "domain_path", "domain", "work_dir", **_DOMAIN), _f(ACT, "device"), _f(ACT, "sim"),
    _f(ACT, "mqtt_host"), _f(ACT, "mqtt_port", "mqtt_port", "sim", "broker", **_PORT),
    _f(ACT, "state_db", "state_db", **_STORE), _f(ACT, "resume"),
    # the APP controller
    _f(APP, "app_path", "work_dir", make=lambda v: _work(v, APP_FILE)),
    _f(APP, "domain_path", "domain", "work_dir", **_DOMAIN), _f(APP, "problem_path", "work_dir", **_WORLD),
    _f(APP, "transitions"), _f(APP, "planner"), _f(APP, "fallback_planner"),
    _f(APP, "planner_time_limit", "planner_time_limit", "domain", **_LIMIT),
    _f(APP, "max_replans"), _f(APP, "wait_for_applicable"), _f(APP, "time_scale"), _f(APP, "start_time"),
    _f(APP, "report_path"), _f(APP, "shutdown_on_finish"), _f(APP, "state_db", "state_db", **_STORE),
    _f(APP, "resume"), _f(APP, "sync_param", make=lambda v: SYNC_PARAM), _f(APP, "stop_grace"),
    _f(APP, "sim"), _f(APP, "device"), _f(APP, "mqtt_host"), _f(APP, "mqtt_port", "mqtt_port", "sim", "broker", **_PORT),
    # the live view
    _f(VIEW, "host", "view_host"), _f(VIEW, "port", "view_port"), _f(VIEW, "garden"), _f(VIEW, "device"),
    _f(VIEW, "sim"), _f(VIEW, "mqtt_host"), _f(VIEW, "mqtt_port", "mqtt_port", "sim", "broker", **_PORT),
    _f(VIEW, "route_before_topic", make=lambda v: f"{PL}/route_before"),
)


#: what the launch check writes into work_dir besides params.yaml (prepare_world.prepare_farm), and the
#: arguments each is made from (for docs/architecture.md's table)
PREPARED: Tuple[Tuple[str, Tuple[str, ...]], ...] = (
    (f"prepare_world: {WORLD_FILE}", ("garden", "domain", "work_dir")),
    (f"prepare_world: {APP_FILE}", ("garden", "domain", "app", "work_dir")),
    ("prepare_world: the farm store", ("state_db", "resume", "garden", "domain", "app", "device", "sim", "work_dir")),
)


def _plain(value: Any, raw: Any) -> Any:
    """A value as the parameter server keeps it: an infinite number (event time) as its text."""
    return raw if isinstance(value, float) and not math.isfinite(value) else value


def node_params(args: Mapping[str, str]) -> Dict[str, Dict[str, Any]]:
    """``{node: {param: value}}`` for farm.launch's resolved ``args`` (NAME -> text, as the check
    gets them, already checked): ``FEEDS``, each argument parsed by the parser of the node
    parameter it becomes; a parameter whose argument means "the node's default" is left out,
    and the broker's when this launch starts no broker."""
    from farmbot_rosplan.launchcheck import FARM_ARGS
    values = {name: FARM_ARGS[name](raw, name) if name in FARM_ARGS else raw for name, raw in args.items()}
    out: Dict[str, Dict[str, Any]] = {}
    for feed in FEEDS:
        if feed.node == BROKER and not (values.get("sim") and values.get("broker")):
            continue
        if any(name not in values for name in feed.args):
            continue                     # an argument this farm.launch does not have
        value = feed.value(values)
        if value is None:
            continue                     # "" = the node's own default
        raw = args.get(feed.args[0]) if feed.args else value
        out.setdefault(feed.node, {})[feed.param] = _plain(value, raw)
    return out


def write_node_params(args: Mapping[str, str], path: Path) -> Path:
    """``node_params(args)`` as the YAML ``<rosparam command="load">`` reads, whole or not at all."""
    import yaml
    atomic_write_text(Path(path), "# written by prepare_world --what check from farm.launch's arguments "
                                  "(farmbot_rosplan.launchparams)\n"
                      + yaml.safe_dump(node_params(args), default_flow_style=False, sort_keys=False))
    return Path(path)


__all__ = ["APP_FILE", "BROKER", "FEEDS", "Feed", "PARAMS_FILE", "PREPARED", "SYNC_PARAM", "WORLD_FILE", "node_params", "store_path",
           "write_node_params"]
