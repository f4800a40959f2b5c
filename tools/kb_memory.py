"""Does the KB grow with the updates of a run without end? (README, "Runs without end")

    python tools/kb_memory.py [UPDATES]

The core KB on the small garden's classical world, with its store saver (store.parts.KbSaver,
as the KB node saves after every accepted update), moved from position to position UPDATES
times (default 20000); prints RSS and Python's traced memory every 2000 updates, then the
lines whose allocations grew most between update 2000 and the end."""
import subprocess
import sys
import tempfile
import tracemalloc
from pathlib import Path

from farmbot_rosplan.kb import KnowledgeBase
from farmbot_rosplan.kb.items import ItemKind, KnowledgeItem, UpdateKind
from farmbot_rosplan.pddl.reader import load_domain, load_problem
from farmbot_rosplan.store import fresh_store, identity_of
from farmbot_rosplan.store.parts import KbSaver

REPO = Path(__file__).resolve().parents[1]


def rss_kb() -> int:
    return int(next(line for line in open("/proc/self/status") if line.startswith("VmRSS")).split()[1])


def main() -> None:
    updates = int(sys.argv[1]) if len(sys.argv) > 1 else 20000
    work = Path(tempfile.mkdtemp(prefix="kb_memory."))
    subprocess.run([str(REPO / "scripts" / "prepare_world"), "--what", "problem", "--garden", "small",
                    "--domain", "classical", "-o", str(work / "world.pddl")], check=True, stdout=subprocess.DEVNULL)
    domain = load_domain(REPO / "pddl" / "domain-classical.pddl")
    problem = load_problem(work / "world.pddl", domain)
    kb = KnowledgeBase(domain)
    kb.restore(problem)
    saver = KbSaver(fresh_store(work / "farm.db", identity_of()))
    home = next(a.args[0] for a in problem.init if a.predicate == "farmbot-at")
    positions = sorted(o.name for o in problem.objects if o.type == "position")
    tracemalloc.start()
    early, here = None, home
    for i in range(updates + 1):
        there = positions[i % len(positions)] if i % 2 == 0 else home
        if there == here:
            there = positions[(i + 1) % len(positions)]
        kb.update_array([UpdateKind.REMOVE_KNOWLEDGE, UpdateKind.ADD_KNOWLEDGE],
                        [KnowledgeItem(ItemKind.FACT, name="farmbot-at", values=(("x", here),)),
                         KnowledgeItem(ItemKind.FACT, name="farmbot-at", values=(("x", there),))])
        saver.save(kb)
        here = there
        if i % 2000 == 0:
            print(f"{i:>6} updates: RSS {rss_kb()} KB, traced {tracemalloc.get_traced_memory()[0] // 1024} KB",
                  flush=True)
            if i == 2000:
                early = tracemalloc.take_snapshot()
    if early is not None:
        for stat in tracemalloc.take_snapshot().compare_to(early, "lineno")[:5]:
            print(stat)


if __name__ == "__main__":
    main()
