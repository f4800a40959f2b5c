"""Garden values, garden files and the benchmark layouts."""
import json
import math
from dataclasses import replace

import pytest

from farmbot_rosplan import paths
from farmbot_rosplan.errors import GardenError, InputError
from farmbot_rosplan.garden import (Garden, Location, Point, Tool, block_layout, garden_from_dict, garden_to_dict,
                                    load_garden, row_layout)
from farmbot_rosplan.garden.layouts import block_cell, layout, row_cell

GENESIS_SLOTS = {  # farmbot-mqtt.md: x = 6 mm, z = -340 mm
    "seederpos": 200, "posseedbin": 300, "posseedtray": 400, "wateringnozzlepos": 600,
    "soilsensorpos": 700, "weederpos": 800,
}


@pytest.mark.parametrize("name,n,per_row", [("small", 15, 5), ("large", 50, 10)])
def test_simulation_gardens(name, n, per_row):
    g = load_garden(name)
    assert g.name == name and g.distance_metric == "euclidean" and g.service_distance is None
    assert g.position_names == tuple(f"position{i}" for i in range(1, n + 1))
    assert (g.bed.x, g.bed.y) == (6000, 1800)
    assert g.home == Location("home", Point(0, 0, 0))
    # rows as thesis Fig. 31: position1.. bottom row left to right, then the next row up
    rows = [g.positions[i:i + per_row] for i in range(0, n, per_row)]
    for lower, upper in zip(rows, rows[1:]):
        assert lower[0].point.y < upper[0].point.y
    for row in rows:
        assert len({p.point.y for p in row}) == 1
        xs = [p.point.x for p in row]
        assert xs == sorted(xs) and len(set(xs)) == len(xs)
    for loc in g.locations:
        assert 0 <= loc.point.x <= g.bed.x and 0 <= loc.point.y <= g.bed.y
    slots = {t.slot.name: t.slot.point for t in g.tools}
    slots[g.seed_tray.name] = g.seed_tray.point
    slots[g.seed_bin.name] = g.seed_bin.point
    assert {k: v.y for k, v in slots.items()} == GENESIS_SLOTS
    assert all(v.x == 6 and v.z == -340 for v in slots.values())
    assert {t.name: t.rack for t in g.tools} == {
        "seeder": "seederrack", "wateringnozzle": "wateringnozzlerack", "weeder": "weederrack",
        "soilsensor": "soilsensorrack"}
    assert g.tool("wateringnozzle").display_name == "Watering Nozzle"


def test_euclidean_distance_rounded_and_symmetric():
    g = load_garden("small")
    a, b = g.location("position1").point, g.location("position7").point
    assert g.distance("position1", "position7") == round(math.hypot(a.x - b.x, a.y - b.y))
    # the slot's z (-340) is not travel: distances are in the bed's plane as in thesis VIII-A
    assert g.distance("home", "seederpos") == round(math.hypot(6, 200))
    names = [l.name for l in g.locations]
    for x in names:
        assert g.distance(x, x) == 0
        for y in names:
            assert isinstance(g.distance(x, y), int)
            assert g.distance(x, y) == g.distance(y, x)
    with pytest.raises(GardenError, match="no location nowhere"):
        g.distance("home", "nowhere")


def test_row_layout_rows_of_nine():
    assert [row_cell(k) for k in (0, 8, 9, 17, 49)] == [(0, 0), (8, 0), (0, 1), (8, 1), (4, 5)]
    g = row_layout(50)
    assert g.distance_metric == "manhattan" and len(g.positions) == 50
    assert g.location("position10").point == Point(0, 1, 0)
    assert g.distance("position1", "position11") == 2  # (0,0) -> (1,1)


def test_block_layout_nine_by_three_top_down_left_right():
    # inside a block: column by column, each column top to bottom
    assert [block_cell(k) for k in range(7)] == [(0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (1, 2), (2, 0)]
    assert block_cell(26) == (8, 2)  # the block's last cell
    assert block_cell(27) == (0, 3)  # the next block starts below
    g = block_layout(50)
    assert g.location("position28").point == Point(0, 3, 0)
    assert g.location("position50").point == Point(7, 4, 0)
    assert g.distance("position1", "position4") == 1
    assert g.distance("position3", "position28") == 1


@pytest.mark.parametrize("make", [row_layout, block_layout])
def test_benchmark_distances_to_tools_are_one(make):
    g = make(20)
    for service in ("home", "wateringnozzlepos", "seederpos", "posseedtray", "posseedbin"):
        for p in g.position_names:
            assert g.distance(service, p) == g.distance(p, service) == 1
    assert g.distance("home", "weederpos") == 1
    assert layout("row", 20) == g if make is row_layout else layout("block", 20) == g


@pytest.mark.parametrize("bad", [0, -1, 2.5, True])
def test_layout_size_checked(bad):
    with pytest.raises(GardenError):
        block_layout(bad)
    with pytest.raises(GardenError, match="unknown layout"):
        layout("spiral", 3)


@pytest.mark.parametrize("name", ["small", "large", "scenarios"])
def test_dict_round_trip(name):
    g = load_garden(name)
    assert garden_from_dict(json.loads(json.dumps(garden_to_dict(g)))) == g


def _write(tmp_path, data, name="g.json"):
    path = tmp_path / name
    path.write_text(json.dumps(data) if not isinstance(data, str) else data)
    return path


def _small_dict():
    return json.loads((paths.GARDENS_DIR / "small.json").read_text())


@pytest.mark.parametrize("change,field", [
    (lambda d: d["positions"][3].pop("x"), "positions[3].x: missing"),
    (lambda d: d["positions"][2].__setitem__("y", "a"), 'positions[2].y: expected a number, got "a"'),
    (lambda d: d["tools"][1]["slot"].__setitem__("name", 3), "tools[1].slot.name: expected str"),
    (lambda d: d.pop("seed_bin"), "seed_bin: missing"),
    (lambda d: d["home"].__setitem__("x", True), "home.x: expected a number"),
    (lambda d: d.__setitem__("distance_metric", "taxicab"), "distance_metric"),
    (lambda d: d["positions"].append(dict(d["positions"][0])), "location position1 appears twice"),
    (lambda d: d["positions"][0].__setitem__("x", 7000), "outside the bed"),
    (lambda d: d["positions"][0].__setitem__("name", "Position 1"), "lower-case PDDL name"),
    (lambda d: d.__setitem__("positions", {}), "positions: expected list"),
])
def test_loader_errors_name_file_and_field(tmp_path, change, field):
    data = _small_dict()
    change(data)
    path = _write(tmp_path, data)
    with pytest.raises(GardenError) as err:
        load_garden(path)
    assert isinstance(err.value, InputError) and err.value.source == str(path)
    assert field in str(err.value)
    assert str(err.value).startswith(f"{path}: ")


def test_loader_bad_json_and_missing_file(tmp_path):
    path = _write(tmp_path, '{\n  "name": "x",\n  oops\n}')
    with pytest.raises(GardenError) as err:
        load_garden(path)
    assert err.value.line == 3 and "invalid JSON" in err.value.reason
    with pytest.raises(GardenError, match="no such garden file") as err:
        load_garden("nonexistent")
    assert err.value.source.endswith("common/gardens/nonexistent.json")


def test_values_are_checked_when_built():
    g = load_garden("small")
    with pytest.raises(GardenError):
        Point(float("nan"), 0)
    with pytest.raises(GardenError):
        Location("Home", Point(0, 0))
    with pytest.raises(GardenError):
        Tool("seeder", "", g.tools[0].slot, "seederrack")
    with pytest.raises(GardenError, match="at least one"):
        replace(g, positions=())
    with pytest.raises(GardenError, match="service_distance"):
        replace(g, service_distance=-1)
    with pytest.raises(GardenError, match="seederpos appears twice"):
        replace(g, tools=g.tools + g.tools[:1])
    assert g.plant_name("position7") == "plant7" and g.seed_name("position7") == "seed7"
    with pytest.raises(GardenError):
        g.plant_name("home")
    assert isinstance(g, Garden)


# --- issue 12, items 6 and 7: names the planners read, z the gantry reaches ---------------------
@pytest.mark.parametrize("change,field", [
    (lambda d: d["positions"][1].__setitem__("name", "pos.1"),
     'positions[1].name: "pos.1" is not a lower-case PDDL name'),
    (lambda d: d["positions"][0].__setitem__("name", "9pos"),
     'positions[0].name: "9pos" is not a lower-case PDDL name'),
    (lambda d: d["positions"][0].__setitem__("name", "pos@1"), "positions[0].name"),
    (lambda d: d["positions"][0].__setitem__("name", ""), "positions[0].name"),
    (lambda d: d["home"].__setitem__("name", "ho(me"), "home.name"),
    (lambda d: d["tools"][0].__setitem__("name", "seed er"), "tools[0].name"),
    (lambda d: d["tools"][0].__setitem__("rack", "rack;1"), "tools[0].rack"),
    (lambda d: d.__setitem__("name", "my garden"), "name: "),
    (lambda d: d["positions"][2].__setitem__("z", 50), "positions[2]: location position3 z = 50 is outside the gantry"),
    (lambda d: d["tools"][1]["slot"].__setitem__("z", -501), "tools[1].slot: location"),
    (lambda d: (d["bed"].__setitem__("z", 300), d["positions"][0].__setitem__("z", -301)), "down to -300"),
])
def test_names_that_are_not_pddl_names_and_unreachable_z_are_refused_at_load(tmp_path, change, field):
    data = _small_dict()
    change(data)
    path = _write(tmp_path, data)
    with pytest.raises(GardenError) as err:
        load_garden(path)
    assert err.value.source == str(path)
    assert field in str(err.value)


def test_z_within_reach_is_accepted(tmp_path):
    data = _small_dict()
    data["positions"][0]["z"] = -500
    data["positions"][1]["z"] = 0
    assert load_garden(_write(tmp_path, data)).positions[0].point.z == -500
    data["bed"]["z"] = 800
    data["positions"][0]["z"] = -800
    assert load_garden(_write(tmp_path, data)).z_travel == 800


def test_prepare_world_and_generate_problem_fail_on_a_bad_garden(tmp_path, capsys):
    """They used to exit 0 with unreadable PDDL; farm.launch then started every node."""
    from farmbot_rosplan.cli import generate_problem, prepare_world
    data = _small_dict()
    data["positions"][1]["name"] = "pos.1"
    path = _write(tmp_path, data)
    out = tmp_path / "w.pddl"
    assert prepare_world.main(["--what", "problem", "--garden", str(path), "-o", str(out)]) != 0
    assert f"{path}: positions[1].name" in capsys.readouterr().err
    assert not out.exists()
    assert prepare_world.main(["--what", "app", "--garden", str(path), "-o", str(tmp_path / "a.json")]) != 0
    code = generate_problem.main(["--garden", str(path), "--task", "watering", "-o", str(out)])
    assert code != 0 and not out.exists()


def test_a_garden_without_tools_names_the_file_and_the_field(tmp_path):
    """Issue 22 item 7: it said only 'garden small has no location seederpos'."""
    import json as _json
    from farmbot_rosplan import paths as _paths
    from farmbot_rosplan.garden import load_garden as _load
    data = _json.loads((_paths.GARDENS_DIR / "small.json").read_text())
    data["tools"] = []
    path = tmp_path / "notools.json"
    path.write_text(_json.dumps(data))
    with pytest.raises(GardenError, match=f"^{path}: tools: empty; the domains need the tool bay: seeder"):
        _load(path)
