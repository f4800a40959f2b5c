; FarmBot domain with numeric moisture (PDDL 2.1 numeric fluents): the thesis's
; future work (Section IX), issue 21. The cost domain's model, with watering by
; amount instead of the thesis's fixed +10 %:
;   (moisture ?p)       the plant's soil moisture in %, written by the soil check
;   (target ?p)         the % its crop wants after a watering (common/crops.json)
;   (maximum ?p)        above it water runs off
;   (ml-per-percent ?p) millilitres that raise its soil by 1 % (its crop's water need)
;   (water-used)        millilitres the plan dispenses
;   (water-weight)      cost of one millilitre in the metric, next to move cost (mm)
; water_plant dispenses the plant's deficit, (target - moisture) * ml-per-percent,
; and brings it to its target. The metric is (total-cost): move distances plus
; (water-weight) per millilitre. Effects are evaluated in the state before the
; action (PDDL 2.1), so the increases see the moisture before the assign.
; It is planned at task level (routes/tasks.py): the planner is given it
; without `move` and `farmbot-at`, the moves are written after it and the
; route optimiser orders them; VAL checks the whole plan against this file.
; Declarations in the order every planner takes (ENHSP wants :predicates before
; :functions). See pddl/README.md.
(define (domain numeric-domain-farmbot)
  (:requirements :strips :typing :negative-preconditions :equality :numeric-fluents)
  (:types
    position plant seed weed tool toolholder seedcontainer bin - object
  )
  (:constants
    seeder wateringnozzle weeder soilsensor - tool
    seedtray - seedcontainer
    seedbin - bin
    seederrack wateringnozzlerack weederrack soilsensorrack - toolholder
    seederpos wateringnozzlepos weederpos soilsensorpos posseedtray posseedbin - position
  )
  (:predicates
    (tool-mount-free)
    (farmbot-at ?x - position)
    (carry-tool ?t - tool)
    (carry-camera)
    (tool-at ?x - position ?t - tool)
    (tool-rack-at ?tr - toolholder ?t - tool ?x - position)
    (no-plant-at ?x - position)
    (plant-at ?x - position ?p - plant)
    (checked-weed-exist ?x - position)
    ; weeds were detected around the plant at ?x (Appendix B); the action
    ; interface keeps their coordinates
    (weed-at ?x - position)
    (weed-removed ?x - position)
    (no-weed-at ?x - position)
    (carry-seed ?s - seed)
    (seeder-free)
    (container-at ?x - position ?c - seedcontainer)
    (container-has ?c - seedcontainer ?s - seed)
    (match-seed-type-n-plant-type ?s - seed ?p - plant)
    (bin-at ?x - position ?b - bin)
    (checked-moisture ?x - position ?p - plant)
    (need-water ?x - position ?p - plant)
    (not-need-water ?x - position ?p - plant)
    (watered ?x - position ?p - plant)
    ; static: plant ?p grows at ?x (the garden's layout), as in the task-level
    ; domain: place_seed grounds once per plant, not once per (position, plant)
    (plant-site ?p - plant ?x - position)
  )
  (:functions
    (move-distance ?x - position ?y - position) - number
    (total-cost) - number
    (moisture ?p - plant) - number
    (target ?p - plant) - number
    (maximum ?p - plant) - number
    (ml-per-percent ?p - plant) - number
    (water-used) - number
    (water-weight) - number
  )

  (:action move
    :parameters (?x - position ?y - position)
    :precondition (and
      (not (= ?x ?y))
      (farmbot-at ?x))
    :effect (and
      (not (farmbot-at ?x))
      (farmbot-at ?y)
      (increase (total-cost) (move-distance ?x ?y))))

  (:action pick_up_tool
    :parameters (?x - position ?t - tool)
    :precondition (and
      (tool-at ?x ?t)
      (tool-mount-free)
      (farmbot-at ?x))
    :effect (and
      (not (tool-mount-free))
      (not (tool-at ?x ?t))
      (carry-tool ?t)))

  (:action put_down_tool
    :parameters (?x - position ?t - tool ?tr - toolholder)
    :precondition (and
      (carry-tool ?t)
      (tool-rack-at ?tr ?t ?x)
      (farmbot-at ?x))
    :effect (and
      (not (carry-tool ?t))
      (tool-mount-free)
      (tool-at ?x ?t)))

  (:action drop_seed
    :parameters (?x - position ?s - seed)
    :precondition (and
      (carry-seed ?s)
      (bin-at ?x seedbin)
      (farmbot-at ?x))
    :effect (and
      (seeder-free)
      (not (carry-seed ?s))))

  (:action pick_up_seed
    :parameters (?x - position ?s - seed ?c - seedcontainer)
    :precondition (and
      (container-has ?c ?s)
      (seeder-free)
      (container-at ?x ?c)
      (farmbot-at ?x)
      (carry-tool seeder))
    :effect (and
      (not (seeder-free))
      (carry-seed ?s)
      (not (container-has ?c ?s))))

  (:action place_seed
    :parameters (?x - position ?s - seed ?p - plant)
    :precondition (and
      (no-plant-at ?x)
      (carry-seed ?s)
      (farmbot-at ?x)
      (match-seed-type-n-plant-type ?s ?p)
      (plant-site ?p ?x)
      (carry-tool seeder)
      (not (seeder-free)))
    :effect (and
      (not (carry-seed ?s))
      (not (no-plant-at ?x))
      (seeder-free)
      (plant-at ?x ?p)))

  ; The action interface adds (need-water ?x ?p) or (not-need-water ?x ?p)
  ; from the sensor reading.
  (:action check_need_water
    :parameters (?x - position ?p - plant)
    :precondition (and
      (plant-at ?x ?p)
      (farmbot-at ?x)
      (carry-tool soilsensor))
    :effect (and
      (checked-moisture ?x ?p)
      (not (watered ?x ?p))))

  ; The amount is the plant's deficit in millilitres: what brings it from its
  ; moisture to its crop's target, never past its maximum. The action interface
  ; opens the valve for that many ml at the nozzle's flow rate.
  (:action water_plant
    :parameters (?x - position ?p - plant)
    :precondition (and
      (need-water ?x ?p)
      (farmbot-at ?x)
      (plant-at ?x ?p)
      (carry-tool wateringnozzle)
      (< (moisture ?p) (target ?p))
      (<= (target ?p) (maximum ?p)))
    :effect (and
      (not (need-water ?x ?p))
      (not (checked-moisture ?x ?p))
      (watered ?x ?p)
      (increase (water-used) (* (- (target ?p) (moisture ?p)) (ml-per-percent ?p)))
      (increase (total-cost) (* (water-weight) (* (- (target ?p) (moisture ?p)) (ml-per-percent ?p))))
      (assign (moisture ?p) (target ?p))))

  ; Bookkeeping (not sent to the FarmBot): the sensor said no water needed.
  (:action skip_watering_plant
    :parameters (?x - position ?p - plant)
    :precondition (and
      (not-need-water ?x ?p)
      (plant-at ?x ?p))
    :effect (and
      (not (not-need-water ?x ?p))
      (not (checked-moisture ?x ?p))
      (watered ?x ?p)))

  ; The action interface adds (weed-at ?x) when the camera saw weeds around
  ; the plant at ?x (it keeps their coordinates), else (no-weed-at ?x).
  (:action detect_weed
    :parameters (?x - position ?p - plant)
    :precondition (and
      (carry-camera)
      (farmbot-at ?x)
      (tool-mount-free)
      (plant-at ?x ?p))
    :effect (and
      (not (weed-removed ?x))
      (checked-weed-exist ?x)))

  ; Appendix B: removes every weed detected around the plant at ?x; the
  ; action interface visits each of them with the weeder.
  (:action remove_weed
    :parameters (?x - position)
    :precondition (and
      (farmbot-at ?x)
      (carry-tool weeder)
      (weed-at ?x))
    :effect (and
      (weed-removed ?x)
      (not (weed-at ?x))
      (not (checked-weed-exist ?x))))

  ; Bookkeeping as in thesis Appendix A: the camera saw no weed at ?x.
  (:action skip_removing_weed
    :parameters (?x - position)
    :precondition (and
      (farmbot-at ?x)
      (carry-tool weeder)
      (no-weed-at ?x))
    :effect (and
      (weed-removed ?x)
      (not (no-weed-at ?x))
      (not (checked-weed-exist ?x))))
)
