"""ROS names this package shares between nodes, benchmarks and tests: ROSPlan's.

Plain strings, no rospy, so the core and the test tiers can import them too.
A node's own topics and services stay private (``~name``) in the node; what is
here is what another process reaches it by (the defaults of ``~..._topic``
parameters, the benchmarks' service proxies, the view's subscriptions).

The names are relative (no leading ``/``): a node resolves them in its own namespace, so
``<group ns="bed_a">`` (farm.launch ``ns:=bed_a``, docs/multi_farmbot.md) gives each FarmBot its
own planning system. In the root namespace, the default, they are ROSPlan's
``/rosplan_knowledge_base/...``. To compare one with the master's (absolute) names, resolve it
first: ``rospy.resolve_name(ACTION_DISPATCH)``.
"""
from __future__ import annotations

#: the nodes' names, the prefixes of their services and topics (launch/includes/*.launch names them so);
#: KNOWLEDGE_BASE_NODE is also the default of every ``~knowledge_base`` parameter
KNOWLEDGE_BASE_NODE = "rosplan_knowledge_base"
PROBLEM_INTERFACE = "rosplan_problem_interface"
PLANNER_INTERFACE = "rosplan_planner_interface"
PARSING_INTERFACE = "rosplan_parsing_interface"
PLAN_DISPATCHER = "rosplan_plan_dispatcher"

#: the topics that cross nodes
PROBLEM_INSTANCE = PROBLEM_INTERFACE + "/problem_instance"
PLANNER_OUTPUT = PLANNER_INTERFACE + "/planner_output"
PLANNER_STATUS = PLANNER_INTERFACE + "/planner_status"
COMPLETE_PLAN = PARSING_INTERFACE + "/complete_plan"
ACTION_DISPATCH = PLAN_DISPATCHER + "/action_dispatch"
ACTION_FEEDBACK = PLAN_DISPATCHER + "/action_feedback"

#: where the mqtt_broker node publishes the port it listens on (its ~port; its ~credentials beside it):
#: absolute, since the broker is shared by every namespace (farm.launch starts it outside ``ns``)
BROKER_PORT_PARAM = "/mqtt_broker/port"
