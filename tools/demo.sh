#!/usr/bin/env bash
# `make demo`: the main job on its embedded defaults — farm.launch with the
# simulated FarmBot on a private mosquitto, the 15-position garden, the cost
# domain and LAMA, 21 APP transitions in event time (the device's clock advances
# by each command's duration) — then its report.
# Extra arguments go to roslaunch, e.g. `tools/demo.sh garden:=large`.
# Exit status: farm_launch's (0 only when the run did what it was asked), with its
# reason as the last line.
set -uo pipefail
REPO=$(cd "$(dirname "$0")/.." && pwd)
cd "$REPO"
# shellcheck disable=SC1091
source tools/env.sh
PORT=$(python -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://127.0.0.1:$PORT" ROS_IP=127.0.0.1
export ROS_HOME=${ROS_HOME:-$(mktemp -d /tmp/farmbot_rosplan_demo.XXXXXX)}
WORK=$(mktemp -d /tmp/farmbot_rosplan_farm.XXXXXX)
LOG="$WORK/roslaunch.log"
echo "farm.launch: master on $ROS_MASTER_URI, full log in $LOG"
# roslaunch starts its own master on that port; the APP controller is required,
# so the launch ends when its run ends. Show only the APP's progress lines and
# the refusals and verdict (farm.launch: ..., farm_launch: ...).
# farm_launch = roslaunch farm.launch with FarmBot credentials handed over outside the environment
farm_launch work_dir:="$WORK" "$@" 2>&1 | tee "$LOG" \
  | grep --line-buffered -E '\]: \[ *[0-9]+\] d[0-9]|app_controller: [0-9]+ transitions|APP stopped|RLException|ERROR|^farm(_launch|\.launch): '
STATUS=${PIPESTATUS[0]}
VERDICT=$(grep -E '^farm(_launch|\.launch): ' "$LOG" | tail -n 1)
if [ -f "$WORK/report.json" ]; then
  echo
  farm_report "$WORK/report.json"
fi
echo "${VERDICT:-farm_launch: exited $STATUS}"
exit "$STATUS"
