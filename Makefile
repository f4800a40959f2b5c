# The two commands a new user runs (see README.md): `make demo` and `make test`.
# Both install what is missing first (tools/setup.sh) and skip what is done.
SHELL := /bin/bash
.PHONY: setup demo test test-unit bench clean

setup:
	bash tools/setup.sh

demo: setup
	bash tools/demo.sh

test: setup
	bash tools/run_tests.sh

test-unit: setup
	bash tools/run_tests.sh test/unit

bench: setup
	source tools/env.sh && bench_planners --quick --out bench-out/planners

# Removes this clone's catkin workspace (tools/env.sh: ~/.cache/farmbot_rosplan/ws/<clone>-<hash>/, with
# its build, devel and ROS_HOME logs); the next `make setup` builds it again (its catkin_make took 35 s here). It leaves
# the shared cache of the venv and Fast Downward (~/.cache/farmbot_rosplan), which other clones use.
clean:
	@ws=$$(source tools/env.sh >/dev/null 2>&1; printf '%s' "$$FARMBOT_ROSPLAN_WS_DIR"); \
	cache=$$(source tools/env.sh >/dev/null 2>&1; printf '%s' "$$FARMBOT_ROSPLAN_CACHE"); \
	if [ -z "$$ws" ] || [ "$$ws" = "$$cache" ] || [ "$$ws" = "$$HOME" ] || [ "$$ws" = / ]; then \
	  echo "make clean: not removing the workspace path '$$ws'" >&2; exit 1; fi; \
	if [ -d "$$ws" ]; then rm -rf "$$ws" && echo "removed the catkin workspace $$ws"; \
	else echo "no catkin workspace at $$ws"; fi
