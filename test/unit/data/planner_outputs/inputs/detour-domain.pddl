; A robot visits places; the direct road is long, the detour through a hub is short.
; Unit-cost search prefers the one-move plan, cost-aware search the two-move detour.
(define (domain detour)
  (:requirements :strips :typing :action-costs)
  (:types place)
  (:predicates (at ?p - place) (road ?a ?b - place) (visited ?p - place))
  (:functions (total-cost) - number (road-length ?a ?b - place) - number)
  (:action drive
    :parameters (?a ?b - place)
    :precondition (and (at ?a) (road ?a ?b))
    :effect (and (not (at ?a)) (at ?b) (visited ?b)
                 (increase (total-cost) (road-length ?a ?b)))))
