"""Conversion between farmbot_rosplan messages and the core values. Nothing else."""
from __future__ import annotations

import math
from typing import Iterable, List, Optional, Sequence

from diagnostic_msgs.msg import KeyValue

from farmbot_rosplan import msg as fm
from farmbot_rosplan import srv as fs
from farmbot_rosplan.dispatch.actions import ActionFeedback, DispatchAction, FeedbackStatus
from farmbot_rosplan.errors import KnowledgeError, RequestError
from farmbot_rosplan.kb.items import Comparison, Expression, ExprToken, Inequality, ItemKind, KnowledgeItem
from farmbot_rosplan.pddl.model import Atom, FunctionTerm, Literal, NumericEffect, Operator, TypedName
from farmbot_rosplan.pddl.model import Comparison as PddlComparison
from farmbot_rosplan.pddl.model import Expression as PddlExpression
from farmbot_rosplan.pddl.plan import Plan, PlanAction
from farmbot_rosplan.planning.interface import PlanningOutcome, PlanningRequest, RouteSummary

_OPS = {fm.ExprBase.ADD: "+", fm.ExprBase.SUB: "-", fm.ExprBase.MUL: "*", fm.ExprBase.DIV: "/",
        fm.ExprBase.UMINUS: "uminus"}
_OPS_BACK = {v: k for k, v in _OPS.items()}
_ASSIGN = {"assign": fm.DomainAssignment.ASSIGN, "increase": fm.DomainAssignment.INCREASE,
           "decrease": fm.DomainAssignment.DECREASE, "scale-up": fm.DomainAssignment.SCALE_UP,
           "scale-down": fm.DomainAssignment.SCALE_DOWN}
_ASSIGN_BACK = {v: k for k, v in _ASSIGN.items()}
_ASSIGN_BACK[fm.DomainAssignment.ASSIGN_CTS] = "assign"
#: a PDDL comparison <-> DomainInequality.comparison_type
_COMPARE = {">": fm.DomainInequality.GREATER, ">=": fm.DomainInequality.GREATEREQ, "<": fm.DomainInequality.LESS,
            "<=": fm.DomainInequality.LESSEQ, "=": fm.DomainInequality.EQUALS}
_COMPARE_BACK = {v: k for k, v in _COMPARE.items()}


def kv(pairs: Iterable) -> List[KeyValue]:
    return [KeyValue(str(k), str(v)) for k, v in pairs]


def pairs(kvs: Sequence[KeyValue]):
    return tuple((p.key, p.value) for p in kvs)


# ---------------------------------------------------------------- expressions

def expr_from_msg(msg: fm.ExprComposite) -> Expression:
    tokens = []
    for t in msg.tokens:
        if t.expr_type == fm.ExprBase.CONSTANT:
            tokens.append(ExprToken("constant", constant=t.constant))
        elif t.expr_type == fm.ExprBase.FUNCTION:
            tokens.append(ExprToken("function", function=t.function.name,
                                    args=tuple(p.value for p in t.function.typed_parameters)))
        elif t.expr_type == fm.ExprBase.OPERATOR:
            if t.op not in _OPS:
                raise KnowledgeError(f"expression operator {t.op} is not one of ADD SUB MUL DIV UMINUS")
            tokens.append(ExprToken("operator", op=_OPS[t.op]))
        else:
            raise KnowledgeError(f"expression token type {t.expr_type} (SPECIAL) is not supported")
    return Expression(tuple(tokens))


def expr_to_msg(expr: Expression) -> fm.ExprComposite:
    out = fm.ExprComposite()
    for t in expr.tokens if expr else ():
        base = fm.ExprBase()
        if t.kind == "constant":
            base.expr_type, base.constant = fm.ExprBase.CONSTANT, t.constant
        elif t.kind == "function":
            base.expr_type = fm.ExprBase.FUNCTION
            base.function = fm.DomainFormula(t.function, [KeyValue("", a) for a in t.args])
        else:
            base.expr_type, base.op = fm.ExprBase.OPERATOR, _OPS_BACK[t.op]
        out.tokens.append(base)
    return out


# A domain's numeric expressions (pddl.model: numbers, FunctionTerms, Expressions) as ROSPlan's prefix
# ExprComposite, the keys of a function's parameters being the operator's parameter names (issue 21:
# the numeric domain's water_plant pours (* (- (target ?p) (moisture ?p)) (ml-per-percent ?p))).

def _operand_tokens(value, types: dict) -> List[fm.ExprBase]:
    if isinstance(value, FunctionTerm):
        return [fm.ExprBase(expr_type=fm.ExprBase.FUNCTION, function=_atom_formula(value.name, value.args, types))]
    if isinstance(value, PddlExpression):
        if value.op == "-" and len(value.args) == 1:
            return [fm.ExprBase(expr_type=fm.ExprBase.OPERATOR, op=fm.ExprBase.UMINUS)] + \
                _operand_tokens(value.args[0], types)
        # (+ a b c) = (+ (+ a b) c): n-1 operators, then the operands
        operators = [fm.ExprBase(expr_type=fm.ExprBase.OPERATOR, op=_OPS_BACK[value.op])
                     for _ in range(len(value.args) - 1)]
        tokens = operators + _operand_tokens(value.args[0], types)
        for a in value.args[1:]:
            tokens += _operand_tokens(a, types)
        return tokens
    return [fm.ExprBase(expr_type=fm.ExprBase.CONSTANT, constant=float(value))]


def domain_expr_to_msg(value, types: dict) -> fm.ExprComposite:
    return fm.ExprComposite(_operand_tokens(value, types))


def domain_expr_from_msg(msg: fm.ExprComposite, where: str):
    """The inverse of domain_expr_to_msg: a number, a FunctionTerm or an Expression; KnowledgeError
    naming ``where`` for tokens that are not one prefix expression."""
    tokens = list(msg.tokens)

    def take():
        if not tokens:
            raise KnowledgeError(f"{where}: the numeric expression ends before its operands")
        t = tokens.pop(0)
        if t.expr_type == fm.ExprBase.CONSTANT:
            return float(t.constant)
        if t.expr_type == fm.ExprBase.FUNCTION:
            return FunctionTerm(t.function.name.lower(), tuple(p.key.lower() for p in t.function.typed_parameters))
        if t.expr_type == fm.ExprBase.OPERATOR and t.op in _OPS:
            if _OPS[t.op] == "uminus":
                return PddlExpression("-", (take(),))
            lhs = take()
            return PddlExpression(_OPS[t.op], (lhs, take()))
        raise KnowledgeError(f"{where}: expression token type {t.expr_type} op {t.op} is not supported")
    value = take()
    if tokens:
        raise KnowledgeError(f"{where}: {len(tokens)} token(s) left over after the numeric expression")
    return value


# ---------------------------------------------------------------- knowledge items

def item_from_msg(msg: fm.KnowledgeItem) -> KnowledgeItem:
    kind = msg.knowledge_type
    if kind == ItemKind.INSTANCE:
        return KnowledgeItem(ItemKind.INSTANCE, name=msg.instance_name, type=msg.instance_type,
                             negated=msg.is_negative)
    if kind in (ItemKind.FACT, ItemKind.FUNCTION):
        return KnowledgeItem(ItemKind(kind), name=msg.attribute_name, values=pairs(msg.values),
                             negated=msg.is_negative, function_value=msg.function_value, assign_op=msg.assign_op)
    if kind == ItemKind.EXPRESSION:
        return KnowledgeItem(ItemKind.EXPRESSION, optimization=msg.optimization, expression=expr_from_msg(msg.expr))
    if kind == ItemKind.INEQUALITY:
        try:
            comparison = Comparison(msg.ineq.comparison_type)
        except ValueError:
            raise KnowledgeError(f"comparison_type {msg.ineq.comparison_type} is not one of "
                                 f"GREATER GREATEREQ LESS LESSEQ EQUALS") from None
        return KnowledgeItem(ItemKind.INEQUALITY, negated=msg.is_negative, inequality=Inequality(
            comparison, expr_from_msg(msg.ineq.LHS), expr_from_msg(msg.ineq.RHS)))
    # let the core value say what is wrong
    return KnowledgeItem(kind)


def item_to_msg(item: KnowledgeItem) -> fm.KnowledgeItem:
    msg = fm.KnowledgeItem()
    msg.knowledge_type = int(item.kind)
    msg.is_negative = item.negated
    if item.kind == ItemKind.INSTANCE:
        msg.instance_name, msg.instance_type = item.name, item.type
    elif item.kind in (ItemKind.FACT, ItemKind.FUNCTION):
        msg.attribute_name = item.name
        msg.values = kv(item.values)
        msg.function_value = item.function_value
        msg.assign_op = item.assign_op
    elif item.kind == ItemKind.EXPRESSION:
        msg.optimization = item.optimization
        msg.expr = expr_to_msg(item.expression)
    elif item.kind == ItemKind.INEQUALITY and item.inequality is not None:
        msg.ineq = fm.DomainInequality(int(item.inequality.comparison), expr_to_msg(item.inequality.lhs),
                                       expr_to_msg(item.inequality.rhs), True)
    return msg


# ---------------------------------------------------------------- domain

def signature_to_msg(sig) -> fm.DomainFormula:
    return fm.DomainFormula(sig.name, kv((p.name, p.type) for p in sig.parameters))


def _atom_formula(atom_name: str, args: Sequence[str], types: dict) -> fm.DomainFormula:
    return fm.DomainFormula(atom_name, [KeyValue(a, types.get(a, "")) for a in args])


def operator_to_msg(op: Operator, constants: dict) -> fm.DomainOperator:
    """``constants``: constant name -> type, so that condition parameters carry a type."""
    types = dict(constants)
    types.update({p.name: p.type for p in op.parameters})
    msg = fm.DomainOperator()
    msg.formula = fm.DomainFormula(op.name, kv((p.name, p.type) for p in op.parameters))
    for lit in op.precondition:
        formula = _atom_formula(lit.atom.predicate, lit.atom.args, types)
        (msg.at_start_neg_condition if lit.negated else msg.at_start_simple_condition).append(formula)
    msg.at_end_add_effects = [_atom_formula(a.predicate, a.args, types) for a in op.add_effects]
    msg.at_end_del_effects = [_atom_formula(a.predicate, a.args, types) for a in op.del_effects]
    for effect in op.numeric_effects:
        assignment = fm.DomainAssignment()
        assignment.assign_type = _ASSIGN[effect.op]
        assignment.LHS = _atom_formula(effect.fluent.name, effect.fluent.args, types)
        assignment.RHS = domain_expr_to_msg(effect.value, types)
        assignment.grounded = False
        msg.at_end_assign_effects.append(assignment)
    # numeric conditions (ROSPlan #84: missing from its operator details) as at-start comparisons
    msg.at_start_comparison = [fm.DomainInequality(_COMPARE[c.op], domain_expr_to_msg(c.lhs, types),
                                                   domain_expr_to_msg(c.rhs, types), False)
                               for c in op.numeric_precondition]
    return msg


def operator_from_msg(msg: fm.DomainOperator) -> Operator:
    """The inverse of operator_to_msg: condition keys are parameter names or constants."""
    def atom(f):
        return Atom(f.name.lower(), tuple(p.key.lower() for p in f.typed_parameters))

    precondition = tuple(Literal(atom(f), False) for f in msg.at_start_simple_condition) + \
        tuple(Literal(atom(f), True) for f in msg.at_start_neg_condition)
    numeric = []
    for a in msg.at_end_assign_effects:
        fluent = FunctionTerm(a.LHS.name.lower(), tuple(p.key.lower() for p in a.LHS.typed_parameters))
        value = domain_expr_from_msg(a.RHS, f"operator {msg.formula.name}: the value of {fluent}")
        numeric.append(NumericEffect(_ASSIGN_BACK.get(a.assign_type, "assign"), fluent, value))
    comparisons = []
    for c in msg.at_start_comparison:
        where = f"operator {msg.formula.name}: a numeric condition"
        if c.comparison_type not in _COMPARE_BACK:
            raise KnowledgeError(f"{where}: comparison_type {c.comparison_type} is not one of 0-4")
        comparisons.append(PddlComparison(_COMPARE_BACK[c.comparison_type], domain_expr_from_msg(c.LHS, where),
                                          domain_expr_from_msg(c.RHS, where)))
    return Operator(
        name=msg.formula.name.lower(),
        parameters=tuple(TypedName(p.key.lower(), p.value.lower()) for p in msg.formula.typed_parameters),
        precondition=precondition,
        add_effects=tuple(atom(f) for f in msg.at_end_add_effects + msg.at_start_add_effects),
        del_effects=tuple(atom(f) for f in msg.at_end_del_effects + msg.at_start_del_effects),
        numeric_effects=tuple(numeric), numeric_precondition=tuple(comparisons))


# ---------------------------------------------------------------- dispatch

def dispatch_to_msg(action: DispatchAction) -> fm.ActionDispatch:
    return fm.ActionDispatch(action_id=action.action_id, plan_id=action.plan_id, name=action.name,
                             parameters=kv(action.parameters), duration=action.duration,
                             dispatch_time=action.dispatch_time)


def dispatch_from_msg(msg: fm.ActionDispatch) -> DispatchAction:
    return DispatchAction(msg.action_id, msg.plan_id, msg.name, pairs(msg.parameters),
                          duration=msg.duration, dispatch_time=msg.dispatch_time)


def feedback_to_msg(fb: ActionFeedback) -> fm.ActionFeedback:
    return fm.ActionFeedback(action_id=fb.action_id, plan_id=fb.plan_id, status=int(fb.status),
                             information=kv(fb.information))


def feedback_from_msg(msg: fm.ActionFeedback):
    """None for a status this package does not know (logged by the caller)."""
    try:
        status = FeedbackStatus(msg.status)
    except ValueError:
        return None
    return ActionFeedback(msg.action_id, msg.plan_id, status, pairs(msg.information))


# ---------------------------------------------------------------- planning
# PlannerStatus's convention, decoded here only: NaN for a value that is none (no cost, no
# plan time, no move cost measured), has_exit_code for an exit status, route_optimized for a route.

def _nan(value: Optional[float]) -> float:
    return math.nan if value is None else float(value)


def _none(value: float) -> Optional[float]:
    return None if math.isnan(value) else float(value)


def status_to_msg(o: PlanningOutcome) -> fm.PlannerStatus:
    """The latched ~planner_status message of one run."""
    route = o.route
    return fm.PlannerStatus(
        planner=o.planner, status=o.status, plan_found=o.plan_found, has_exit_code=o.exit_code is not None,
        exit_code=o.exit_code if o.exit_code is not None else 0, wall_time=o.wall_time,
        plan_cost=_nan(o.cost), message=o.message, best_plan_time=_nan(o.best_plan_time),
        plans_found=o.plans_found, route_optimized=route is not None, route_changed=bool(route and route.changed),
        move_cost_before=_nan(route.cost_before) if route else math.nan,
        move_cost_after=_nan(route.cost_after) if route else math.nan,
        route_time=route.seconds if route else 0.0)


def outcome_from_status(msg: fm.PlannerStatus, actions: Sequence[DispatchAction] = (), time_limit: float = 0.0,
                        route_before: Sequence[str] = ()) -> PlanningOutcome:
    """A PlannerStatus (and the ~plan reply's other fields) as the outcome; the plan is its actions."""
    route = RouteSummary(bool(msg.route_changed), _none(msg.move_cost_before), _none(msg.move_cost_after),
                         float(msg.route_time)) if msg.route_optimized else None
    plan = Plan(tuple(PlanAction(a.name, a.args, a.dispatch_time, a.duration) for a in actions))
    return PlanningOutcome(
        bool(msg.plan_found), msg.status, msg.message, msg.planner, time_limit if time_limit > 0 else None,
        plan, tuple(actions), int(msg.exit_code) if msg.has_exit_code else None, float(msg.wall_time),
        _none(msg.plan_cost), _none(msg.best_plan_time), int(msg.plans_found), route, tuple(route_before))


def outcome_to_response(o: PlanningOutcome) -> "fs.PlanningOutcomeServiceResponse":
    return fs.PlanningOutcomeServiceResponse(
        status=status_to_msg(o), time_limit=o.time_limit or 0.0,
        actions=[dispatch_to_msg(a) for a in o.actions], route_before=list(o.route_before))


def outcome_from_response(resp) -> PlanningOutcome:
    return outcome_from_status(resp.status, tuple(dispatch_from_msg(a) for a in resp.actions), resp.time_limit,
                               resp.route_before)


_ROUTE = {None: fs.PlanningOutcomeServiceRequest.ROUTE_DEFAULT, True: fs.PlanningOutcomeServiceRequest.ROUTE_ON,
          False: fs.PlanningOutcomeServiceRequest.ROUTE_OFF}


def request_to_msg(r: PlanningRequest) -> "fs.PlanningOutcomeServiceRequest":
    return fs.PlanningOutcomeServiceRequest(planner=r.planner, time_limit=r.time_limit or 0.0,
                                            route=_ROUTE[r.route], domain_path=r.domain_path,
                                            problem_path=r.problem_path)


def request_from_msg(req) -> PlanningRequest:
    """RequestError for a time limit that is negative or not a number, or an unknown route value."""
    route = {v: k for k, v in _ROUTE.items()}.get(req.route, "?")
    if route == "?":
        raise RequestError(f"route {req.route} is not ROUTE_DEFAULT (0), ROUTE_ON (1) or ROUTE_OFF (2)",
                           "planning request route")
    return PlanningRequest(req.planner, req.time_limit if req.time_limit != 0 else None, route,
                           req.domain_path, req.problem_path)
