#!/usr/bin/env python3
"""Prints docs/architecture.md's table "Where each farm.launch argument ends up", read from
launch/farm.launch and its includes and from farmbot_rosplan.launchparams.FEEDS (the node
parameters farm.launch's params.yaml sets; the unit tier checks that the page holds the table as
printed): each settable argument, the node parameters, prepare_world steps, environment variables
and conditions it reaches, through include arguments and the arguments derived from it."""
import re
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "src"))
from farmbot_rosplan.launchparams import FEEDS, PREPARED  # noqa: E402


def _refs(text, names):
    return [n for n in names if f"$(arg {n})" in (text or "") or f"arg('{n}')" in (text or "")]


def _include_targets(path, arg):
    root = ET.parse(REPO / path.replace("$(find farmbot_rosplan)/", "")).getroot()
    out = []
    for node in root.iter("node"):
        for p in node.iter("param"):
            if _refs(p.get("value"), [arg]):
                out.append(f"{node.get('name')}/~{p.get('name')}")
        if _refs(node.get("required"), [arg]) or _refs(node.get("if"), [arg]):
            out.append(f"{node.get('name')} (whether it starts or is required)")
    for inc in root.iter("include"):
        for a in inc.findall("arg"):
            if _refs(a.get("value"), [arg]):
                out += _include_targets(inc.get("file"), a.get("name"))
    return out


def table(launch=REPO / "launch" / "farm.launch") -> str:
    root = ET.parse(launch).getroot()
    args = root.findall("arg")
    settable = [a.get("name") for a in args if a.get("value") is None]
    names = [a.get("name") for a in args]
    direct = {n: [] for n in names}
    for el in root.iter():
        if el.tag == "include":
            for a in el.findall("arg"):
                for n in _refs(a.get("value"), names):
                    direct[n] += _include_targets(el.get("file"), a.get("name"))
            for n in _refs(el.get("if"), names):
                direct[n].append(f"{Path(el.get('file')).stem} (whether it is started)")
        elif el.tag == "param" and el.get("command"):
            what = re.search(r"--what (\w+)", el.get("command")).group(1)
            for n in _refs(el.get("command"), names):
                direct[n].append(f"prepare_world --what {what}")
        elif el.tag == "param" and el.get("value") is not None:
            for n in _refs(el.get("value"), names):
                direct[n].append(el.get("name").replace("/", "/~", 1) if "/" in el.get("name") else el.get("name"))
        elif el.tag == "env":
            for n in _refs(el.get("value"), names):
                direct[n].append(f"env {el.get('name')}")
        elif el.tag == "group":
            for n in _refs(el.get("if"), names):
                direct[n].append("the MQTT broker (whether it is started)")
            for n in _refs(el.get("ns"), names):
                direct[n].append("the namespace of every node but the broker")
    for feed in FEEDS:              # params.yaml, written by the launch check from the arguments
        for n in feed.args:
            if n in direct:
                direct[n].append(f"{feed.node.lstrip('/')}/~{feed.param}")
    for what, sources in PREPARED:  # the files the launch check writes (prepare_world.prepare_farm)
        for n in sources:
            if n in direct:
                direct[n].append(what)
    derived = {a.get("name"): _refs(a.get("value") or a.get("default"), names) for a in args}

    def reach(n, seen=()):
        out = list(direct[n])
        for other, sources in derived.items():
            if n in sources and other not in seen and other != n:
                out += reach(other, seen + (n,))
        return out
    lines = ["| argument | where it ends up |", "|---|---|"]
    for n in settable:
        uses = []
        for u in reach(n):
            if u not in uses and u != "prepare_world --what check":
                uses.append(u)
        lines.append(f"| `{n}` | {', '.join(f'`{u}`' for u in uses)} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.stdout.write(table())
