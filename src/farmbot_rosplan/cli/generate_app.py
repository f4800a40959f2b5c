"""``generate_app``: writes the full APP JSON for a garden from a compact template.

    generate_app --garden small -o common/apps/small.json
    generate_app --garden my_garden.json --template my_template.json -o app.json

The output is validated against the domain and the garden's initial world
before it is written.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..app.loader import load_program, vocabulary_from
from ..app.template import instantiate, load_template
from ..errors import AppDefinitionError, FarmbotRosplanError
from ..garden import load_garden
from ..garden.generator import initial_world_problem
from ..paths import APPS_DIR, DEFAULT_GARDEN, DOMAIN_FILES, domain_path
from ..pddl.reader import load_domain

DEFAULT_TEMPLATE = APPS_DIR / "templates" / "farmbot.json"


def build(garden_name, template_path: Path = DEFAULT_TEMPLATE, domain: str = "classical") -> dict:
    """``garden_name``: a garden name or file, or a loaded Garden (prepare_world loads it once)."""
    from ..garden.model import Garden
    garden = garden_name if isinstance(garden_name, Garden) else load_garden(garden_name)
    data = instantiate(load_template(template_path), garden, str(template_path))
    dom = load_domain(domain_path(domain))
    world = initial_world_problem(garden, dom)
    try:
        load_program(data, vocabulary_from(dom, world))     # validate before writing
    except AppDefinitionError as err:
        # the paths are those of the instantiated program: the same as the file's when it
        # is in the full format, the expanded lists' when it is a template
        raise AppDefinitionError(err.reason, err.source or str(template_path)) from None
    return data


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="generate_app", description=__doc__.splitlines()[0])
    parser.add_argument("--garden", default=DEFAULT_GARDEN, help="small, large or a garden JSON file")
    parser.add_argument("--template", type=Path, default=DEFAULT_TEMPLATE)
    parser.add_argument("--domain", choices=sorted(DOMAIN_FILES), default="classical",
                        help="domain whose predicates the APP is checked against")
    parser.add_argument("-o", "--output", type=Path, help="output file (default: stdout)")
    args = parser.parse_args(argv)
    try:
        data = build(args.garden, args.template, args.domain)
    except FarmbotRosplanError as err:
        print(f"generate_app: {err}", file=sys.stderr)
        return 1
    text = json.dumps(data, indent=1) + "\n"
    if args.output:
        args.output.write_text(text)
    else:
        sys.stdout.write(text)
    return 0
