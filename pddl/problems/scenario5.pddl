; Thesis Appendix C, scenario 5, adapted to the coherent domain (see pddl/README.md).
; Three weeds around two plants in Appendix B's form: one weed around plant a,
; two around plant b, marked (weed-at <plant position>); the weeds' own
; coordinates (the thesis's pos1 near a, pos2 and pos3 near b) are kept by the
; action interface, not in the problem.
(define (problem scenario5) (:domain classical-domain-farmbot)
  (:objects
    home posa posb posc posd - position
    a b c - plant
  )
  (:init
    (farmbot-at home)
    (carry-camera)
    (tool-mount-free)
    (seeder-free)
    (tool-rack-at seederrack seeder seederpos)
    (tool-rack-at wateringnozzlerack wateringnozzle wateringnozzlepos)
    (tool-rack-at weederrack weeder weederpos)
    (tool-rack-at soilsensorrack soilsensor soilsensorpos)
    (tool-at seederpos seeder)
    (tool-at wateringnozzlepos wateringnozzle)
    (tool-at weederpos weeder)
    (tool-at soilsensorpos soilsensor)
    (container-at posseedtray seedtray)
    (bin-at posseedbin seedbin)
    (plant-at posa a)
    (plant-at posb b)
    (plant-at posc c)
    (weed-at posa)
    (weed-at posb)
  )
  (:goal (and
    (weed-removed posa)
    (weed-removed posb)
  ))
)
