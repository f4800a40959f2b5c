; Thesis Appendix C, scenario 5, adapted to the coherent domain (see pddl/README.md).
(define (problem scenario5) (:domain classical-domain-farmbot)
  (:objects
    home posa posb posc posd pos1 pos2 pos3 - position
    a b c - plant
    w1 w2 w3 w4 w5 w6 - weed
    weeds1 weeds2 - weedcount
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
    (weed-at pos1 w1 a)
    (weed-at pos2 w2 b)
    (weed-at pos3 w3 b)
    (weeds-left a weeds1)
    (weeds-left b weeds2)
    (one-less weeds1 weeds0)
    (one-less weeds2 weeds1)
  )
  (:goal (and
    (weed-removed pos1)
    (weed-removed pos2)
    (weed-removed pos3)
  ))
)
