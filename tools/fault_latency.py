"""How soon FarmbotClient notices a device fault (issue 22 item 4), in wall seconds.

    python tools/fault_latency.py [--runs 3]

A private mosquitto and the simulated FarmBot in a process of its own (real time); a 60 s
``wait`` request in flight; then the device is either SIGKILLed and booted again 3 s later
(reboot: latency counted from the new boot) or SIGSTOPped (freeze: from the stop). Prints each
run and the median. Before issue 22 both waited for the request's timeout (move_timeout, 600 s).
"""
import argparse
import os
import signal
import statistics
import subprocess
import sys
import time

from farmbot_rosplan.errors import DeviceError
from farmbot_rosplan.farmbot import celery
from farmbot_rosplan.farmbot.client import BrokerConfig, FarmbotClient
from farmbot_rosplan.sim.broker import MosquittoBroker

CODE = "import sys; from farmbot_rosplan.cli.farmbot_sim import main; sys.exit(main(sys.argv[1:]))"


def sim(port):
    return subprocess.Popen([sys.executable, "-c", CODE, "--port", str(port), "--time-scale", "1"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)


def kill(proc):
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGCONT)
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(10)


def once(broker, fault):
    first, second = sim(broker.port), None
    client = FarmbotClient(BrokerConfig(port=broker.port), request_timeout=600).connect(timeout=30)
    try:
        client.wait_responsive(30)
        time.sleep(2.5)
        client.read_status(10)
        pending = client.submit(celery.wait(60000), timeout=600)
        time.sleep(0.5)
        if fault == "reboot":
            kill(first)
            time.sleep(3)
            start = time.monotonic()
            second = sim(broker.port)
        else:
            start = time.monotonic()
            os.killpg(first.pid, signal.SIGSTOP)
        try:
            pending.wait()
            return None
        except DeviceError:
            return time.monotonic() - start
    finally:
        client.close()
        for proc in (first, second):
            if proc is not None:
                kill(proc)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    with MosquittoBroker() as broker:
        for fault in ("reboot", "freeze"):
            times = [once(broker, fault) for _ in range(args.runs)]
            print(f"{fault}: " + ", ".join("missed" if t is None else f"{t:.2f} s" for t in times)
                  + f"; median {statistics.median(t for t in times if t is not None):.2f} s")


if __name__ == "__main__":
    main()
