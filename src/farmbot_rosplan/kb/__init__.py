"""The knowledge base (ROSPlan semantics) and problem generation from it."""
from farmbot_rosplan.kb.interface import KnowledgeInterface, KnowledgeUnreachable
from farmbot_rosplan.kb.items import (AssignOp, Comparison, Expression, ExprToken, Inequality, ItemKind,
                                      KnowledgeItem, QueryResult, UpdateKind, fact, function, instance, metric)
from farmbot_rosplan.kb.knowledge_base import KnowledgeBase

__all__ = ["AssignOp", "Comparison", "Expression", "ExprToken", "Inequality", "ItemKind", "KnowledgeItem",
           "KnowledgeInterface", "KnowledgeUnreachable", "QueryResult", "UpdateKind", "KnowledgeBase", "fact",
           "function", "instance", "metric"]
