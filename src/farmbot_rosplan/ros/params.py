"""Reading a node's ``~`` parameters from its table (``farmbot_rosplan.params.Param``):
the one helper every node's config uses, so each value has one parser, the same one
farm.launch's check uses (``farmbot_rosplan.launchcheck``)."""
from __future__ import annotations

from typing import Any, Dict, Sequence

import rospy

from farmbot_rosplan.params import Param, ParamError, read_config, read_params


def read_private(specs: Sequence[Param]) -> Dict[str, Any]:
    """Each parameter of ``specs`` as ``~name`` (its default when unset), parsed; ParamError
    (an InputError and a ValueError) names the first bad one."""
    return read_params(specs, _get)


def _get(name: str, default: Any) -> Any:
    return rospy.get_param("~" + name, default)


def read_private_config(cls, specs: Sequence[Param], **extra: Any) -> Any:
    """``cls`` built from ``specs`` read as ``~name`` (``params.read_config``): a node's frozen config."""
    return read_config(cls, specs, _get, **extra)


def node_config(node: str, cls, specs: Sequence[Param], **extra: Any) -> Any:
    """``read_private_config`` in a node's main: a bad value is one fatal line naming the
    parameter (``NODE: bad parameters: ~name: ...``) and exit status 1, not a traceback."""
    try:
        return read_private_config(cls, specs, **extra)
    except ParamError as err:
        rospy.logfatal("%s: bad parameters: ~%s", node, err)
        raise SystemExit(1) from None


__all__ = ["node_config", "read_private", "read_private_config"]
