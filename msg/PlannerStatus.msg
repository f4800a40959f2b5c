# farmbot_rosplan addition: why the last planner run did or did not produce a plan.
# status is a planners.PlanStatus value: solved, unsolvable, timeout, error, not-installed.
string planner
string status
bool plan_found
# the planner process's exit status; has_exit_code false when it never ran
bool has_exit_code
int32 exit_code
float64 wall_time
float64 plan_cost
string message
# seconds from the planner's start to the plan returned (the best within the limit), and how many plans it wrote
float64 best_plan_time
int32 plans_found
# the route optimiser (~route_optimizer): whether it ran, whether it changed the plan, the plan's move
# cost before and after it (NaN when it did not run) and its seconds (replay and VAL included)
bool route_optimized
bool route_changed
float64 move_cost_before
float64 move_cost_after
float64 route_time
