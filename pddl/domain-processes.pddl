; FarmBot domain with drying as a PDDL+ process (the thesis's future work,
; Section IX: "continuous processes ... such as ... the change of moisture of
; each plant object so that the planners will be aware of those factors"),
; issue 21. The numeric domain (domain-numeric.pddl) with time:
;   (threshold ?p)        below it the plant is under water stress (its crop's)
;   (loss-per-second ?p)  % its soil dries per second (its crop's)
;   (horizon)             seconds until the plants' next visit (the APP
;                         controller measures the program's cycle and writes it
;                         before each transition; without a measurement, the
;                         time the default crop's target lasts)
;   (waited)              seconds waited for the next visit so far
; A plan tends every plant (waters it, fills it, or skips it), then
; wait_for_next_visit starts the clock: the process `drying` lowers every
; plant's moisture at its crop's rate while `time_to_next_visit` runs, until
; next_visit is due after (horizon) seconds. confirm_watered then needs each
; plant at or above its threshold: so a plan waters enough, and in time, for
; every plant that would fall below its threshold before its next visit,
; and no more (the metric weighs every millilitre). water_plant pours what
; lasts: the deficit to threshold + loss-per-second * horizon, at most the
; maximum (fill_plant fills to the maximum when not even that lasts).
; wait_for_next_visit, next_visit and the confirm actions are bookkeeping: the
; FarmBot does nothing for them (the next transitions are the wait).
; ENHSP plans it (PDDL+, its time discretised in 1 s steps: the controller
; writes (horizon) in whole seconds); VAL checks the timed plan, the drying
; included. Planned at task level, as domain-numeric.pddl.
; Declarations in the order every planner takes. See pddl/README.md.
(define (domain processes-domain-farmbot)
  (:requirements :strips :typing :negative-preconditions :equality :numeric-fluents :time)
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
    ; the plant at ?x had its water this visit (poured, or none needed)
    (tended ?x - position ?p - plant)
    ; it was filled to its maximum, which does not last until its next visit
    (filled ?x - position ?p - plant)
    ; the plan is done and time runs to the plants' next visit
    (waiting)
    ; the next visit is due: the plants' moisture then is what counts
    (visit-due)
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
    (threshold ?p - plant) - number
    (loss-per-second ?p - plant) - number
    (horizon) - number
    (waited) - number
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
  ; from the sensor reading (against the threshold now); here the planner
  ; decides from the reading and the drying until the next visit.
  (:action check_need_water
    :parameters (?x - position ?p - plant)
    :precondition (and
      (plant-at ?x ?p)
      (farmbot-at ?x)
      (carry-tool soilsensor))
    :effect (and
      (checked-moisture ?x ?p)
      (not (visit-due))
      (not (tended ?x ?p))
      (not (watered ?x ?p))))

  ; The amount is what lasts until the plant's next visit: the deficit to its
  ; threshold plus what its soil loses over (horizon) seconds, never past its
  ; maximum. The action interface pours the ml of (water-used)'s increase.
  (:action water_plant
    :parameters (?x - position ?p - plant)
    :precondition (and
      (checked-moisture ?x ?p)
      (not (waiting))
      (not (visit-due))
      (farmbot-at ?x)
      (plant-at ?x ?p)
      (carry-tool wateringnozzle)
      (< (moisture ?p) (+ (threshold ?p) (* (loss-per-second ?p) (horizon))))
      (<= (+ (threshold ?p) (* (loss-per-second ?p) (horizon))) (maximum ?p)))
    :effect (and
      (not (need-water ?x ?p))
      (not (not-need-water ?x ?p))
      (not (checked-moisture ?x ?p))
      (tended ?x ?p)
      (increase (water-used) (* (- (+ (threshold ?p) (* (loss-per-second ?p) (horizon))) (moisture ?p)) (ml-per-percent ?p)))
      (increase (total-cost) (* (water-weight) (* (- (+ (threshold ?p) (* (loss-per-second ?p) (horizon))) (moisture ?p)) (ml-per-percent ?p))))
      (assign (moisture ?p) (+ (threshold ?p) (* (loss-per-second ?p) (horizon))))))

  ; When not even the maximum lasts until the next visit: fill to the maximum
  ; (the plant falls below its threshold before then, as late as it can; a
  ; plant at its maximum gets 0 ml). A reading above the maximum whose
  ; horizon needs more than the maximum has no action: the problem is then
  ; unsolvable (the plans here never water above a maximum).
  (:action fill_plant
    :parameters (?x - position ?p - plant)
    :precondition (and
      (checked-moisture ?x ?p)
      (not (waiting))
      (not (visit-due))
      (farmbot-at ?x)
      (plant-at ?x ?p)
      (carry-tool wateringnozzle)
      (<= (moisture ?p) (maximum ?p))
      (> (+ (threshold ?p) (* (loss-per-second ?p) (horizon))) (maximum ?p)))
    :effect (and
      (not (need-water ?x ?p))
      (not (not-need-water ?x ?p))
      (not (checked-moisture ?x ?p))
      (tended ?x ?p)
      (filled ?x ?p)
      (increase (water-used) (* (- (maximum ?p) (moisture ?p)) (ml-per-percent ?p)))
      (increase (total-cost) (* (water-weight) (* (- (maximum ?p) (moisture ?p)) (ml-per-percent ?p))))
      (assign (moisture ?p) (maximum ?p))))

  ; Bookkeeping (not sent to the FarmBot): the plant has enough to last until
  ; its next visit.
  (:action skip_watering_plant
    :parameters (?x - position ?p - plant)
    :precondition (and
      (checked-moisture ?x ?p)
      (not (waiting))
      (not (visit-due))
      (plant-at ?x ?p)
      (>= (moisture ?p) (+ (threshold ?p) (* (loss-per-second ?p) (horizon)))))
    :effect (and
      (not (need-water ?x ?p))
      (not (not-need-water ?x ?p))
      (not (checked-moisture ?x ?p))
      (tended ?x ?p)))

  ; Bookkeeping: the plan's work is done; time runs to the next visit.
  (:action wait_for_next_visit
    :parameters ()
    :precondition (and
      (not (waiting))
      (not (visit-due)))
    :effect (and
      (waiting)
      (assign (waited) 0)))

  (:process time_to_next_visit
    :parameters ()
    :precondition (waiting)
    :effect (increase (waited) (* #t 1)))

  ; The soil dries at its crop's rate while time runs to the next visit.
  (:process drying
    :parameters (?x - position ?p - plant)
    :precondition (and
      (waiting)
      (plant-at ?x ?p))
    :effect (decrease (moisture ?p) (* #t (loss-per-second ?p))))

  ; Bookkeeping: the next visit is due.
  (:action next_visit
    :parameters ()
    :precondition (and
      (waiting)
      (>= (waited) (horizon)))
    :effect (and
      (not (waiting))
      (visit-due)))

  ; Bookkeeping: the plant tended this visit is still at or above its
  ; threshold at the next visit (or was filled to its maximum): it is watered.
  (:action confirm_watered
    :parameters (?x - position ?p - plant)
    :precondition (and
      (visit-due)
      (tended ?x ?p)
      (>= (moisture ?p) (threshold ?p)))
    :effect (and
      (not (tended ?x ?p))
      (watered ?x ?p)))

  (:action confirm_filled
    :parameters (?x - position ?p - plant)
    :precondition (and
      (visit-due)
      (tended ?x ?p)
      (filled ?x ?p))
    :effect (and
      (not (tended ?x ?p))
      (not (filled ?x ?p))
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
