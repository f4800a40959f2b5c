"""The simulated FarmBot's models, without a broker: motion, moisture, weeds, config."""
import math
import random

import pytest

from farmbot_rosplan.errors import InputError
from farmbot_rosplan.sim.clock import SimClock
from farmbot_rosplan.sim.config import SimConfig, SimConfigError, parse_time_scale
from farmbot_rosplan.farmbot.constants import analog_to_moisture, moisture_to_analog
from farmbot_rosplan.sim.garden_state import GardenState, MoistureModel, WeedModel
from farmbot_rosplan.sim.motion import AxisMotion, MotionModel


def test_genesis_axis_defaults():
    m = MotionModel()
    assert m.x.max_speed == pytest.approx(160.0)    # 800 steps/s at 5 steps/mm
    assert m.z.max_speed == pytest.approx(40.0)     # 1000 steps/s at 25 steps/mm
    assert m.x.acceleration == pytest.approx(160.0 ** 2 / 120.0)  # 300-step ramp = 60 mm


def test_move_duration_trapezoid_and_triangle():
    axis = AxisMotion(max_speed=100.0, acceleration=100.0)
    # long move: 1 s up to speed (50 mm), cruise, 1 s down (50 mm)
    assert axis.duration(1000.0) == pytest.approx(2.0 + 900.0 / 100.0)
    # short move never reaches top speed: d = a t^2 / 4 overall
    assert axis.duration(25.0) == pytest.approx(2 * math.sqrt(25.0 / 100.0))
    assert axis.duration(-1000.0) == axis.duration(1000.0)
    assert axis.duration(0.0) == 0.0
    # half speed: longer
    assert axis.duration(1000.0, 50) > axis.duration(1000.0, 100)


def test_move_duration_grows_with_distance_and_slowest_axis_wins():
    m = MotionModel()
    home = (0.0, 0.0, 0.0)
    d1 = m.duration(home, (100.0, 0.0, 0.0))
    d2 = m.duration(home, (1000.0, 0.0, 0.0))
    d3 = m.duration(home, (3000.0, 0.0, 0.0))
    assert 0 < d1 < d2 < d3
    # x and y together take as long as the longer one alone
    assert m.duration(home, (1000.0, 3000.0, 0.0)) == pytest.approx(m.duration(home, (0.0, 3000.0, 0.0)))
    # 300 mm of z (40 mm/s) is slower than 300 mm of x (160 mm/s)
    assert m.duration(home, (0.0, 0.0, -300.0)) > m.duration(home, (300.0, 0.0, 0.0))


def test_interpolated_position_is_monotonic_and_ends_at_target():
    m = MotionModel()
    start, end = (0.0, 0.0, 0.0), (2000.0, 500.0, -200.0)
    total = m.duration(start, end)
    xs = [m.position(start, end, total * k / 20)[0] for k in range(21)]
    assert xs == sorted(xs)
    assert m.position(start, end, total) == pytest.approx(end)
    assert m.position(start, end, 0.0) == pytest.approx(start)
    assert m.position(start, end, total + 5) == pytest.approx(end)


def test_moisture_model_thesis_defaults():
    g = GardenState(MoistureModel(), WeedModel(spawn_probability=0.0))
    p = g.add_plant(100, 100)
    assert p.moisture == 20.0
    g.advance_to(100.0)                      # -0.02 per simulated second
    assert p.moisture == pytest.approx(18.0)
    assert g.water(110, 100, radius=50) is p  # +10 per watering
    assert p.moisture == pytest.approx(28.0)
    assert g.water(500, 500, radius=50) is None
    g.advance_to(100.0 + 28.0 / 0.02 + 500)  # never below 0
    assert p.moisture == 0.0


def test_moisture_to_pin59_mapping():
    assert moisture_to_analog(0) == 0
    assert moisture_to_analog(100) == 1023
    assert moisture_to_analog(50) == 512
    assert analog_to_moisture(moisture_to_analog(37.5)) == pytest.approx(37.5, abs=0.1)


def test_weeds_follow_algorithm_4_with_a_fixed_seed():
    def run(seed):
        g = GardenState(MoistureModel(), WeedModel(period=20.0, spawn_probability=0.1, spawn_radius=100.0), seed=seed)
        plants = [g.add_plant(200.0 * i, 300.0) for i in range(1, 11)]
        g.advance_to(20.0 * 200)                       # 200 spawn rounds
        return g, plants

    g, plants = run(7)
    again, _ = run(7)
    assert [w.point() for w in g.weeds.values()] == [w.point() for w in again.weeds.values()]
    # every weed is within the spawn radius of its plant
    for w in g.weeds.values():
        p = g.plants[w.plant_id]
        assert math.hypot(w.x - p.x, w.y - p.y) <= 100.0 + 1e-9
        assert w.id in p.weeds
    # about 10 % of 2000 plant-rounds spawn a weed
    assert 140 <= len(g.weeds) <= 260
    # the same draws as a plain Random(7) consuming three numbers per spawn
    assert run(8)[0].snapshot() != g.snapshot()


def test_weeds_spawn_only_at_round_boundaries():
    g = GardenState(weeds=WeedModel(period=20.0, spawn_probability=1.0), seed=1)
    g.add_plant(500, 500)
    assert not g.advance_to(19.9)
    assert len(g.weeds) == 0
    assert g.advance_to(20.0)
    assert len(g.weeds) == 1
    g.advance_to(65.0)          # rounds at 40 and 60
    assert len(g.weeds) == 3


def test_weeder_pulls_the_nearest_weed_within_reach():
    g = GardenState(weeds=WeedModel(spawn_probability=0.0))
    plant = g.add_plant(1000, 1000)
    from farmbot_rosplan.sim.garden_state import Weed
    g.weeds[1] = Weed(1, 1050.0, 1000.0, 15.0, plant.id)
    g.weeds[2] = Weed(2, 1080.0, 1000.0, 15.0, plant.id)
    plant.weeds += [1, 2]
    assert g.remove_weed_near(1000, 1000, reach=20) is None     # 50 mm away > 20 + 15
    assert g.remove_weed_near(1052, 1000, reach=20).id == 1
    assert 1 not in g.weeds and plant.weeds == [2]
    assert [w.id for w in g.weeds_near(1000, 1000, 150)] == [2]


def test_config_bounds_and_errors():
    cfg = SimConfig()
    assert cfg.in_bed((0, 0, 0)) and cfg.in_bed((3000, 6000, -500))
    assert not cfg.in_bed((3000.5, 0, 0)) and not cfg.in_bed((0, -1, 0)) and not cfg.in_bed((0, 0, 1))
    with pytest.raises(SimConfigError, match="device_"):
        SimConfig(device="farmbot")
    with pytest.raises(SimConfigError, match="mounted tool"):
        SimConfig(mounted_tool="Laser")
    with pytest.raises(SimConfigError, match="outside the bed"):
        SimConfig(start_position=(0, 0, 10))
    assert SimConfig(mounted_tool="weeder").tool("Weeder").name == "weeder"
    assert parse_time_scale("inf") == math.inf and parse_time_scale("100") == 100.0


def test_event_clock_advances_only_by_work():
    import threading
    clock = SimClock(math.inf)
    abort = threading.Event()
    assert clock.now() == 0.0
    assert clock.sleep(12.5, abort) == 12.5
    assert clock.now() == 12.5
    abort.set()
    assert clock.sleep(5, abort) == 0.0
    assert clock.now() == 12.5
    with pytest.raises(InputError):
        SimClock(0)


def test_random_source_is_the_seeded_one():
    # GardenState draws only from its own Random: the global one does not matter
    random.seed(1)
    a = GardenState(weeds=WeedModel(spawn_probability=0.5), seed=3)
    a.add_plant(500, 500)
    a.advance_to(400)
    random.seed(2)
    b = GardenState(weeds=WeedModel(spawn_probability=0.5), seed=3)
    b.add_plant(500, 500)
    b.advance_to(400)
    assert a.snapshot() == b.snapshot()


def test_bad_models_say_where():
    from farmbot_rosplan.errors import InputError
    with pytest.raises(InputError, match="MoistureModel.initial"):
        MoistureModel(initial=120)
    with pytest.raises(InputError, match="WeedModel"):
        WeedModel(spawn_probability=2)
    with pytest.raises(InputError, match="AxisMotion"):
        AxisMotion(0, 1)


def test_the_stress_measure_is_summed_once_per_simulated_time_and_follows_drying_adding_and_restoring():
    g = GardenState(MoistureModel(initial=55.0), WeedModel(spawn_probability=0.0))
    g.add_plant(100, 100)
    g.advance_to(500.0)                                    # 250 s above the threshold of 50 %, then below
    assert g.measures()["stress_plant_s"] == pytest.approx(250.0)
    assert g.measures() == g.measures()
    g.add_plant(200, 100)
    g.advance_to(600.0)
    assert g.measures()["stress_plant_s"] == pytest.approx(350.0 + 0.0)    # the new plant: 55 % - 2 % at 600 s
    state = g.to_json()
    g.advance_to(900.0)
    g.restore(state)
    assert g.measures()["stress_plant_s"] == pytest.approx(350.0)
