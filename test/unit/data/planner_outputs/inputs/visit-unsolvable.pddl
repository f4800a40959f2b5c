(define (problem visit-unsolvable) (:domain visit)
  (:objects start hub a b - place)
  (:init (at start) (road start hub) (road hub a))
  (:goal (and (visited a) (visited b))))
