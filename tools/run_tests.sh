#!/usr/bin/env bash
# Runs every test: the unit tier (test/unit, no ROS master) and the rostest
# tier (test/rostest/*.test, each under its own master started by rostest),
# both through one pytest run so that any failure fails the command.
set -uo pipefail
REPO=$(cd "$(dirname "$0")/.." && pwd)
cd "$REPO"
# shellcheck disable=SC1091
source tools/env.sh
ROS_HOME=$(mktemp -d /tmp/farmbot_rosplan_test.XXXXXX)
export ROS_HOME
trap 'rm -rf "$ROS_HOME"' EXIT
python -m pytest "${@:-test}" -ra --durations=20
