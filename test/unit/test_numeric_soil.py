"""The simulator's soil (issue 21): water in ml, saturation and runoff, drying per crop, the run's measures."""
import pytest

from farmbot_rosplan.errors import InputError
from farmbot_rosplan.garden import garden_from_dict, garden_to_dict, load_garden
from farmbot_rosplan.garden.crops import load_crops
from farmbot_rosplan.sim.config import SimConfig
from farmbot_rosplan.sim.garden_state import GardenState, MoistureModel, Soil, WeedModel

NO_WEEDS = WeedModel(spawn_probability=0.0)


def test_the_thesis_watering_stays_plus_ten_percent():
    g = GardenState(MoistureModel(), NO_WEEDS)
    p = g.add_plant(100, 100)
    assert p.moisture == 20.0 and g.soil_of(p) == MoistureModel().soil()
    assert g.water(100, 100, 50) is p
    assert p.moisture == pytest.approx(30.0)  # thesis VIII-B3: +10 % per watering
    assert g.measures() == {"stress_plant_s": 0.0, "water_ml": 100.0, "runoff_ml": 0.0}


def test_water_in_proportion_to_ml_saturation_and_runoff():
    g = GardenState(MoistureModel(), NO_WEEDS)
    lettuce = Soil.of(load_crops().crop("lettuce"))
    p = g.add_plant(100, 100, soil=lettuce)
    g.water_ml_at(100, 100, 50, 250)
    assert p.moisture == pytest.approx(20 + 250 / lettuce.ml_per_percent)
    # past the maximum: the plant stops at it and the rest runs off
    g.water_ml_at(100, 100, 50, 1000)
    assert p.moisture == pytest.approx(lettuce.maximum)
    runoff = 1000 - (lettuce.maximum - 20 - 250 / lettuce.ml_per_percent) * lettuce.ml_per_percent
    assert g.measures()["water_ml"] == 1250 and g.measures()["runoff_ml"] == pytest.approx(runoff)
    # water where no plant is: all of it lost
    assert g.water_ml_at(900, 900, 50, 40) is None
    assert g.measures()["runoff_ml"] == pytest.approx(runoff + 40)
    with pytest.raises(InputError, match="not a finite number >= 0"):
        g.water_ml_at(100, 100, 50, -5)


def test_stress_is_integrated_exactly_and_drying_is_per_crop():
    g = GardenState(MoistureModel(), WeedModel(period=7.0, spawn_probability=0.0))
    dry = g.add_plant(0, 0)  # 20 %: below the threshold all along
    moist = g.add_plant(500, 0)
    moist.moisture = 52.0  # 0.02 %/s: crosses 50 % after 100 s
    tomato = g.add_plant(900, 0, soil=Soil.of(load_crops().crop("tomato")))
    tomato.moisture = 60.0
    g.advance_to(150.0)  # in steps of the weed period: still exact
    assert dry.stress_s == pytest.approx(150.0)
    assert moist.stress_s == pytest.approx(50.0)
    crop = load_crops().crop("tomato")
    assert tomato.moisture == pytest.approx(60.0 - crop.loss_per_second * 150.0)
    assert tomato.stress_s == pytest.approx(max(0.0, 150.0 - (60.0 - crop.threshold) / crop.loss_per_second))
    assert g.measures()["stress_plant_s"] == pytest.approx(dry.stress_s + moist.stress_s + tomato.stress_s)


def test_state_round_trips_with_its_measures_and_old_states_still_restore():
    soils = (((500.0, 0.0), Soil.of(load_crops().crop("carrot"))),)
    g = GardenState(MoistureModel(), NO_WEEDS, soils=soils)
    g.add_plant(0, 0)
    carrot = g.add_plant(510, 0)
    assert g.soil_of(carrot) == soils[0][1]
    g.water(510, 0, 50)
    g.advance_to(30.0)
    state = g.to_json()
    h = GardenState(MoistureModel(), NO_WEEDS)
    h.restore(state)
    assert h.measures() == g.measures() and h.to_json() == state
    assert all(len(p) == 5 for p in state["plants"])  # what readers of a stored garden unpack
    old = dict(state)
    for key in ("stress_s", "soils", "water_ml", "runoff_ml"):
        del old[key]
    h.restore(old)
    assert h.measures() == {"stress_plant_s": 0.0, "water_ml": 0.0, "runoff_ml": 0.0}


def test_the_simulated_device_gets_the_gardens_crops():
    data = garden_to_dict(load_garden("small"))
    data["positions"][1]["crop"] = "radish"
    garden = garden_from_dict(data)
    config = SimConfig.from_garden(garden, plants=garden.position_names)
    p = garden.location("position2").point
    assert config.soils == (((p.x, p.y), Soil.of(load_crops().crop("radish"))),)
    assert SimConfig.from_garden(load_garden("small")).soils == ()
