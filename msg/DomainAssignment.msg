# A numeric effect: LHS (a function) assign_type RHS (an expression).
uint8 ASSIGN     = 0
uint8 INCREASE   = 1
uint8 DECREASE   = 2
uint8 SCALE_UP   = 3
uint8 SCALE_DOWN = 4
uint8 ASSIGN_CTS = 5

uint8 assign_type
farmbot_rosplan/DomainFormula LHS
farmbot_rosplan/ExprComposite RHS
bool grounded
