"""The simulated garden: plants with soil moisture (thesis VIII-B3) and weeds
spawned around them (thesis VIII-B4, Algorithm 4). Pure and deterministic: it
changes only through ``advance_to(sim_time)`` and the device's actions, and
draws randomness from one seeded ``random.Random``.

Moisture is a percentage (0-100). Through the soil sensor (analog pin 59) it
reads as ``round(moisture / 100 * 1023)``: 0 = dry, 1023 = saturated; the
FarmBot action interface turns the reading back into % with the same map
(both in ``farmbot_rosplan.farmbot.constants``).

Soil (issue 21): water raises a plant's moisture in proportion to the
millilitres, ``ml / ml_per_percent``, up to its soil's maximum (saturation);
what would go above runs off and is counted as ``runoff_ml``, as is water
dispensed where no plant is. Each plant dries at its own soil's rate (its
crop's, ``Soil.of(crop)``; the thesis's 0.02 %/s by default). The thesis's
fixed watering (``water``) is ``per_watering`` % of the default soil, 100 ml:
+10 % as in the thesis's runs. The garden integrates the measures of a run:
``stress_plant_s`` (plant-seconds below the plant's threshold), ``water_ml``
(dispensed) and ``runoff_ml`` (lost), exactly (drying is linear).

Algorithm 4 in the thesis spawns a weed when ``random > spawn_rate``, which
would spawn with probability 0.9 for spawn_rate 0.1; the text means a
probability, so a weed is spawned when ``random < spawn_probability``.
"""
from __future__ import annotations

import base64
import math
import random
from array import array
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

from farmbot_rosplan.errors import InputError


@dataclass(frozen=True)
class MoistureModel:
    initial: float = 20.0          # % when a plant appears
    loss_per_second: float = 0.02  # % lost per simulated second
    threshold: float = 50.0        # below it a plant needs water
    per_watering: float = 10.0     # % added by one watering (of the default soil)
    minimum: float = 0.0
    maximum: float = 100.0
    ml_per_percent: float = 10.0   # ml that raise the default soil by 1 % (a thesis watering: 100 ml)

    def __post_init__(self) -> None:
        if not self.minimum <= self.initial <= self.maximum:
            raise InputError(f"initial moisture {self.initial} outside [{self.minimum}, {self.maximum}]",
                             "MoistureModel.initial")
        if self.loss_per_second < 0 or self.per_watering < 0:
            raise InputError("moisture loss and watering gain must not be negative", "MoistureModel")
        if not self.ml_per_percent > 0:
            raise InputError(f"ml_per_percent must be > 0, not {self.ml_per_percent}", "MoistureModel.ml_per_percent")

    @property
    def watering_ml(self) -> float:
        """Millilitres of one thesis watering (``water``): per_watering % of the default soil."""
        return self.per_watering * self.ml_per_percent

    def soil(self) -> "Soil":
        """The soil of a plant with no crop: this model's (the thesis's by default)."""
        return Soil(self.threshold, self.maximum, self.ml_per_percent, self.loss_per_second)


@dataclass(frozen=True)
class Soil:
    """The soil around one plant: threshold and maximum (%), ml per %, drying (%/s)."""

    threshold: float
    maximum: float
    ml_per_percent: float
    loss_per_second: float

    def __post_init__(self) -> None:
        values = (self.threshold, self.maximum, self.ml_per_percent, self.loss_per_second)
        if not all(isinstance(v, (int, float)) and math.isfinite(v) and v >= 0 for v in values) \
                or self.ml_per_percent <= 0 or self.threshold > self.maximum:
            raise InputError(f"soil needs finite values >= 0, ml_per_percent > 0 and threshold <= maximum: {self}",
                             "Soil")

    @classmethod
    def of(cls, crop) -> "Soil":
        """The soil a crop wants (a ``farmbot_rosplan.garden.crops.Crop``)."""
        return cls(crop.threshold, crop.maximum, crop.ml_per_percent, crop.loss_per_second)

    def to_json(self) -> list:
        return [self.threshold, self.maximum, self.ml_per_percent, self.loss_per_second]


@dataclass(frozen=True)
class WeedModel:
    period: float = 20.0              # simulated seconds between spawn rounds (3 per minute)
    spawn_probability: float = 0.1    # per plant per round
    spawn_radius: float = 100.0       # mm around the plant
    weed_radius: float = 15.0         # mm, size reported with the weed point

    def __post_init__(self) -> None:
        if self.period <= 0 or not 0 <= self.spawn_probability <= 1 or self.spawn_radius < 0:
            raise InputError(f"period must be > 0, probability in [0, 1], radius >= 0: {self}", "WeedModel")



@dataclass
class SimPlant:
    id: int
    x: float
    y: float
    moisture: float
    weeds: List[int] = field(default_factory=list)
    soil: Optional[Soil] = None  # None: the garden's default soil
    stress_s: float = 0.0        # seconds spent below its threshold


@dataclass(frozen=True)
class Weed:
    id: int
    x: float
    y: float
    radius: float
    plant_id: int

    def point(self) -> dict:
        """As the web app stores a detected weed."""
        return {"id": self.id, "pointer_type": "Weed", "x": round(self.x, 1), "y": round(self.y, 1),
                "z": 0, "radius": self.radius, "plant_id": self.plant_id}


class GardenState:
    """Plants, their moisture, and weeds; time advances only through ``advance_to``."""

    def __init__(self, moisture: MoistureModel = MoistureModel(), weeds: WeedModel = WeedModel(),
                 seed: int = 0, bed: Optional[Tuple[float, float]] = None,
                 soils: Tuple[Tuple[Tuple[float, float], Soil], ...] = (), soil_radius: float = 50.0):
        """``soils``: ((x, y), Soil) of the places whose crop is known (a plant that grows within
        ``soil_radius`` of one has its soil); elsewhere the default soil, ``moisture.soil()``."""
        self.moisture_model = moisture
        self.weed_model = weeds
        self.rng = random.Random(seed)
        self.bed = bed
        self.soils = tuple(soils)
        self.soil_radius = soil_radius
        self.default_soil = moisture.soil()
        self.time = 0.0
        self.plants: Dict[int, SimPlant] = {}
        self.weeds: Dict[int, Weed] = {}
        self.water_ml = 0.0
        self.runoff_ml = 0.0
        self._next_plant = 1
        self._next_weed = 1
        self._rounds = 0
        #: the chunks (PLANTS_CHUNK / WEEDS_CHUNK + str(id // CHUNK)) changed since ``to_parts`` last
        #: took them: a plant added or its weeds changed, a weed grown or pulled
        self._dirty: set = set()
        self._rng_saved: Optional[tuple] = None
        #: the plants' stress summed (measures), None once drying or a restore changed it
        self._stress_sum: Optional[float] = None

    # --- changes -------------------------------------------------------------
    def add_plant(self, x: float, y: float, soil: Optional[Soil] = None) -> SimPlant:
        soil = soil or self._soil_at(float(x), float(y))
        plant = SimPlant(self._next_plant, float(x), float(y), self.moisture_model.initial,
                         soil=None if soil == self.default_soil else soil)
        self.plants[plant.id] = plant
        self._next_plant += 1
        self._stress_sum = None
        self._dirty.add(_chunk(PLANTS_CHUNK, plant.id))
        return plant

    def soil_of(self, plant: SimPlant) -> Soil:
        return plant.soil or self.default_soil

    def advance_to(self, t: float) -> bool:
        """Let simulated time run to ``t``: moisture drops, spawn rounds happen
        at every multiple of the weed period. Returns True if weeds appeared."""
        if t <= self.time:
            return False
        spawned = False
        period = self.weed_model.period
        while (self._rounds + 1) * period <= t:
            round_time = (self._rounds + 1) * period
            self._dry(round_time - self.time)
            self.time = round_time
            self._rounds += 1
            spawned |= self._spawn_round()
        self._dry(t - self.time)
        self.time = t
        return spawned

    def water(self, x: float, y: float, radius: float) -> Optional[SimPlant]:
        """One thesis watering (``MoistureModel.watering_ml``) at (x, y)."""
        return self.water_ml_at(x, y, radius, self.moisture_model.watering_ml)

    def water_ml_at(self, x: float, y: float, radius: float, ml: float) -> Optional[SimPlant]:
        """``ml`` millilitres dispensed at (x, y): the nearest plant within ``radius`` gains
        ``ml / ml_per_percent`` % up to its soil's maximum; the rest runs off (all of it
        when no plant is near)."""
        if isinstance(ml, bool) or not isinstance(ml, (int, float)) or not math.isfinite(ml) or ml < 0:
            raise InputError(f"water amount {ml!r} ml is not a finite number >= 0", "GardenState.water_ml_at")
        plant = self.plant_near(x, y, radius)
        self.water_ml += ml
        if plant is None:
            self.runoff_ml += ml
            return None
        soil = self.soil_of(plant)
        room_ml = max(0.0, soil.maximum - plant.moisture) * soil.ml_per_percent
        taken = min(ml, room_ml)
        plant.moisture = min(soil.maximum, plant.moisture + taken / soil.ml_per_percent)
        self.runoff_ml += ml - taken
        return plant

    def measures(self) -> Dict[str, float]:
        """What the run has cost the plants so far: stress_plant_s (plant-seconds below their
        threshold), water_ml (dispensed) and runoff_ml (of it, lost)."""
        if self._stress_sum is None:     # the status asks several times a request, at one time
            self._stress_sum = sum(p.stress_s for p in self.plants.values())
        return {"stress_plant_s": self._stress_sum, "water_ml": self.water_ml, "runoff_ml": self.runoff_ml}

    def remove_weed_near(self, x: float, y: float, reach: float) -> Optional[Weed]:
        """The nearest weed whose circle is within ``reach`` of (x, y) is pulled out."""
        best = None
        for weed in self.weeds.values():
            d = math.hypot(weed.x - x, weed.y - y)
            if d <= reach + weed.radius and (best is None or d < best[0]):
                best = (d, weed)
        if best is None:
            return None
        weed = best[1]
        del self.weeds[weed.id]
        self._dirty.add(_chunk(WEEDS_CHUNK, weed.id))
        plant = self.plants.get(weed.plant_id)
        if plant is not None and weed.id in plant.weeds:
            plant.weeds.remove(weed.id)
            self._dirty.add(_chunk(PLANTS_CHUNK, plant.id))
        return weed

    def spawn_rounds(self, rounds: int, probability: Optional[float] = None) -> int:
        """Run ``rounds`` spawn rounds now, with ``probability`` (default: the
        model's), without advancing time; returns how many weeds grew. For
        staging a garden in tests and benchmarks."""
        if rounds < 0 or (probability is not None and not 0 <= probability <= 1):
            raise InputError(f"rounds must be >= 0 and probability in [0, 1]: {rounds}, {probability}",
                             "GardenState.spawn_rounds")
        before = len(self.weeds)
        for _ in range(rounds):
            self._spawn_round(probability)
        return len(self.weeds) - before

    # --- queries -------------------------------------------------------------
    def plant_near(self, x: float, y: float, radius: float) -> Optional[SimPlant]:
        best = None
        for plant in self.plants.values():
            d = math.hypot(plant.x - x, plant.y - y)
            if d <= radius and (best is None or d < best[0]):
                best = (d, plant)
        return best[1] if best else None

    def weeds_near(self, x: float, y: float, radius: float) -> Tuple[Weed, ...]:
        return tuple(sorted((w for w in self.weeds.values() if math.hypot(w.x - x, w.y - y) <= radius),
                            key=lambda w: w.id))

    def counts(self) -> dict:
        """How many plants and weeds: a size that does not grow with the garden."""
        return {"plants_count": len(self.plants), "weeds_count": len(self.weeds)}

    def snapshot(self, weeds: bool = True) -> dict:
        """Plants (with their weeds' ids) and every standing weed; ``weeds=False``:
        counts instead of the weeds, a size that does not grow with them."""
        if not weeds:
            return {"plants": [{"id": p.id, "x": p.x, "y": p.y, "moisture": round(p.moisture, 3),
                                "weeds_count": len(p.weeds)} for p in self.plants.values()],
                    **self.counts()}
        return {
            "plants": [{"id": p.id, "x": p.x, "y": p.y, "moisture": round(p.moisture, 3),
                        "weeds": list(p.weeds)} for p in self.plants.values()],
            "weeds": [w.point() for w in self.weeds.values()],
            **self.counts(),
        }

    def to_json(self) -> dict:
        """Everything that makes this garden go on as it would have: plants, weeds, time,
        spawn rounds, the next ids and the random generator's state (for the farm store)."""
        version, internal, gauss = self.rng.getstate()
        return {"time": self.time, "rounds": self._rounds, "next_plant": self._next_plant,
                "next_weed": self._next_weed, "rng": [version, list(internal), gauss],
                "plants": [[p.id, p.x, p.y, p.moisture, list(p.weeds)] for p in self.plants.values()],
                "weeds": [[w.id, w.x, w.y, w.radius, w.plant_id] for w in self.weeds.values()],
                # issue 21, beside "plants" so that its five fields stay what readers unpack
                "stress_s": [[p.id, p.stress_s] for p in self.plants.values()],
                "soils": [[p.id, p.soil.to_json()] for p in self.plants.values() if p.soil],
                "water_ml": self.water_ml, "runoff_ml": self.runoff_ml}

    def restore(self, data: dict) -> None:
        """Back to a ``to_json`` state (the models stay this garden's). All or nothing:
        InputError on a malformed state, and the garden is unchanged."""
        try:
            version, internal, gauss = data["rng"]
            rng = random.Random()
            rng.setstate((int(version), tuple(int(v) for v in internal), gauss))
            # a state from before issue 21 has no stress_s, soils, water_ml or runoff_ml
            stress = {int(i): float(v) for i, v in data.get("stress_s", ())}
            soils = {int(i): Soil(*(float(v) for v in soil)) for i, soil in data.get("soils", ())}
            plants = {int(i): SimPlant(int(i), float(x), float(y), float(m), [int(w) for w in weeds],
                                       soils.get(int(i)), stress.get(int(i), 0.0))
                      for i, x, y, m, weeds in data["plants"]}
            weeds = {int(i): Weed(int(i), float(x), float(y), float(r), int(p)) for i, x, y, r, p in data["weeds"]}
            values = (float(data["time"]), int(data["rounds"]), int(data["next_plant"]), int(data["next_weed"]))
            water = (float(data.get("water_ml", 0.0)), float(data.get("runoff_ml", 0.0)))
        except (KeyError, TypeError, ValueError, InputError) as err:
            raise InputError(f"malformed simulated garden state: {err!r}", "GardenState.restore") from None
        self.rng, self.plants, self.weeds = rng, plants, weeds
        self.time, self._rounds, self._next_plant, self._next_weed = values
        self.water_ml, self.runoff_ml = water
        self._dirty = {_chunk(PLANTS_CHUNK, i) for i in plants} | {_chunk(WEEDS_CHUNK, i) for i in weeds}
        self._rng_saved = self._stress_sum = None

    def to_parts(self, everything: bool = False) -> Tuple[dict, Dict[str, dict]]:
        """``to_json`` in parts, for a store that rewrites only what changed (issue 20): (the
        small state, every plant's moisture and stress packed as float64 arrays, which change
        with every simulated second; {chunk name: its plants or weeds} of the chunks changed
        since the last call, every chunk with ``everything``, and ``RNG_CHUNK`` when a spawn
        round drew from the random generator). ``join_parts`` puts them back together; a
        chunk of ``CHUNK`` ids is rewritten when one of its plants or weeds changed."""
        plants = list(self.plants.values())      # in the order of their ids, as they were added
        main = {"time": self.time, "rounds": self._rounds, "next_plant": self._next_plant,
                "next_weed": self._next_weed, "water_ml": self.water_ml, "runoff_ml": self.runoff_ml,
                "moisture": _pack("d", [p.moisture for p in plants]),
                "stress_s": _pack("d", [p.stress_s for p in plants])}
        names = (set(_chunk_names(main)) | self._dirty) if everything else self._dirty
        self._dirty = set()
        chunks: Dict[str, dict] = {}
        rng = self.rng.getstate()            # 625 numbers, changed only by a spawn round
        if everything or rng != self._rng_saved:
            version, internal, gauss = self._rng_saved = rng
            chunks[RNG_CHUNK] = {"rng": [version, list(internal), gauss]}
        for name in names:
            if name == RNG_CHUNK:
                continue
            k = int(name.rsplit("/", 1)[1])
            ids = range(k * CHUNK, (k + 1) * CHUNK)
            if name.startswith(PLANTS_CHUNK):
                mine = [self.plants[i] for i in ids if i in self.plants]
                chunks[name] = {"plants": [[p.id, p.x, p.y, list(p.weeds)] for p in mine],
                                "soils": [[p.id, p.soil.to_json()] for p in mine if p.soil]}
            else:
                chunks[name] = {"weeds": [[w.id, w.x, w.y, w.radius, w.plant_id]
                                          for w in (self.weeds.get(i) for i in ids) if w is not None]}
        return main, chunks

    # --- internals -----------------------------------------------------------
    def _soil_at(self, x: float, y: float) -> Soil:
        best = None
        for (sx, sy), soil in self.soils:
            d = math.hypot(sx - x, sy - y)
            if d <= self.soil_radius and (best is None or d < best[0]):
                best = (d, soil)
        return best[1] if best else self.default_soil

    def _dry(self, dt: float) -> None:
        if dt <= 0:
            return
        self._stress_sum = None
        floor = self.moisture_model.minimum
        for plant in self.plants.values():
            soil = self.soil_of(plant)
            start = plant.moisture
            # linear drying: the time below the threshold within dt is exact
            if start < soil.threshold:
                plant.stress_s += dt
            elif soil.loss_per_second > 0:
                plant.stress_s += max(0.0, dt - (start - soil.threshold) / soil.loss_per_second)
            plant.moisture = max(floor, start - soil.loss_per_second * dt)

    def _spawn_round(self, probability: Optional[float] = None) -> bool:
        spawned = False
        wm = self.weed_model
        p_spawn = wm.spawn_probability if probability is None else probability
        for plant in sorted(self.plants.values(), key=lambda p: p.id):
            if self.rng.random() < p_spawn:
                # uniform in the disc (Unity's Random.insideUnitCircle * r)
                r = wm.spawn_radius * math.sqrt(self.rng.random())
                a = self.rng.uniform(0.0, 2.0 * math.pi)
                x, y = plant.x + r * math.cos(a), plant.y + r * math.sin(a)
                if self.bed is not None:
                    x = min(max(x, 0.0), self.bed[0])
                    y = min(max(y, 0.0), self.bed[1])
                weed = Weed(self._next_weed, x, y, wm.weed_radius, plant.id)
                self._next_weed += 1
                self.weeds[weed.id] = weed
                plant.weeds.append(weed.id)
                self._dirty.update((_chunk(WEEDS_CHUNK, weed.id), _chunk(PLANTS_CHUNK, plant.id)))
                spawned = True
        return spawned


#: the names of the stored chunks of ``GardenState.to_parts``: PLANTS_CHUNK + str(id // CHUNK)
PLANTS_CHUNK, WEEDS_CHUNK, CHUNK = "plants/", "weeds/", 100
#: the stored chunk of the random generator's state
RNG_CHUNK = "rng"


def _chunk(prefix: str, ident: int) -> str:
    return f"{prefix}{ident // CHUNK}"


def _chunk_names(main: dict) -> List[str]:
    """Every chunk a garden with these next ids can have (the empty ones are stored empty)."""
    return [f"{prefix}{k}" for prefix, nxt in ((PLANTS_CHUNK, main["next_plant"]), (WEEDS_CHUNK, main["next_weed"]))
            for k in range((int(nxt) - 1) // CHUNK + 1)]


def _pack(code: str, values) -> str:
    return base64.b64encode(array(code, values).tobytes()).decode("ascii")


def _unpack(code: str, text: str) -> List:
    values = array(code)
    values.frombytes(base64.b64decode(text.encode("ascii"), validate=True))
    return values.tolist()


def join_parts(main: dict, chunks: Dict[str, dict]) -> dict:
    """``to_parts``'s (main, chunks) as one ``to_json`` state (``GardenState.restore`` reads it).
    InputError when they do not fit together."""
    try:
        moisture, stress = _unpack("d", main["moisture"]), _unpack("d", main["stress_s"])
        rng = chunks[RNG_CHUNK]["rng"]
        rows, soils, weeds = {}, [], []
        for name in _chunk_names(main):      # a chunk outside them is another garden's, left over
            chunk = chunks.get(name) or {}
            if name.startswith(PLANTS_CHUNK):
                rows.update((int(r[0]), r) for r in chunk.get("plants", ()))
                soils += chunk.get("soils", [])
            else:
                weeds += chunk.get("weeds", [])
        ids = sorted(rows)
        if not len(ids) == len(moisture) == len(stress):
            raise ValueError(f"{len(ids)} plants, {len(moisture)} moisture and {len(stress)} stress values")
        plants = []
        for i, m in zip(ids, moisture):
            pid, x, y, ws = rows[i]
            plants.append([pid, x, y, m, ws])
    except (KeyError, TypeError, ValueError, IndexError) as err:
        raise InputError(f"stored simulated garden in parts does not fit together: {err!r}",
                         "garden_state.join_parts") from None
    state = {k: v for k, v in main.items() if k not in ("moisture", "stress_s")}
    return dict(state, rng=rng, plants=plants, weeds=sorted(weeds), stress_s=[[i, v] for i, v in zip(ids, stress)],
                soils=soils)
