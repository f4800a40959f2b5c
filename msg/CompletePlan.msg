# A parsed plan, in dispatch order (mirrors rosplan_dispatch_msgs/CompletePlan).
farmbot_rosplan/ActionDispatch[] plan
