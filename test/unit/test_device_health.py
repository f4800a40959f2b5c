"""The device's health is watched (issue 22 item 4): a simulated FarmBot process killed and
restarted mid-request, or frozen (SIGSTOP), is noticed within seconds by FarmbotClient (uptime
gone back; no pong), not at the request's timeout; FarmbotActionInterface then waits for the
device, and fails the action with the reason and the KB updates that bring the KB into line."""
import os
import signal
import subprocess
import sys
import time

import pytest

from farmbot_rosplan.errors import DeviceError, is_fault
from farmbot_rosplan.farmbot import celery
from farmbot_rosplan.farmbot.action_interface import FarmbotActionConfig, FarmbotActionInterface
from farmbot_rosplan.farmbot.client import BrokerConfig, FarmbotClient
from farmbot_rosplan.sim.broker import MosquittoBroker
from farmbot_rosplan.sim.motion import MotionModel


@pytest.fixture
def broker():
    b = MosquittoBroker().start()
    yield b
    b.stop()


def _sim(broker, *extra):
    """A simulated FarmBot in a process of its own (real time), up when its client sees a status."""
    code = "import sys; from farmbot_rosplan.cli.farmbot_sim import main; sys.exit(main(sys.argv[1:]))"
    return subprocess.Popen([sys.executable, "-c", code, "--port", str(broker.port),
                             "--garden", "small", "--time-scale", "1", *extra],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)


def _stop(proc):
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGCONT)
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(10)


def _client(broker, **kw):
    client = FarmbotClient(BrokerConfig(port=broker.port), request_timeout=120, ping_interval=0.5, **kw)
    client.connect(timeout=30)
    client.wait_responsive(30)
    return client


def test_a_reboot_mid_request_fails_it_within_seconds(broker):
    first = _sim(broker)
    client = _client(broker)
    second = None
    try:
        time.sleep(2.5)                                   # an uptime to go back from
        client.read_status(10)
        pending = client.submit(celery.wait(60000), timeout=120)
        time.sleep(0.5)
        _stop(first)                                      # killed mid-request...
        start = time.monotonic()
        second = _sim(broker)                             # ...and booted again
        with pytest.raises(DeviceError) as err:
            pending.wait()
        assert time.monotonic() - start < 15, "noticed late"
        assert "sent no reply to wait: it rebooted (uptime" in str(err.value)
        assert is_fault(str(err.value)) and client.reboots == 1
        assert client.request(celery.wait(10)).ok         # the new device serves
    finally:
        client.close()
        for proc in (first, second):
            if proc is not None:
                _stop(proc)


def test_a_frozen_device_fails_the_request_in_flight_and_is_waited_for(broker):
    sim = _sim(broker)
    client = _client(broker, silence_limit=3.0)
    try:
        pending = client.submit(celery.wait(30000), timeout=120)
        time.sleep(0.3)
        os.killpg(sim.pid, signal.SIGSTOP)
        start = time.monotonic()
        with pytest.raises(DeviceError, match=r"sent no reply to wait: it has answered no ping for [3-9] s"):
            pending.wait()
        assert time.monotonic() - start < 8
        with pytest.raises(DeviceError, match="not back within 1 s"):
            client.wait_responsive(1)
        os.killpg(sim.pid, signal.SIGCONT)
        assert client.wait_responsive(60) < 60            # back, and idle again
    finally:
        client.close()
        _stop(sim)


def test_an_action_on_a_rebooted_device_fails_with_the_kb_updates_of_the_true_state(broker):
    from farmbot_rosplan import paths
    from farmbot_rosplan.dispatch.actions import DispatchAction
    from farmbot_rosplan.garden import load_garden
    from farmbot_rosplan.garden.generator import initial_world_problem
    from farmbot_rosplan.kb import KnowledgeBase
    from farmbot_rosplan.pddl.reader import load_domain
    garden, domain = load_garden("small"), load_domain(paths.domain_path("classical"))
    kb = KnowledgeBase(domain)
    kb.load_problem(initial_world_problem(garden, domain))
    first = _sim(broker, "--mounted-tool", "Seeder")
    client = _client(broker)
    second = None
    try:
        device = FarmbotActionInterface(client, garden, domain,
                                        FarmbotActionConfig(motion=MotionModel(), recover_timeout=30))
        device.sync_with_device(kb)                       # the KB: the seeder is mounted
        assert [f.values[0][1] for f in kb.propositions("carry-tool")] == ["seeder"]
        target = garden.positions[-1].name
        time.sleep(2.0)
        client.read_status(10)
        _stop(first)
        second = _sim(broker)                             # at home again, no tool
        deadline = time.monotonic() + 15
        while client.reboots == 0:
            assert time.monotonic() < deadline, "the reboot was not noticed"
            time.sleep(0.1)
        move = DispatchAction(1, 0, "move", (("from", "home"), ("to", target)))
        outcome = device.execute(move, kb)
        assert not outcome.success
        assert "it rebooted (uptime" in outcome.reason and "before this action" in outcome.reason
        assert "tool none mounted (the KB said seeder)" in outcome.reason, outcome.reason
        kb.update_array([k for k, _ in outcome.updates], [i for _, i in outcome.updates])   # as the dispatcher does
        assert kb.propositions("carry-tool") == ()
        outcome = device.execute(move, kb)
        assert outcome.success, outcome.reason            # synced: the next action runs
        assert client.position()[:2] == (garden.location(target).point.x, garden.location(target).point.y)
    finally:
        client.close()
        for proc in (first, second):
            if proc is not None:
                _stop(proc)


def test_the_move_timeout_is_derived_from_the_motion_model():
    class Status:
        def status(self):
            return {"location_data": {"position": {"x": 0, "y": 0, "z": 0}}}
    from farmbot_rosplan.garden import load_garden
    motion = MotionModel()
    device = FarmbotActionInterface(Status(), load_garden("small"), None,
                                    FarmbotActionConfig(motion=motion, command_timeout=10, move_timeout=600))
    seconds = motion.duration((0, 0, 0), (1000, 2000, 0), 100)
    assert device._move_bound((1000, 2000, 0)) == pytest.approx(3 * seconds + 10)
    assert device._move_bound((1e6, 0, 0)) == 600                       # at most move_timeout
    assert FarmbotActionInterface(Status(), load_garden("small"))._move_bound((1000, 0, 0)) == 600
