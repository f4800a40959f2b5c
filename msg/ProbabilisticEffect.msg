# A probabilistic effect of an operator (kept for ROSPlan's DomainOperator layout; unused here).
farmbot_rosplan/ExprComposite probability
farmbot_rosplan/DomainFormula[] add_effects
farmbot_rosplan/DomainFormula[] del_effects
farmbot_rosplan/DomainAssignment[] assign_effects
