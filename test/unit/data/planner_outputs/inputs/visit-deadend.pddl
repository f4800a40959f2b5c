(define (problem visit-deadend) (:domain visit)
  (:objects start hub a b - place)
  (:init (at start) (road start hub) (road hub a) (road hub b))
  (:goal (and (visited a) (visited b))))
