"""The live view of a farm on a garden of a thousand plants, in a real browser (issue 20 item 3):
are all the plants drawn, and does the page stay responsive while the run goes on?

    python tools/view_scale.py [--plants 1000] [--transitions 2] [--seconds 240] [--dir DIR]

farm.launch runs the grid garden of ``--plants`` positions (bench.scale_farm's grid) in event time
with the live view on a free loopback port (view_port:=0; its address from /farm_view/url), under its own master and ROS_HOME. Debian's headless
Chromium (selenium, as test/rostest/test_farm_view.py) opens the page and, every 0.5 s until the
run ends or ``--seconds`` have passed, reads: the positions drawn and those drawn as sown, the
state version the page shows against the server's newest (how far the page is behind), and how
long one round trip into the page's main thread takes (a script run by the page: a page busy
drawing answers late). A PerformanceObserver counts the page's long tasks (over 50 ms). Printed:
the medians and maxima, the drawn counts at the end against the KB's, and the load average.
Exit 1 when the page never drew every position.
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

PAGE_JS = """
const pos = document.querySelectorAll('g.position');
return {version: Number(document.body.dataset.version),
        positions: pos.length, sown: document.querySelectorAll('g.position.sown').length,
        long_tasks: (window.__longTasks || []).length,
        long_ms: (window.__longTasks || []).reduce((a, b) => Math.max(a, b), 0),
        renders: (window.__renders || []).splice(0)};
"""

OBSERVE_JS = """
window.__renders = [];
const __render = window.render;
window.render = function (state) {          // the page's own render, timed (its socket handler calls it by name)
  const t = performance.now(); __render(state); window.__renders.push(performance.now() - t);
};
window.__longTasks = [];
try {
  new PerformanceObserver((list) => { for (const e of list.getEntries()) window.__longTasks.push(e.duration); })
    .observe({entryTypes: ['longtask']});
} catch (e) { window.__longTasks = null; }
"""


def newest_state(url: str):
    """(the server's newest state version, its size in bytes)"""
    with urllib.request.urlopen(url + "api/state", timeout=10) as r:
        body = r.read()
    return int(json.loads(body).get("version", -1)), len(body)


def view_url(master: str, proc, timeout: float):
    """The view's address, as it sets /farm_view/url on the master once it serves (port 0: a free one)."""
    import rosgraph
    deadline = time.monotonic() + timeout
    while proc.poll() is None and time.monotonic() < deadline:
        try:
            url = rosgraph.Master("/view_scale", master_uri=master).getParam("/farm_view/url")
            if url:
                return url if url.endswith("/") else url + "/"
        except Exception:      # no master yet, or no such parameter yet  # noqa: BLE001
            pass
        time.sleep(0.5)
    return None


def main(argv=None) -> int:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "test" / "rostest"))
    from test_farm_view import start_chromium      # the rostest's own browser options

    from farmbot_rosplan.bench.scale_farm import grid_garden
    from farmbot_rosplan.paths import PACKAGE_ROOT
    from farmbot_rosplan.procs import free_port, stop_process_group

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--plants", type=int, default=1000)
    parser.add_argument("--transitions", type=int, default=2)
    parser.add_argument("--seconds", type=float, default=240.0, help="stop watching (and the run) after this")
    parser.add_argument("--dir", type=Path)
    args = parser.parse_args(argv)
    work = args.dir or Path(tempfile.mkdtemp(prefix="view_scale."))
    work.mkdir(parents=True, exist_ok=True)
    garden = grid_garden(args.plants, work / f"grid{args.plants}.json")
    master = f"http://127.0.0.1:{free_port()}"
    env = dict(os.environ, ROS_HOME=str(work / "ros_home"), ROS_IP="127.0.0.1", ROS_MASTER_URI=master)
    (work / "ros_home").mkdir(exist_ok=True)
    print(f"load average {os.getloadavg()[0]:.1f} at the start; files in {work}", flush=True)
    log = (work / "launch.log").open("w")
    proc = subprocess.Popen(["roslaunch", str(PACKAGE_ROOT / "launch" / "farm.launch"), f"garden:={garden}",
                             f"transitions:={args.transitions}", "view:=true", "view_port:=0",
                             f"work_dir:={work / 'work'}"], env=env, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    driver = None
    samples, trips, lags, sizes, renders = [], [], [], [], []
    try:
        url = view_url(master, proc, timeout=120)
        if url is None:
            print(f"the view never said its address (/farm_view/url; launch.log in {work})")
            return 1
        driver = start_chromium(tempfile.mkdtemp(prefix="chromium-profile-"))
        t0 = time.monotonic()
        driver.get(url)
        load_s = time.monotonic() - t0
        driver.execute_script(OBSERVE_JS)
        first_all = None
        start = time.monotonic()
        while proc.poll() is None and time.monotonic() - start < args.seconds:
            t = time.monotonic()
            page = driver.execute_script(PAGE_JS)
            trips.append(time.monotonic() - t)
            renders += page["renders"]
            try:
                version, size = newest_state(url)
                lags.append(version - page["version"])
                sizes.append(size)
            except OSError:
                pass
            samples.append(page)
            if first_all is None and page["positions"] >= args.plants:
                first_all = time.monotonic() - t0
            if len(samples) == 60:
                driver.save_screenshot(str(work / "view_midrun.png"))
            time.sleep(0.5)
        last = driver.execute_script(PAGE_JS)
        shot = work / "view.png"
        driver.save_screenshot(str(shot))
    finally:
        if driver is not None:
            driver.quit()
        stop_process_group(proc, signal.SIGINT, timeout=60)    # as Ctrl-C; SIGKILL after 60 s
        log.close()
    report = work / "work" / "report.json"
    done = json.loads(report.read_text())["transitions"] if report.exists() else []
    q = lambda xs: (f"median {statistics.median(xs) * 1000:.0f} ms, max {max(xs) * 1000:.0f} ms" if xs else "-")
    print(f"page loaded in {load_s:.2f} s; every position drawn "
          f"{'after %.2f s' % first_all if first_all is not None else 'never'}; {len(samples)} samples")
    print(f"at the end: {last['positions']} positions drawn, {last['sown']} sown; transitions finished: "
          + (", ".join(f"{t['name']} ({'ok' if t['succeeded'] else 'failed'})" for t in done) or "none"))
    print(f"round trip into the page: {q(trips)}")
    if renders:
        print(f"the page's render of a state: {len(renders)} renders, median {statistics.median(renders):.1f} ms, "
              f"max {max(renders):.0f} ms")
    if sizes:
        print(f"a state from the server: median {statistics.median(sizes) / 1000:.0f} KB, max {max(sizes) / 1000:.0f} KB")
    if lags:
        print(f"page behind the server: median {statistics.median(lags):.0f} versions, max {max(lags)}")
    print(f"long tasks (> 50 ms): {last['long_tasks']}, the longest {last['long_ms']:.0f} ms"
          if last["long_tasks"] is not None else "long tasks: not observable in this browser")
    print(f"load average {os.getloadavg()[0]:.1f} at the end; screenshot {shot}")
    return 0 if first_all is not None else 1


if __name__ == "__main__":
    sys.exit(main())
