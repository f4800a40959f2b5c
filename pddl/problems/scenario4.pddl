; Thesis Appendix C, scenario 4, adapted to the coherent domain (see pddl/README.md).
(define (problem scenario4) (:domain classical-domain-farmbot)
  (:objects
    home posa posb posc posd pos1 pos2 pos3 - position
    a b c d - plant
    seed1 seed2 seed3 seed4 - seed
  )
  (:init
    (farmbot-at home)
    (carry-camera)
    (carry-tool weeder)
    (seeder-free)
    (tool-rack-at seederrack seeder seederpos)
    (tool-rack-at wateringnozzlerack wateringnozzle wateringnozzlepos)
    (tool-rack-at weederrack weeder weederpos)
    (tool-rack-at soilsensorrack soilsensor soilsensorpos)
    (tool-at seederpos seeder)
    (tool-at wateringnozzlepos wateringnozzle)
    (tool-at soilsensorpos soilsensor)
    (container-at posseedtray seedtray)
    (bin-at posseedbin seedbin)
    (plant-at posa a)
    (plant-at posb b)
    (plant-at posc c)
    (plant-at posd d)
  )
  (:goal (and
    (checked-weed-exist posa)
    (checked-weed-exist posb)
    (checked-weed-exist posc)
    (checked-weed-exist posd)
    (farmbot-at home)
  ))
)
