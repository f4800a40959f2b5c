"""The farm store in the device-side nodes: the action interface's kept world and the
device sync on resume, and the simulated FarmBot's state (store/, farmbot/device_sync.py).

Parameters (of the node that calls these, read once): ``~state_db`` (the store; "" = none)
and ``~resume``. After the sync the action interface sets ``~synced`` to this launch's
``/run_id``; the APP controller waits for it before it plans (its ``~sync_param``).
"""
from __future__ import annotations

import threading

import rospy

from farmbot_rosplan.errors import FarmbotRosplanError
from farmbot_rosplan.ros.common import param


def _open(garden):
    from farmbot_rosplan.store import FarmStore, identity_of
    return FarmStore(param("state_db", ""), identity_of(garden=garden))


def stored_action_interface(core, kb, garden, domain=None):
    """``core`` unchanged without ``~state_db``; else one that saves its kept world after every
    action. On ``~resume`` the kept weeds come back, and the KB is brought into line with what
    the device says (position, tool) before the controller plans. Raises FarmbotRosplanError."""
    if not param("state_db", ""):
        return core
    from farmbot_rosplan.farmbot.device_sync import read_device, sync_updates
    from farmbot_rosplan.store.parts import StoredActionInterface
    store = _open(garden)
    lock = threading.Lock()

    def save(state):
        with lock:
            store.put("device", state)

    if param("resume", False):
        kept = store.get("device")
        if kept:
            core.restore_kept_state(kept)
        if not kb.wait(60.0):
            raise FarmbotRosplanError("no knowledge base to bring into line with the device")
        view = read_device(core.client, timeout=core.config.command_timeout)
        facts = [f for name in ("farmbot-at", "carry-tool", "tool-at", "tool-mount-free")
                 for f in kb.propositions(name)]
        result = sync_updates(view, garden, facts, keys=_keys(domain), pull_out=core.config.pull_out)
        if result.updates:
            kb.update_array([k for k, _ in result.updates], [i for _, i in result.updates])
        rospy.loginfo("farmbot_action_interface: resumed with %d kept weed position(s); device sync: %s",
                      len((kept or {}).get("weeds", {})), "; ".join(result.notes) or "the KB agrees")
        rospy.set_param("~synced", rospy.get_param("/run_id", ""))
    return StoredActionInterface(core, save)


def _keys(domain):
    def keys(predicate, n):
        try:
            names = [p.name.lstrip("?").lower() for p in domain.predicate(predicate).parameters]
        except Exception:   # no domain, or it lacks the predicate: match by position
            names = []
        return names if len(names) == n else [""] * n
    return keys


def attach_sim_store(sim, garden_name: str):
    """Restores a SimulatedFarmbot (before start) on ``~resume`` and saves it after every change."""
    if not param("state_db", ""):
        return
    from farmbot_rosplan.garden import load_garden
    store = _open(load_garden(garden_name) if garden_name else None)
    lock = threading.Lock()
    if param("resume", False):
        data = store.get("sim")
        if data:
            sim.restore(data)
            rospy.loginfo("farmbot_sim: resumed at simulated second %.1f with %d plant(s), %d weed(s)",
                          data["clock"], len(data["garden"]["plants"]), len(data["garden"]["weeds"]))

    def save(snapshot):
        with lock:
            store.put("sim", snapshot)

    sim.on_change = save
    save(sim.snapshot())
