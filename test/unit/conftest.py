"""Fixtures several unit-test modules share (a module may define its own of the same name)."""
import pytest

from farmbot_rosplan.kb import KnowledgeBase
from farmbot_rosplan.paths import PDDL_DIR


@pytest.fixture(scope="module")
def domain():
    """The classical domain."""
    from farmbot_rosplan.pddl.reader import load_domain
    return load_domain(PDDL_DIR / "domain-classical.pddl")


@pytest.fixture
def kb(domain):
    """A knowledge base loaded with scenario 2 (classical)."""
    from farmbot_rosplan.pddl.reader import load_problem
    kb = KnowledgeBase(domain)
    kb.load_problem(load_problem(PDDL_DIR / "problems" / "scenario2.pddl", domain))
    return kb
