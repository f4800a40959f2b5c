cmake_minimum_required(VERSION 3.0.2)
project(farmbot_rosplan)

find_package(catkin REQUIRED COMPONENTS
  message_generation std_msgs std_srvs diagnostic_msgs actionlib_msgs)

catkin_python_setup()

# Every message, service and action file in msg/, srv/ and action/ is built;
# adding one needs no edit here.
file(GLOB _msgs RELATIVE ${PROJECT_SOURCE_DIR}/msg ${PROJECT_SOURCE_DIR}/msg/*.msg)
file(GLOB _srvs RELATIVE ${PROJECT_SOURCE_DIR}/srv ${PROJECT_SOURCE_DIR}/srv/*.srv)
file(GLOB _actions RELATIVE ${PROJECT_SOURCE_DIR}/action ${PROJECT_SOURCE_DIR}/action/*.action)
set(_have_messages FALSE)
if(_msgs)
  add_message_files(FILES ${_msgs})
  set(_have_messages TRUE)
endif()
if(_srvs)
  add_service_files(FILES ${_srvs})
  set(_have_messages TRUE)
endif()
if(_actions)
  add_action_files(FILES ${_actions})
  set(_have_messages TRUE)
endif()
if(_have_messages)
  generate_messages(DEPENDENCIES std_msgs std_srvs diagnostic_msgs actionlib_msgs)
endif()

catkin_package(CATKIN_DEPENDS message_runtime std_msgs std_srvs diagnostic_msgs actionlib_msgs)

# Scripts run from scripts/ with `#!/usr/bin/env python3`, i.e. the venv's python
# (Debian's /usr/bin/python3 plus the pinned PyPI packages) that tools/env.sh puts
# first on PATH. catkin_install_python would add devel-space relays pinned to
# /usr/bin/python3, which cannot see the venv's packages.
file(GLOB _scripts ${PROJECT_SOURCE_DIR}/scripts/*)
install(PROGRAMS ${_scripts} DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY launch pddl common config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# The live view's page (HTML, CSS, JS) is read next to farmbot_rosplan/view/server.py;
# setup.py installs Python modules only.
install(DIRECTORY src/farmbot_rosplan/view/static DESTINATION ${CATKIN_PACKAGE_PYTHON_DESTINATION}/view)

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # One rostest per file in test/rostest/; `make test` drives them through
  # pytest (test/test_rostests.py) so that a failure fails the command.
  file(GLOB _rostests ${PROJECT_SOURCE_DIR}/test/rostest/*.test)
  foreach(t ${_rostests})
    add_rostest(${t})
  endforeach()
endif()
