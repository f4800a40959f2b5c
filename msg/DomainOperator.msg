# An operator's header, effects and conditions (mirrors rosplan_knowledge_msgs/DomainOperator).
# A classical (non-durative) operator's preconditions are at_start_*, its effects at_end_*.
farmbot_rosplan/DomainFormula formula

farmbot_rosplan/DomainFormula[] at_start_add_effects
farmbot_rosplan/DomainFormula[] at_start_del_effects
farmbot_rosplan/DomainFormula[] at_end_add_effects
farmbot_rosplan/DomainFormula[] at_end_del_effects
farmbot_rosplan/DomainAssignment[] at_start_assign_effects
farmbot_rosplan/DomainAssignment[] at_end_assign_effects
farmbot_rosplan/ProbabilisticEffect[] probabilistic_effects

farmbot_rosplan/DomainFormula[] at_start_simple_condition
farmbot_rosplan/DomainFormula[] over_all_simple_condition
farmbot_rosplan/DomainFormula[] at_end_simple_condition
farmbot_rosplan/DomainFormula[] at_start_neg_condition
farmbot_rosplan/DomainFormula[] over_all_neg_condition
farmbot_rosplan/DomainFormula[] at_end_neg_condition

farmbot_rosplan/DomainInequality[] at_start_comparison
farmbot_rosplan/DomainInequality[] at_end_comparison
farmbot_rosplan/DomainInequality[] over_all_comparison
