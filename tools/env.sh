# Source this file to use farmbot_rosplan in a shell: the venv first on PATH
# (its python is /usr/bin/python3 with the pinned PyPI packages), then the
# catkin workspace so that roslaunch/rosrun/rosservice find the package.
_FR_REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
export FARMBOT_ROSPLAN_CACHE=${FARMBOT_ROSPLAN_CACHE:-$HOME/.cache/farmbot_rosplan}
# The catkin workspace lives outside the clone (one per clone path): a workspace
# inside the package makes roslaunch's file search loop through the src/ link.
_FR_WS=${FARMBOT_ROSPLAN_WS:-$FARMBOT_ROSPLAN_CACHE/ws/$(basename "$_FR_REPO")-$(printf '%s' "$_FR_REPO" | sha256sum | cut -c1-8)}
# The venv of this clone's requirements.txt (tools/setup.sh names it by their hash), so two clones on one
# machine (a CI clone beside a working one) each use their own; the `venv` link is the last one set up.
_FR_VENV=$FARMBOT_ROSPLAN_CACHE/venv-$(sha256sum "$_FR_REPO/requirements.txt" | cut -c1-12)
# one being built (setup.sh after a change of requirements.txt) is used only once complete
[ -f "$_FR_VENV/.complete" ] || _FR_VENV=$FARMBOT_ROSPLAN_CACHE/venv
export PATH="$_FR_VENV/bin:/usr/bin:$PATH"
if [ -f "$_FR_WS/devel/setup.bash" ]; then
  # catkin's setup scripts read unset variables: allow that even under `set -u`.
  case $- in *u*) _FR_NOUNSET=1; set +u ;; *) _FR_NOUNSET= ;; esac
  # shellcheck disable=SC1091
  source "$_FR_WS/devel/setup.bash"
  [ -n "$_FR_NOUNSET" ] && set -u
  unset _FR_NOUNSET
fi
# The package's command-line tools (plan, farm_report, bench_planners, …) by name.
export PATH="$_FR_VENV/bin:$_FR_REPO/scripts:$PATH"
export ROS_HOME=${ROS_HOME:-$_FR_WS/ros_home}
export ROS_IP=${ROS_IP:-127.0.0.1}
export ROS_MASTER_URI=${ROS_MASTER_URI:-http://127.0.0.1:11311}
export FARMBOT_ROSPLAN_WS_DIR="$_FR_WS"
unset _FR_REPO _FR_WS _FR_VENV
