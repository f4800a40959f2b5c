"""Reading a node's ``~`` parameters from its table (``farmbot_rosplan.params.Param``):
the one helper every node's config uses, so each value has one parser, the same one
farm.launch's check uses (``farmbot_rosplan.launchcheck``)."""
from __future__ import annotations

from typing import Any, Dict, Sequence

import rospy

from farmbot_rosplan.params import Param, read_params


def read_private(specs: Sequence[Param]) -> Dict[str, Any]:
    """Each parameter of ``specs`` as ``~name`` (its default when unset), parsed; ParamError
    (an InputError and a ValueError) names the first bad one."""
    return read_params(specs, lambda name, default: rospy.get_param("~" + name, default))


__all__ = ["read_private"]
