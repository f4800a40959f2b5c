# A predicate, function or operator header: name and typed parameters
# (key = parameter name without '?', value = type; or value = object when grounded).
string name
diagnostic_msgs/KeyValue[] typed_parameters
