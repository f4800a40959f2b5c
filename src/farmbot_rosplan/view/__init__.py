"""The live view of a run, without ROS: ``state.ViewState`` aggregates plain values
(device status, KB facts, the APP's state from ``app_state``, plan/dispatch/feedback
events) and ``server.ViewServer`` serves it to browsers (``GET /api/state`` and a
WebSocket push). ``ros/farm_view.py`` is the node that feeds it.

Nothing is imported here, so the APP controller can use ``app_state`` without
loading the web server.
"""
