#!/usr/bin/env bash
# Runs every test: the launch-level tests (test/test_*.py, real farm.launch runs), the rostest
# tier (test/rostest/*.test, each under its own master started by rostest) and the unit tier
# (test/unit, no ROS master), all through one pytest run so that any failure fails the command.
# With no arguments and pytest-xdist installed, two workers share them out (test/conftest.py:
# the longest first, a module's tests on one worker in order, each rostest on its own); every
# test that starts a master or a broker takes a free port and its own ROS_HOME, so two can run at
# once. With arguments (a file, -k ...) it is one plain pytest run, as before.
set -uo pipefail
REPO=$(cd "$(dirname "$0")/.." && pwd)
cd "$REPO"
# shellcheck disable=SC1091
source tools/env.sh
ROS_HOME=$(mktemp -d /tmp/farmbot_rosplan_test.XXXXXX)
export ROS_HOME
trap 'rm -rf "$ROS_HOME"' EXIT
if [ $# -eq 0 ] && python -c "import xdist" 2>/dev/null; then
  set -- test -n 2 --dist loadgroup --no-loadscope-reorder
fi
python -m pytest "${@:-test}" -ra --durations=20
