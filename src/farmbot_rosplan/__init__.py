"""farmbot_rosplan: classical planning for the FarmBot, ROSPlan-style.

Everything here except the ``ros`` subpackage runs without ROS.
"""
__version__ = "0.1.0"
