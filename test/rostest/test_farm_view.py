#!/usr/bin/env python3
"""rostest: the live view of a short farm run, in a real browser (Debian's headless chromium).

While the run goes on (farm_view.test: 5 transitions on the small garden), the
page is sampled every 0.1 s. It checks that the bed shows every plant position,
the gantry and the tool bay; that the gantry's drawn position changes as the
device moves and ends where the device and the KB say it is; that the current
action, the program state, the current transition and its goals on the page
match /api/state and the KB whenever those held still long enough for the page
to catch up; and that the page logged no error. It saves screenshots (PNG)
mid-run and at the end under ~output_dir; with FARM_VIEW_SCREENSHOT=PATH in the environment it
also copies the mid-run one there (the README's picture: FARM_VIEW_SCREENSHOT=$PWD/docs/view.png).
"""
import json
import math
import os
import shutil
import sys
import tempfile
import time
import urllib.error
import urllib.request
from pathlib import Path

import rospy
import rostest
from std_msgs.msg import String

from farmbot_rosplan.garden import load_garden
from farmbot_rosplan.srv import GetAttributeService
from rostest_base import RostestCase, wait_for_param

RUN_TIMEOUT = 420.0
PAGE_STATE_JS = """
const t = (id) => document.getElementById(id).textContent;
const g = document.getElementById('gantry');
return {version: Number(document.body.dataset.version), action: t('current-action'),
        state: t('program-state'), transition: t('current-transition'),
        goals: Array.from(document.querySelectorAll('#goal-list li')).map((li) => li.textContent),
        gantry: g && g.getAttribute('visibility') === 'visible'
            ? [Number(g.getAttribute('data-x')), Number(g.getAttribute('data-y'))] : null,
        weeds: document.querySelectorAll('circle.weed-mark').length,
        done: document.querySelectorAll('#plan-list li.done').length};
"""


def start_chromium(profile: str):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    options = webdriver.ChromeOptions()
    options.binary_location = "/usr/bin/chromium"
    # As root in a container: no sandbox; and nothing that talks to the outside.
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                "--disable-background-networking", "--disable-component-update", "--disable-sync",
                "--disable-dev-shm-usage", f"--user-data-dir={profile}", "--window-size=1400,1250"):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)


def api_state(url: str, version=None) -> dict:
    query = "" if version is None else f"?version={version}"
    with urllib.request.urlopen(url + "api/state" + query, timeout=10) as r:
        return json.loads(r.read())


def transition_key(s: dict):
    p = s["program"]
    return (p.get("transition_count"), p.get("current") and p["current"]["name"])


def expected_page(s: dict) -> dict:
    cur, p = s["plan"]["current"], s["program"]
    c = p.get("current")
    return {"action": cur["text"] if cur else "–", "state": p.get("state") or "–",
            "transition": f"{c['name']} ({c['start']} → {c['end']})" if c else "–",
            "goals": list(c["goals"]) if c else []}


class FarmViewTest(RostestCase):
    node_name = "test_farm_view"

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.out = Path(rospy.get_param("~output_dir", tempfile.mkdtemp(prefix="farm_view_")))
        cls.out.mkdir(parents=True, exist_ok=True)
        cls.garden = load_garden(rospy.get_param("~garden", "small"))
        cls.report = None
        rospy.Subscriber("/app_controller/report", String, cls._on_report)
        cls.goals_srv = rospy.ServiceProxy("/rosplan_knowledge_base/state/goals", GetAttributeService)
        cls.props_srv = rospy.ServiceProxy("/rosplan_knowledge_base/state/propositions", GetAttributeService)
        cls.url = wait_for_param("/farm_view/url", timeout=120)
        assert cls.url, "farm_view did not set /farm_view/url within 120 s"
        cls.driver = start_chromium(tempfile.mkdtemp(prefix="chromium-profile-"))
        cls.driver.get(cls.url)
        cls.samples, cls.compared, cls.mismatches, cls.kb_goal_checks = [], 0, [], 0
        cls.route_before_seen = 0
        cls.midrun_png = None
        cls._watch_run()
        if os.environ.get("FARM_VIEW_SCREENSHOT"):
            shutil.copyfile(cls.midrun_png, os.environ["FARM_VIEW_SCREENSHOT"])
            print(f"farm_view: mid-run screenshot copied to {os.environ['FARM_VIEW_SCREENSHOT']}", file=sys.stderr)
        # The page catches up with the end of the run (pushes every 0.2 s) ...
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:
            cls.final_page = cls.driver.execute_script(PAGE_STATE_JS)
            if cls.report and cls.final_page["state"] == cls.report["final_state"] and cls.final_page["done"]:
                break
            time.sleep(0.1)
        # ... and is compared with the state it was sent. The server keeps its last 100 states; on a
        # loaded machine the page can fall further behind than that for a moment (the device's
        # status makes many states at time scale 100): then the page's next version is compared.
        deadline = time.monotonic() + 30
        while True:
            try:
                cls.final_api = api_state(cls.url, cls.final_page["version"])
                break
            except urllib.error.HTTPError as err:
                if err.code != 404 or time.monotonic() > deadline:
                    raise
            time.sleep(0.2)
            cls.final_page = cls.driver.execute_script(PAGE_STATE_JS)
        cls.driver.save_screenshot(str(cls.out / "farm_view_end.png"))
        cls.console = cls.driver.get_log("browser")

    @classmethod
    def tearDownClass(cls):
        driver = getattr(cls, "driver", None)
        if driver is not None:
            driver.quit()

    @classmethod
    def _on_report(cls, msg):
        cls.report = json.loads(msg.data)

    @classmethod
    def _watch_run(cls):
        """Sample the page until the APP's report arrives; compare it with the API in still moments."""
        deadline = time.monotonic() + RUN_TIMEOUT
        next_compare = 0.0
        while cls.report is None and time.monotonic() < deadline:
            page = cls.driver.execute_script(PAGE_STATE_JS)
            cls.samples.append(page)
            if cls.midrun_png is None and page["weeds"] > 0 and cls.report is None:
                cls.midrun_png = cls.out / "farm_view_midrun.png"
                cls.driver.save_screenshot(str(cls.midrun_png))
            if time.monotonic() >= next_compare:
                cls._compare_once()
                next_compare = time.monotonic() + 0.3
            time.sleep(0.1)
        if cls.midrun_png is None:   # no weeds drawn during the run: a mid-run picture all the same
            cls.midrun_png = cls.out / "farm_view_midrun.png"
            cls.driver.save_screenshot(str(cls.midrun_png))

    @classmethod
    def _compare_once(cls):
        """The page against the very state it was sent (``/api/state?version=N``), and the goals it
        shows against the KB's goals when the transition held still around the reads."""
        page = cls.driver.execute_script(PAGE_STATE_JS)
        if page["version"] < 0:
            return
        try:
            sent = api_state(cls.url, page["version"])
        except urllib.error.HTTPError:   # that version fell out of the server's recent ones
            return
        cls.compared += 1
        if isinstance(sent["plan"].get("route_before"), list) and len(sent["plan"]["route_before"]) >= 2:
            cls.route_before_seen += 1
        want = expected_page(sent)
        got = {k: page[k] for k in want}
        if got != want:
            cls.mismatches.append((page["version"], want, got))
        # The current transition's goals are the KB's goals, set as the transition began.
        before = api_state(cls.url)
        kb_goals = sorted(_fact_text(i) for i in cls.goals_srv(predicate_name="").attributes)
        page = cls.driver.execute_script(PAGE_STATE_JS)
        after = api_state(cls.url)
        if (transition_key(before) == transition_key(after) == transition_key(sent) and before["program"]["running"]
                and before["program"]["current"]):
            cls.kb_goal_checks += 1
            if sorted(page["goals"]) != kb_goals:
                cls.mismatches.append((page["version"], {"kb_goals": kb_goals}, {"page_goals": page["goals"]}))

    # ------------------------------------------------------------------ the checks

    def test_route_before_the_optimiser_is_sent_when_it_changed_a_plan(self):
        # farm.launch wires the planner interface's ~route_before into the view; the sowing plan's route
        # is always shortened by the optimiser on this garden, so the dashed route shows at least then
        changed = [t for t in self.report["transitions"] if (t.get("move_saved") or 0) > 0]
        if changed:
            self.assertGreater(self.route_before_seen, 0, "no state with the route before the optimiser")

    def test_run_finished(self):
        self.assertIsNotNone(self.report, f"no APP report within {RUN_TIMEOUT:g} s")
        self.assertTrue(self.report["completed"], self.report.get("stop_reason"))

    def test_bed_shows_every_position_the_gantry_and_the_tool_bay(self):
        d = self.driver
        names = d.execute_script(
            "return Array.from(document.querySelectorAll('#bed g.position')).map((g) => g.dataset.name)")
        self.assertEqual(sorted(names), sorted(p.name for p in self.garden.positions))
        tools = d.execute_script(
            "return Array.from(document.querySelectorAll('#toolbay g.slot')).map((g) => g.dataset.tool)")
        self.assertEqual(sorted(tools), sorted(t.name for t in self.garden.tools))
        containers = d.execute_script(
            "return Array.from(document.querySelectorAll('#toolbay g.container')).map((g) => g.dataset.name)")
        self.assertEqual(sorted(containers), sorted([self.garden.seed_tray.name, self.garden.seed_bin.name]))
        self.assertEqual(d.execute_script("return document.getElementById('gantry').getAttribute('visibility')"),
                         "visible")
        # every position drawn where the garden has it (the bed is to scale)
        drawn = d.execute_script("""return Object.fromEntries(Array.from(document.querySelectorAll('#bed g.position'))
            .map((g) => [g.dataset.name, g.transform.baseVal.consolidate().matrix]).map(([n, m]) => [n, [m.e, m.f]]))""")
        for p in self.garden.positions:
            self.assertEqual(drawn[p.name], [p.point.x, p.point.y], p.name)
        sown = d.execute_script("return document.querySelectorAll('#bed g.position.sown').length")
        kb_sown = {_fact_text(i) for i in self.props_srv(predicate_name="plant-at").attributes}
        self.assertEqual(sown, len(kb_sown))
        self.assertEqual(sown, len(self.garden.positions))   # d0 sowed them all

    def test_gantry_moves_on_the_page_as_the_device_moves(self):
        drawn = [tuple(s["gantry"]) for s in self.samples if s["gantry"]]
        distinct = sorted(set(drawn))
        self.assertGreaterEqual(len(distinct), 10, f"the drawn gantry took only {distinct}")
        # and it ends where the device says it is
        dev = self.final_api["device"]
        self.assertEqual(list(self.final_page["gantry"]), [dev["x"], dev["y"]])
        self.assertEqual(dev["x"], api_state(self.url)["device"]["x"])   # it has stopped there
        # ... which is where the KB believes the FarmBot is (the last move's target)
        at = [i.values[0].value for i in self.props_srv(predicate_name="farmbot-at").attributes]
        self.assertEqual(len(at), 1)
        x, y = self._xy(at[0])
        # (within a weed's reach of a plant, or just in front of a tool slot)
        self.assertLess(math.hypot(dev["x"] - x, dev["y"] - y), 200.0, f"device {dev}, KB at {at[0]} = {(x, y)}")

    def test_weeds_drawn_while_they_stand(self):
        # d3 detects weeds around the plants; d4 pulls them all (the KB then has no weed-at)
        self.assertGreater(max(s["weeds"] for s in self.samples), 0, "no weed was ever drawn")
        standing = sum(len(p["weeds"]) for p in self.final_api["plants"])
        self.assertEqual(self.final_page["weeds"], standing)
        self.assertEqual(list(self.props_srv(predicate_name="weed-at").attributes), [])
        self.assertEqual(standing, 0)

    def test_page_matches_the_api_and_the_kb_during_the_run(self):
        self.assertEqual(self.mismatches, [])
        # one comparison every 0.3 s while the run lasts: 18 on a quiet machine, more under load
        self.assertGreaterEqual(self.compared, 10, "too few comparisons of the page with the API")
        self.assertGreaterEqual(self.kb_goal_checks, 1, "the page's goals were never compared with the KB's")
        self.assertGreater(len({s["state"] for s in self.samples}), 1, "the program state never changed on the page")

    def test_page_matches_the_api_and_the_kb_at_the_end(self):
        api, page = self.final_api, self.final_page
        self.assertEqual({k: page[k] for k in expected_page(api)}, expected_page(api))
        self.assertEqual(page["state"], self.report["final_state"])
        last = api["plan"]["actions"][-1]
        self.assertEqual(api["plan"]["current"]["id"], last["id"])
        self.assertEqual(page["done"], len(api["plan"]["actions"]))
        history = api["program"]["history"]
        self.assertEqual(history, self.report["history"])
        labels = self.driver.execute_script(
            "return Array.from(document.querySelectorAll('#program-graph g.edge text')).map((t) => t.textContent)")
        self.assertEqual(sorted(labels), sorted(f"{n} ×{c}" for n, c in history.items()))
        current = self.driver.execute_script(
            "return Array.from(document.querySelectorAll('#program-graph g.state.current')).map((g) => g.dataset.state)")
        self.assertEqual(current, [self.report["final_state"]])
        # the figures: one bar per transition, and Table IV's total as the report has it
        bars = self.driver.execute_script("return document.querySelectorAll('#bars-move rect').length")
        self.assertEqual(bars, len(self.report["transitions"]))
        self.assertAlmostEqual(api["figures"]["breakdown"]["move_sim"], self.report["breakdown"]["move_sim"], 6)

    def test_no_errors_in_the_browser_console(self):
        errors = [e for e in self.console if e.get("level") == "SEVERE"]
        self.assertEqual(errors, [])

    def test_screenshots_saved(self):
        for png in (self.midrun_png, self.out / "farm_view_end.png"):
            data = Path(png).read_bytes()
            self.assertEqual(data[:8], b"\x89PNG\r\n\x1a\n", png)
            self.assertGreater(len(data), 20000, png)
        print(f"farm_view screenshots: {self.midrun_png} {self.out / 'farm_view_end.png'}", file=sys.stderr)

    def _xy(self, name):
        loc = self.garden.location(name).point
        return loc.x, loc.y


def _fact_text(item) -> str:
    return "(" + " ".join([item.attribute_name] + [kv.value for kv in item.values]) + ")"


if __name__ == "__main__":
    rostest.rosrun("farmbot_rosplan", "farm_view_browser", FarmViewTest, sys.argv)
