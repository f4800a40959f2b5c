"""CeleryScript request builders and reply parsing (FarmBot OS v15 wire format).

Every builder returns one command node (a plain dict, ready for ``json.dumps``);
``rpc_request`` wraps one or more of them in the envelope the device expects:
``{"kind":"rpc_request","args":{"label":<uuid4>,"priority":600},"body":[...]}``.
See ../shared/reference/farmbot-mqtt.md.
"""
from __future__ import annotations

import json
import uuid
from dataclasses import dataclass
from typing import Any, Dict, Iterable, Optional, Tuple

from farmbot_rosplan.errors import InputError, clip

Command = Dict[str, Any]

#: FarmBot OS ignores it, but the web app and farmbot-js send 600 for normal work
#: and 9000 for emergency lock/unlock.
NORMAL_PRIORITY = 600
EMERGENCY_PRIORITY = 9000

DIGITAL = 0
ANALOG = 1


def new_label() -> str:
    return str(uuid.uuid4())


def rpc_request(*body: Command, label: Optional[str] = None, priority: int = NORMAL_PRIORITY) -> Dict[str, Any]:
    """The request envelope around ``body`` (one or more commands run in order)."""
    if not body:
        raise ValueError("an rpc_request needs at least one command")
    return {
        "kind": "rpc_request",
        "args": {"label": label or new_label(), "priority": int(priority)},
        "body": list(body),
    }


def coordinate(x: float, y: float, z: float) -> Command:
    return {"kind": "coordinate", "args": {"x": float(x), "y": float(y), "z": float(z)}}


def move_absolute(x: float, y: float, z: float, speed: int = 100,
                  offset: Tuple[float, float, float] = (0.0, 0.0, 0.0)) -> Command:
    """Move to (x, y, z) + offset; speed is % of each axis's maximum (1-100)."""
    return {"kind": "move_absolute", "args": {
        "location": coordinate(x, y, z), "offset": coordinate(*offset), "speed": _speed(speed)}}


def _numeric(value: float) -> Command:
    return {"kind": "numeric", "args": {"number": value}}


def move(x: Optional[float] = None, y: Optional[float] = None, z: Optional[float] = None, *,
         dx: float = 0.0, dy: float = 0.0, dz: float = 0.0,
         speed: Optional[int] = None, safe_z: bool = False) -> Command:
    """The v15 ``move`` command: axis overwrites (absolute), additions (relative),
    speed overwrites and ``safe_z``, as farmbot-py's ``Farmbot.move`` sends it."""
    body = []
    for axis, value in (("x", x), ("y", y), ("z", z)):
        if value is not None:
            body.append({"kind": "axis_overwrite", "args": {"axis": axis, "axis_operand": _numeric(value)}})
    for axis, value in (("x", dx), ("y", dy), ("z", dz)):
        if value:
            body.append({"kind": "axis_addition", "args": {"axis": axis, "axis_operand": _numeric(value)}})
    if speed is not None:
        for axis in "xyz":
            body.append({"kind": "speed_overwrite", "args": {"axis": axis, "speed_setting": _numeric(_speed(speed))}})
    if safe_z:
        body.append({"kind": "safe_z", "args": {}})
    return {"kind": "move", "args": {}, "body": body}


def find_home(axis: str = "all", speed: int = 100) -> Command:
    if axis not in ("x", "y", "z", "all"):
        raise InputError(f"find_home: axis must be x, y, z or all, not {axis!r}")
    return {"kind": "find_home", "args": {"axis": axis, "speed": _speed(speed)}}


def home(axis: str = "all", speed: int = 100) -> Command:
    return {"kind": "home", "args": {"axis": axis, "speed": _speed(speed)}}


def write_pin(pin: int, value: float, mode: int = DIGITAL) -> Command:
    return {"kind": "write_pin", "args": {"pin_number": int(pin), "pin_value": value, "pin_mode": int(mode)}}


def read_pin(pin: int, mode: int = DIGITAL, label: str = "---") -> Command:
    return {"kind": "read_pin", "args": {"pin_number": int(pin), "label": label, "pin_mode": int(mode)}}


def toggle_pin(pin: int) -> Command:
    return {"kind": "toggle_pin", "args": {"pin_number": int(pin)}}


def wait(milliseconds: float) -> Command:
    return {"kind": "wait", "args": {"milliseconds": int(milliseconds)}}


def lua(code: str) -> Command:
    return {"kind": "lua", "args": {"lua": code}}


def mount_tool(display_name: str) -> Command:
    """Lua ``mount_tool("Watering Nozzle")``: the device moves to the tool's slot itself."""
    return lua(f"mount_tool({json.dumps(display_name)})")


def dismount_tool() -> Command:
    return lua("dismount_tool()")


def execute_script(label: str) -> Command:
    return {"kind": "execute_script", "args": {"label": label}}


def plant_detection() -> Command:
    """The weed detector (FarmBot OS farmware ``plant-detection``)."""
    return execute_script("plant-detection")


def take_photo() -> Command:
    return {"kind": "take_photo", "args": {}}


def read_status() -> Command:
    return {"kind": "read_status", "args": {}}


def emergency_lock() -> Command:
    return {"kind": "emergency_lock", "args": {}}


def emergency_unlock() -> Command:
    return {"kind": "emergency_unlock", "args": {}}


def send_message(message: str, message_type: str = "info", channels: Iterable[str] = ()) -> Command:
    return {"kind": "send_message", "args": {"message": message, "message_type": message_type},
            "body": [{"kind": "channel", "args": {"channel_name": c}} for c in channels]}


def rpc_ok(label: str) -> Dict[str, Any]:
    return {"kind": "rpc_ok", "args": {"label": label}}


def rpc_error(label: str, message: str) -> Dict[str, Any]:
    return {"kind": "rpc_error", "args": {"label": label},
            "body": [{"kind": "explanation", "args": {"message": message}}]}


@dataclass(frozen=True)
class Reply:
    """A device reply on ``from_device``: ``ok`` with the explanation of an error."""

    label: str
    ok: bool
    message: str = ""


def parse_reply(payload: bytes) -> Optional[Reply]:
    """The reply in ``payload``, or None when it is not an rpc_ok/rpc_error
    (sync messages and other traffic share the topic). Never raises: the
    payload comes from the network and may have any shape."""
    try:
        msg = json.loads(payload)
    except (ValueError, UnicodeDecodeError, RecursionError, TypeError):
        return None
    if not isinstance(msg, dict) or msg.get("kind") not in ("rpc_ok", "rpc_error"):
        return None
    args = msg.get("args")
    label = args.get("label") if isinstance(args, dict) else None
    if not isinstance(label, str) or not label:
        return None
    if msg["kind"] == "rpc_ok":
        return Reply(label, True)
    body = msg.get("body")
    reasons = []
    for item in body if isinstance(body, list) else ():
        item_args = item.get("args") if isinstance(item, dict) else None
        message = item_args.get("message") if isinstance(item_args, dict) else None
        if isinstance(message, (str, int, float)) and not isinstance(message, bool) and str(message):
            reasons.append(clip(str(message)))
    return Reply(label, False, "; ".join(reasons) or "rpc_error without explanation")


def command_kinds(request: Dict[str, Any]) -> Tuple[str, ...]:
    return tuple(str(c.get("kind")) for c in request.get("body", ()))


def _speed(speed: float) -> int:
    speed = int(speed)
    if not 1 <= speed <= 100:
        raise InputError(f"speed must be 1-100 % of the axis maximum, not {speed}")
    return speed
