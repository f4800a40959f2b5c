"""The farm store in the device-side nodes: the action interface's kept world, the device
sync at every start, and the simulated FarmBot's state (store/, farmbot/device_sync.py).

Parameters (of the node that calls these, in its table as ``params.STORE``, read once by the
node's main; ``StoreConfig.of(values)``): ``~state_db`` (the store; "" = none) and ``~resume``. After
the sync the action interface sets ``~synced`` to this launch's ``/run_id``; the APP controller waits for it before it plans (its ``~sync_param``).
"""
from __future__ import annotations

import threading
from dataclasses import dataclass

import rospy

from farmbot_rosplan.errors import FarmbotRosplanError
from farmbot_rosplan.params import STORE

__all__ = ["STORE", "StoreConfig", "attach_sim_store", "stored_action_interface", "sync_at_start"]


@dataclass(frozen=True)
class StoreConfig:
    """The store's parameters (``params.STORE``), read with the node's own table."""
    state_db: str = ""
    resume: bool = False

    @classmethod
    def of(cls, values) -> "StoreConfig":
        """From a node's parameter values (a dict or a config with ``state_db`` and ``resume``)."""
        get = values.get if isinstance(values, dict) else lambda name: getattr(values, name)
        return cls(get("state_db"), get("resume"))


def _open(config: StoreConfig, garden, device: str):
    """The store, refused when it is another garden's or another device's (bed B's for bed A)."""
    from farmbot_rosplan.store import FarmStore, identity_of
    return FarmStore(config.state_db, identity_of(garden=garden, device=device))


def stored_action_interface(config: StoreConfig, core, kb, garden, domain=None, device: str = ""):
    """``core`` unchanged without ``state_db``; else one that saves its kept world after every
    action. On ``resume`` the kept weeds (and stop positions) come back; ``sync_at_start``
    then brings the KB into line with the device. ``device``: the device id the store must
    name (when it names one). Raises FarmbotRosplanError."""
    if not config.state_db:
        return core
    from farmbot_rosplan.store.parts import StoredActionInterface
    store = _open(config, garden, device)
    lock = threading.Lock()

    def save(state):
        with lock:
            store.put("device", state)

    if config.resume:
        kept = store.get("device")
        if kept:
            core.restore_kept_state(kept)
        rospy.loginfo("farmbot_action_interface: resumed with %d kept weed position(s)",
                      len((kept or {}).get("weeds", {})))
    return StoredActionInterface(core, save)


def sync_at_start(core, kb) -> None:
    """At every start, before the controller plans: the KB brought into line with the device
    (position, mounted tool by pin 63; FarmbotActionInterface.sync_with_device), then ``~synced``
    set to ``/run_id``. A device that does not answer is logged, and the run plans from the KB
    as it is. Raises FarmbotRosplanError when there is no KB."""
    if not kb.wait(60.0):
        raise FarmbotRosplanError("no knowledge base to bring into line with the device")
    try:
        result = core.sync_with_device(kb)
        rospy.loginfo("farmbot_action_interface: device sync: %s", "; ".join(result.notes) or "the KB agrees")
    except FarmbotRosplanError as err:
        rospy.logerr("farmbot_action_interface: device sync failed, planning from the KB as it is: %s", err)
    rospy.set_param("~synced", rospy.get_param("/run_id", ""))


def attach_sim_store(config: StoreConfig, sim, garden):
    """Restores a SimulatedFarmbot (before start) on ``resume`` and saves it after every change;
    ``garden``: the device's Garden (None = Genesis defaults)."""
    if not config.state_db:
        return
    store = _open(config, garden, sim.config.device)
    lock = threading.Lock()
    from farmbot_rosplan.sim.device import SIM_GARDEN, SIM_PART, snapshot_of
    if config.resume:
        data = snapshot_of({SIM_PART: store.get(SIM_PART), **store.parts_under(SIM_GARDEN)})
        if data:
            sim.restore(data)
            rospy.loginfo("farmbot_sim: resumed at simulated second %.1f with %d plant(s), %d weed(s)",
                          data["clock"], len(data["garden"]["plants"]), len(data["garden"]["weeds"]))

    def save(parts):     # the parts that changed (SimulatedFarmbot.saved_parts), in one transaction
        with lock:
            store.put_many(parts)

    sim.on_change = save
    save(sim.saved_parts(everything=True))
