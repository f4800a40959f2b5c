"""The parameters of the knowledge-base nodes (rosplan_knowledge_base, rosplan_problem_interface):
each node's table of ``~`` parameters (name, default, parser) and the frozen config it is read
into with ``ros.params.node_config``; the defaults are written here once."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

from farmbot_rosplan.names import KNOWLEDGE_BASE_NODE
from farmbot_rosplan.params import BOOL, TEXT, Param
from farmbot_rosplan.paths import request_root


@dataclass(frozen=True)
class KnowledgeBaseConfig:
    domain_path: str = ""           # "" = not set: the node refuses to start, saying so
    problem_path: str = ""
    state_db: str = ""
    resume: bool = False
    work_dir: str = ""


KNOWLEDGE_BASE: Tuple[Param, ...] = (
    Param("domain_path", KnowledgeBaseConfig.domain_path, TEXT, "the PDDL domain (required)"),
    Param("problem_path", KnowledgeBaseConfig.problem_path, TEXT, "the initial state (\"\" = none)"),
    Param("state_db", KnowledgeBaseConfig.state_db, TEXT, "the farm store (\"\" = none)"),
    Param("resume", KnowledgeBaseConfig.resume, BOOL, "start from the stored state"),
    Param("work_dir", KnowledgeBaseConfig.work_dir, TEXT, "the run's directory, locked for one run (\"\" = no lock)"),
)


@dataclass(frozen=True)
class ProblemInterfaceConfig:
    domain_path: str = ""
    problem_path: str = "/tmp/problem.pddl"
    knowledge_base: str = KNOWLEDGE_BASE_NODE
    problem_name: str = "task"
    data_path: str = ""

    @property
    def write_root(self) -> str:
        """Where a request may have the problem written: data_path, else problem_path's directory."""
        return request_root(self.data_path, self.problem_path)


PROBLEM_INTERFACE: Tuple[Param, ...] = (
    Param("domain_path", ProblemInterfaceConfig.domain_path, TEXT, "the domain (for the writer)"),
    Param("problem_path", ProblemInterfaceConfig.problem_path, TEXT, "where the problem is written"),
    Param("knowledge_base", ProblemInterfaceConfig.knowledge_base, TEXT, "the KB node"),
    Param("problem_name", ProblemInterfaceConfig.problem_name, TEXT, "the problem's name (ROSPlan's)"),
    Param("data_path", ProblemInterfaceConfig.data_path, TEXT,
          "a request's problem_path must lie under it (\"\" = problem_path's directory)"),
)

__all__ = ["KNOWLEDGE_BASE", "KnowledgeBaseConfig", "PROBLEM_INTERFACE", "ProblemInterfaceConfig"]
