"""Crops (common/crops.json) and the crop a garden position names (issue 21, item 1)."""
import json

import pytest

from farmbot_rosplan.errors import GardenError
from farmbot_rosplan.garden import garden_from_dict, garden_to_dict, load_garden
from farmbot_rosplan.garden.crops import DEFAULT_CROP, Crop, crops_from_dict, load_crops
from farmbot_rosplan.sim.garden_state import MoistureModel


def test_shipped_table_and_the_thesis_default():
    table = load_crops()
    assert {"carrot", "lettuce", "tomato", DEFAULT_CROP} <= set(table.names)
    default, thesis = table.crop(None), MoistureModel()
    assert default == table.crop(DEFAULT_CROP)
    # no crop = the thesis's model (section VIII-B3)
    assert (default.threshold, default.loss_per_second, default.maximum) == (
        thesis.threshold, thesis.loss_per_second, thesis.maximum)
    carrot = table.crop("Carrot")
    assert carrot.threshold <= carrot.target <= carrot.maximum
    assert carrot.water_ml(carrot.target - 2.5) == pytest.approx(2.5 * carrot.ml_per_percent)
    assert carrot.water_ml(carrot.target + 1) == 0


def _garden_with(crops):
    data = garden_to_dict(load_garden("small"))
    for index, crop in crops.items():
        data["positions"][index]["crop"] = crop
    return data


def test_positions_name_their_crop_and_round_trip():
    garden = garden_from_dict(_garden_with({0: "carrot", 3: "Lettuce"}))
    assert garden.crops == (("position1", "carrot"), ("position4", "lettuce"))
    assert garden.crop_of("position4") == "lettuce" and garden.crop_of("position2") is None
    assert garden_from_dict(garden_to_dict(garden)) == garden
    assert garden_to_dict(garden)["positions"][0]["crop"] == "carrot"
    assert "crop" not in garden_to_dict(garden)["positions"][1]


@pytest.mark.parametrize("name", ["small", "large"])
def test_thesis_gardens_keep_the_default(name):
    garden = load_garden(name)
    assert garden.crops == ()
    assert all(garden.crop_of(p) is None for p in garden.position_names)
    assert "crop" not in json.dumps(garden_to_dict(garden))


def test_a_crop_missing_from_the_table_is_refused_naming_position_and_crop(tmp_path):
    path = tmp_path / "garden.json"
    path.write_text(json.dumps(_garden_with({0: "carrot", 6: "cabbage"})))
    with pytest.raises(GardenError) as err:
        load_garden(path)
    text = str(err.value)
    assert text.startswith(f"{path}: positions[6] (position7): crop 'cabbage' is not in the crop table")
    assert "carrot" in text.split("known crops:")[1]
    with pytest.raises(GardenError, match=r"positions\[2\]\.crop: .* is not a lower-case PDDL name"):
        garden_from_dict(_garden_with({2: "big tomato"}))


def test_a_table_of_ones_own(tmp_path):
    table = crops_from_dict({"crops": {"default": {"threshold": 50, "target": 60, "maximum": 100,
                                                   "ml_per_percent": 10, "loss_per_second": 0.02},
                                       "kale": {"threshold": 40, "target": 55, "maximum": 80,
                                                "ml_per_percent": 15, "loss_per_second": 0.01}}})
    assert garden_from_dict(_garden_with({0: "kale"}), table).crop_of("position1") == "kale"
    with pytest.raises(GardenError, match="crop 'carrot' is not in the crop table"):
        garden_from_dict(_garden_with({0: "carrot"}), table)


def test_bad_tables_are_refused(tmp_path):
    good = {"threshold": 50, "target": 60, "maximum": 100, "ml_per_percent": 10, "loss_per_second": 0.02}
    with pytest.raises(GardenError, match="no 'default' crop"):
        crops_from_dict({"crops": {"kale": good}})
    with pytest.raises(GardenError, match="crops.kale: missing target"):
        crops_from_dict({"crops": {"default": good, "kale": {k: v for k, v in good.items() if k != "target"}}})
    with pytest.raises(GardenError, match="threshold <= target <= maximum"):
        Crop("kale", threshold=70, target=60, maximum=100, ml_per_percent=10, loss_per_second=0.02)
    with pytest.raises(GardenError, match="loss_per_second"):
        Crop("kale", threshold=50, target=60, maximum=100, ml_per_percent=10, loss_per_second=float("nan"))
    bad = tmp_path / "crops.json"
    bad.write_text("{")
    with pytest.raises(GardenError, match="invalid JSON") as err:
        load_crops(bad)
    assert err.value.source == str(bad)
