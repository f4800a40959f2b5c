"""The app_controller node's ``~`` parameters: name, default, parser (read with
``ros.params.read_private``; farm.launch's check parses its arguments with the same
parsers, ``launchcheck.FARM_ARGS``). The controller's defaults are ControllerConfig's."""
from __future__ import annotations

from typing import Tuple

from farmbot_rosplan.app.controller import ControllerConfig
from farmbot_rosplan.app.schedule import START_TIME
from farmbot_rosplan.params import BOOL, COUNT, POSITIVE_SECONDS, SECONDS, TEXT, TIME_SCALE, Param

APP_CONTROLLER: Tuple[Param, ...] = (
    Param("app_path", None, TEXT, "APP JSON in the thesis's format (common/apps/*.json)"),
    Param("domain_path", None, TEXT, "the domain the KB was loaded with (to validate the APP)"),
    Param("problem_path", "", TEXT, "the initial world the KB was loaded with"),
    Param("transitions", ControllerConfig.transitions, COUNT, "how many transitions; 0 = until shut down"),
    Param("planner", ControllerConfig.planner, TEXT, "adapter name passed to the planner interface"),
    Param("fallback_planner", ControllerConfig.fallback_planner, TEXT,
          "tried once when the planner finds no plan (\"\" = none)"),
    Param("planner_time_limit", ControllerConfig.time_limit, POSITIVE_SECONDS, "seconds"),
    Param("max_replans", ControllerConfig.max_replans, COUNT, "replans after an action failure"),
    Param("wait_for_applicable", ControllerConfig.wait_for_applicable, SECONDS,
          "seconds to keep retrying when nothing is applicable"),
    Param("time_scale", 1.0, TIME_SCALE, "the simulated device's time scale (inf = event time)"),
    Param("service_timeout", 60.0, POSITIVE_SECONDS, "seconds to wait at start for the planning system"),
    Param("report_path", "", TEXT, "where to write the JSON run report"),
    Param("shutdown_on_finish", True, BOOL, "shut the whole launch down when the run ends"),
    Param("state_db", "", TEXT, "the farm store"),
    Param("resume", False, BOOL, "go on from the stored progress"),
    Param("sync_param", "", TEXT, "before the first plan, wait until this parameter holds /run_id"),
    Param("stop_grace", 8.0, SECONDS, "on SIGINT/SIGTERM, seconds the action in progress has to finish"),
    # the calendar (docs/calendar.md): used only by a program with a Schedule
    # (with farmbot.node_params.MQTT_CLIENT: sim true, the simulated FarmBot's clock is the garden's)
    Param("start_time", "", START_TIME, "the garden's clock at start, ISO 8601 with an offset (\"\" = now)"),
)

__all__ = ["APP_CONTROLLER"]
