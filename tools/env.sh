# Source this file to use farmbot_rosplan in a shell: the venv first on PATH
# (its python is /usr/bin/python3 with the pinned PyPI packages), then the
# catkin workspace so that roslaunch/rosrun/rosservice find the package.
_FR_REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
export FARMBOT_ROSPLAN_CACHE=${FARMBOT_ROSPLAN_CACHE:-$HOME/.cache/farmbot_rosplan}
export PATH="$FARMBOT_ROSPLAN_CACHE/venv/bin:/usr/bin:$PATH"
if [ -f "$_FR_REPO/ws/devel/setup.bash" ]; then
  # catkin's setup scripts read unset variables: allow that even under `set -u`.
  case $- in *u*) _FR_NOUNSET=1; set +u ;; *) _FR_NOUNSET= ;; esac
  # shellcheck disable=SC1091
  source "$_FR_REPO/ws/devel/setup.bash"
  [ -n "$_FR_NOUNSET" ] && set -u
  unset _FR_NOUNSET
fi
export PATH="$FARMBOT_ROSPLAN_CACHE/venv/bin:$PATH"
export ROS_HOME=${ROS_HOME:-$_FR_REPO/ws/ros_home}
export ROS_IP=${ROS_IP:-127.0.0.1}
export ROS_MASTER_URI=${ROS_MASTER_URI:-http://127.0.0.1:11311}
unset _FR_REPO
