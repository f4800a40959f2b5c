# One plan action sent to the action interfaces (mirrors rosplan_dispatch_msgs/ActionDispatch).
int32 action_id
int32 plan_id
string name
# key = the operator's parameter name without '?', value = the object
diagnostic_msgs/KeyValue[] parameters
float32 duration
float32 dispatch_time
