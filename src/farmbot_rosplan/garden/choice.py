"""Which domain ``farm.launch domain:=auto`` (its default) gives a garden (issue 20 item 2).

A garden of at most ``TASK_ABOVE`` positions (the thesis's 15- and 50-position gardens) keeps
the thesis's action-cost domain; a larger one is planned on the task-level domain, whose
problem grows with the plants and not with their square (docs/scale.md, "Which domain
farm.launch picks"). The threshold is measured: the first transition of the thesis's program,
sowing every position, is the hardest of the run for the cost domain, and with lama-first and
the route optimiser it took a median 3.3 s at 50 positions, 3.4 s at 60 and 7.1 s at 70 on a
quiet machine, over farm.launch's 5 s limit; the task level plans 1,000 in under a second.

roslaunch's ``$(eval)`` cannot read a file, so the launch check (``prepare_world --what check``)
picks, says what it picked and why, and writes the chosen domain to ``WORK_DIR/domain.pddl``,
where farm.launch's ``domain_path`` points for ``auto``; every other ``prepare_world`` step
resolves ``auto`` with the same function. An explicit ``domain:=`` always wins.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from farmbot_rosplan import paths
from farmbot_rosplan.fileio import atomic_write_text

from .loader import load_garden

#: farm.launch's ``domain`` default: chosen by the garden's size
AUTO = "auto"
#: more positions than this: the task-level domain
TASK_ABOVE = 50
#: the file in work_dir that farm.launch's ``domain_path`` names for ``domain:=auto``
CHOSEN_DOMAIN_FILE = "domain.pddl"


@dataclass(frozen=True)
class DomainChoice:
    garden: str
    positions: int
    domain: str

    @property
    def reason(self) -> str:
        if self.domain == "task":
            return (f"{self.positions} positions, more than {TASK_ABOVE}: the task-level domain, whose problem "
                    f"grows with the plants, not with their square (the cost domain's sowing took 7 s at 70 "
                    f"positions, over the 5 s limit)")
        return f"{self.positions} positions, at most {TASK_ABOVE}: the thesis's action-cost domain"

    def line(self) -> str:
        """What the launch says at start."""
        return (f"farm.launch: domain:=auto picked domain:={self.domain} for garden {self.garden}: {self.reason} "
                f"(docs/scale.md; domain:=cost, task or classical to choose)")


def choose_domain(garden: str, loaded=None) -> DomainChoice:
    """The domain for ``garden`` (a name or a file; ``loaded``: that Garden, when the caller has it);
    GardenError as load_garden says (too large: the limit)."""
    n = len((loaded or load_garden(garden)).positions)
    return DomainChoice(str(garden), n, "task" if n > TASK_ABOVE else "cost")


def resolved_domain(domain: str, garden: str) -> str:
    """``domain``, or for ``auto`` the one ``choose_domain`` picks for ``garden``."""
    return choose_domain(garden).domain if domain == AUTO else domain


def write_chosen_domain(choice: DomainChoice, work_dir) -> Path:
    """The chosen domain's file copied, whole or not at all, to ``work_dir/CHOSEN_DOMAIN_FILE``."""
    path = Path(work_dir) / CHOSEN_DOMAIN_FILE
    path.parent.mkdir(parents=True, exist_ok=True)
    return atomic_write_text(path, paths.domain_path(choice.domain).read_text())
