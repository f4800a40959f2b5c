(define (problem visit-1) (:domain visit)
  (:objects start hub a b - place)
  (:init (at start) (road start hub) (road hub a) (road a hub) (road hub b) (road b hub))
  (:goal (and (visited a) (visited b))))
