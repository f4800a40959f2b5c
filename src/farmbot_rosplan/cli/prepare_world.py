"""``prepare_world``: writes the files a farm run starts from and prints the path.

    prepare_world --garden small --domain cost --what problem -o /tmp/farm/initial.pddl
    prepare_world --garden large --what app --dir /tmp/farm

``problem`` is the APP's initial world state (thesis section VII-C2) for the
KB; ``app`` is the APP instantiated on the garden: the thesis's program, or
the user's (``--app FILE``, the full format or a compact ``foreach``
template), checked against the domain and the garden's objects, every error
with its JSON path, before anything is written. ``store`` makes the farm's
store (``--db``) for a new garden, or with ``--resume true`` checks that the
stored state is of this garden, domain and program (``--app-json``, the
program as written by ``--what app``) and device (``--device``, the simulated
FarmBot's id; "" = not recorded), so a foreign or corrupt file is refused before
any node starts. farm.launch calls it from
``<param command=...>`` so the files exist before any node starts, whatever
garden (a name or a file) the user gave. It prints the path. ``check`` checks
farm.launch's arguments (``farmbot_rosplan.launchcheck``): farm.launch's first
``<param command=...>``, so a value no node would accept stops roslaunch at once.
"""
from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

from ..errors import FarmbotRosplanError
from ..fileio import atomic_write_text
from ..garden import load_garden
from ..garden.choice import AUTO, choose_domain, resolved_domain, write_chosen_domain
from ..garden.generator import initial_world_problem
from ..paths import DEFAULT_GARDEN, DOMAIN_FILES, domain_path
from ..pddl.reader import load_domain
from ..pddl.writer import format_problem
from .generate_app import DEFAULT_TEMPLATE, build


def _stem(garden: str) -> str:
    return re.sub(r"[^A-Za-z0-9_-]+", "_", Path(garden).stem)


def _loaded(garden):
    """A garden name or file loaded, or a Garden as it is (one load per process: ``prepare_farm``)."""
    from ..garden.model import Garden
    return garden if isinstance(garden, Garden) else load_garden(garden)


def write_problem(garden, domain: str, directory: Path, path: Path = None) -> Path:
    dom = load_domain(domain_path(domain))
    problem = initial_world_problem(_loaded(garden), dom)
    path = path or directory / f"{_stem(garden)}-{domain}-initial.pddl"
    atomic_write_text(path, format_problem(problem, dom))   # a KB never reads half a world
    return path


def write_app(garden, directory: Path, template: Path = DEFAULT_TEMPLATE, path: Path = None,
              domain: str = "classical") -> Path:
    path = path or directory / f"{_stem(garden)}-app.json"
    atomic_write_text(path, json.dumps(build(garden, template, domain), indent=1) + "\n")
    return path


def prepare_store(db: Path, resume: bool, garden, domain: str, app_json: Path, device: str = "") -> Path:
    from ..app.loader import load_program, vocabulary_from
    from ..store import FarmStore, fresh_store, identity_of
    dom = load_domain(domain_path(domain))
    g = _loaded(garden)
    program = load_program(str(app_json), vocabulary_from(dom, initial_world_problem(g, dom)))
    identity = identity_of(g, dom, program, device)
    if resume:
        FarmStore(db, identity, check=True).close()
    else:
        fresh_store(db, identity).close()
    return db


def prepare_farm(values, garden=None) -> None:
    """farm.launch's files from its (checked, resolved) arguments, the garden loaded once: the
    initial world, app.json and the store, as ``--what problem``, ``app`` and ``store`` write them,
    into ``work_dir`` (launchparams' file names, the ones the nodes' parameters name)."""
    from ..launchparams import APP_FILE, WORLD_FILE, store_path
    from ..params import BOOL
    work, name, domain = Path(values["work_dir"]), values.get("garden") or DEFAULT_GARDEN, values["domain"]
    garden = garden or load_garden(name)        # ``garden``: the check's, when it loaded it
    write_problem(garden, domain, work, work / WORLD_FILE)
    app = values.get("app", "")
    write_app(garden, work, Path(app).resolve() if app else DEFAULT_TEMPLATE, work / APP_FILE, domain)
    db, resume = store_path(values.get("state_db", "")), BOOL(values.get("resume", "false"), "resume")
    if not db:
        if resume:
            raise FarmbotRosplanError("resume:=true needs a store (state_db is empty)")
        return
    # the device the store must name: a real FarmBot's id is known only after the login (not recorded)
    device = values.get("device", "") if BOOL(values.get("sim", "true"), "sim") else ""
    from ..store.lock import check_free
    check_free(Path(db).parent)          # a store elsewhere: never one a live run holds
    prepare_store(Path(db), resume, garden, domain, work / APP_FILE, device)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="prepare_world", description=__doc__.splitlines()[0])
    parser.add_argument("--garden", default=DEFAULT_GARDEN)
    parser.add_argument("--domain", choices=sorted(DOMAIN_FILES) + [AUTO], default="cost",
                        help="auto: by the garden's size (garden/choice.py)")
    parser.add_argument("--what", choices=("check", "problem", "app", "store"), required=True)
    parser.add_argument("--template", type=Path, default=DEFAULT_TEMPLATE)
    parser.add_argument("--app", default="", help="the user's APP (full format or template); "
                                                  "'' = the thesis's (--template)")
    parser.add_argument("--dir", type=Path, default=Path("/tmp/farmbot_rosplan"))
    parser.add_argument("--db", default=None, help="--what store: the store's file ('' = no store)")
    parser.add_argument("--resume", type=str.lower, choices=("true", "false", "1", "0"), default="false",
                        help="--what store: check the stored state instead of starting a new one")
    parser.add_argument("--app-json", type=Path, help="--what store: the program the run uses")
    parser.add_argument("--device", default="", help="--what store: the FarmBot's device id ('' = not recorded)")
    parser.add_argument("-o", "--output", type=Path, help="the file to write (default: a name in --dir)")
    parser.add_argument("assignments", nargs="*", metavar="NAME:=VALUE",
                        help="--what check: farm.launch's arguments, each resolved")
    args = parser.parse_args(argv)
    if args.what == "check":
        return check(args.assignments, args.output)
    try:
        (args.output.parent if args.output else args.dir).mkdir(parents=True, exist_ok=True)
        from ..store.lock import check_free   # one run per work_dir: refused before anything is written
        check_free(Path(args.db).parent if args.what == "store" and args.db else
                   (args.output.parent if args.output else args.dir))
        args.domain = resolved_domain(args.domain, args.garden)      # the launch check said which and why
        if args.what == "store":
            if args.db is None or not args.app_json:
                parser.error("--what store needs --db and --app-json")
            if not args.db:         # state_db:="" runs without a store
                if args.resume in ("true", "1"):
                    raise FarmbotRosplanError("resume:=true needs a store (state_db is empty)")
                return 0
            path = prepare_store(Path(args.db), args.resume in ("true", "1"), args.garden, args.domain,
                                 args.app_json, args.device)
        elif args.what == "problem":
            path = write_problem(args.garden, args.domain, args.dir, args.output)
        else:
            template = Path(args.app).resolve() if args.app else args.template
            path = write_app(args.garden, args.dir, template, args.output, args.domain)
    except (FarmbotRosplanError, OSError) as err:
        print(f"prepare_world: {err}", file=sys.stderr)
        return 1
    print(path)
    return 0


def check(argv, output: Path = None) -> int:
    """``--what check``: farm.launch's arguments (launchcheck); each refusal one line on
    stderr, exit 2; nothing on stdout. With ``output`` (``-o``), once they pass: every node's
    parameters made from them (``launchparams``), the YAML farm.launch loads, and the files the
    nodes start from (``prepare_farm``): farm.launch's one call of prepare_world."""
    from .. import launchcheck
    values = launchcheck.assignments(argv)
    choice = garden = None
    try:
        if values.get("domain") == AUTO:    # checked as the domain it picks (a too large garden refused here)
            garden = load_garden(values.get("garden") or DEFAULT_GARDEN)    # once for the whole check
            choice = choose_domain(values.get("garden") or DEFAULT_GARDEN, garden)
            values = {**values, "domain": choice.domain}
        lines = launchcheck.check_farm_args(values)
        given = launchcheck.parent_assignments()      # plain roslaunch: its NAME:=VALUE arguments
        if given is not None:
            lines = launchcheck.undeclared(list(given), launchcheck.declared_args(launchcheck.FARM_LAUNCH)) + lines
    except FarmbotRosplanError as err:
        lines = [f"farm.launch: {err}"]
    if choice is not None and not lines and values.get("work_dir"):
        try:     # where farm.launch's domain_path points for auto; never under a run using this work_dir
            from ..store.lock import check_free
            check_free(Path(values["work_dir"]))
            write_chosen_domain(choice, values["work_dir"])
        except (FarmbotRosplanError, OSError) as err:
            lines = [f"farm.launch: {err}"]
    if output is not None and not lines:
        try:     # never under a run using this work_dir (it has loaded its own already)
            from .. import launchparams
            from ..store.lock import check_free
            output.parent.mkdir(parents=True, exist_ok=True)
            check_free(output.parent)
            launchparams.write_node_params(launchcheck.assignments(argv), output)
            prepare_farm(values, garden)     # values: with the domain auto picked
        except (FarmbotRosplanError, OSError) as err:
            lines = [f"farm.launch: {err}"]
    try:
        launchcheck.write_info({"report_path": values.get("report_path", ""), "refusals": lines})
    except OSError as err:
        print(f"prepare_world: {err}", file=sys.stderr)
    if choice is not None:               # said first: a refusal below may be of the domain it picked
        print(choice.line(), file=sys.stderr)
    for line in lines:
        print(line, file=sys.stderr)
    return 2 if lines else 0
