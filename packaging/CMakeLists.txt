# Install rules and the Debian packages (issue 14, SR-16): `toolchain/package.sh BUILD_DIR` runs
# CPack on a Release build tree and checks the result. Three packages, one CPack component each:
#   cellguard        controller + tools, the default cell in /etc/cellguard (conffiles), the
#                    `cellguard` system user, cellguard.service and its CPU-affinity generator
#   cellguard-robot  the robot interface and cellguard-robot.service (Depends: cellguard, for the
#                    cell file, the user and check-config)
#   cellguard-hil    the HIL rig and its scenarios (Depends: both)
# Layout and choices: packaging/README.md.
if(NOT TARGET cellguard OR NOT TARGET cellguard-robot)
  message(STATUS "packaging: cellguard or cellguard-robot is not built: no install rules")
  return()
endif()

set(_doc share/doc)
set(_deb ${CMAKE_CURRENT_SOURCE_DIR}/debian)
# Debian wants the changelog compressed with -9n (reproducible), one per package.
file(READ ${_deb}/changelog _changelog)
string(REPLACE "@VERSION@" "${PROJECT_VERSION}-1" _changelog "${_changelog}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/changelog.Debian "${_changelog}")
execute_process(COMMAND gzip -9nf ${CMAKE_CURRENT_BINARY_DIR}/changelog.Debian RESULT_VARIABLE _gz)
if(NOT _gz EQUAL 0)
  message(FATAL_ERROR "packaging: gzip of the changelog failed")
endif()

# ---- cellguard (component "controller") ------------------------------------------------------
install(TARGETS cellguard RUNTIME DESTINATION bin COMPONENT controller)
if(TARGET cellguard-kinect-host)
  # found beside the controller by the freenect source (drivers/kinect)
  install(TARGETS cellguard-kinect-host RUNTIME DESTINATION bin COMPONENT controller)
endif()
install(FILES ${CMAKE_SOURCE_DIR}/config/cell.yaml DESTINATION /etc/cellguard COMPONENT controller)
install(FILES ${CMAKE_SOURCE_DIR}/config/calibration/camera.yaml ${CMAKE_SOURCE_DIR}/config/calibration/kinect.yaml
        DESTINATION /etc/cellguard/calibration COMPONENT controller)
install(FILES systemd/cellguard.service DESTINATION /lib/systemd/system COMPONENT controller)
install(PROGRAMS systemd/cellguard-generator DESTINATION /lib/systemd/system-generators COMPONENT controller)
install(PROGRAMS ${CMAKE_SOURCE_DIR}/rt/tools/evidence_report.py DESTINATION share/cellguard/tools
        COMPONENT controller)
# The cell's DDS Security credentials are site data (packaging/README.md): the script that makes
# them ships, the credentials do not. Run it on a trusted machine (it needs openssl).
install(PROGRAMS ${CMAKE_SOURCE_DIR}/toolchain/make-pki.sh DESTINATION share/cellguard/tools COMPONENT controller)
install(FILES ${CMAKE_SOURCE_DIR}/config/cell.yaml DESTINATION ${_doc}/cellguard/examples COMPONENT controller)
install(FILES ${CMAKE_SOURCE_DIR}/config/calibration/camera.yaml ${CMAKE_SOURCE_DIR}/config/calibration/kinect.yaml
        DESTINATION ${_doc}/cellguard/examples/calibration COMPONENT controller)
install(FILES README.md DESTINATION ${_doc}/cellguard COMPONENT controller)

# ---- cellguard-robot (component "robot") -----------------------------------------------------
install(TARGETS cellguard-robot RUNTIME DESTINATION bin COMPONENT robot)
install(FILES systemd/cellguard-robot.service DESTINATION /lib/systemd/system COMPONENT robot)
install(FILES README.md DESTINATION ${_doc}/cellguard-robot COMPONENT robot)

# ---- cellguard-hil (component "hil") ---------------------------------------------------------
set(_components controller robot)
if(TARGET cellguard-hil)
  install(TARGETS cellguard-hil RUNTIME DESTINATION bin COMPONENT hil)
  file(GLOB _scenarios ${CMAKE_SOURCE_DIR}/hil/scenarios/*.yaml)
  file(GLOB _extra ${CMAKE_SOURCE_DIR}/hil/scenarios/extra/*.yaml)
  install(FILES ${_scenarios} DESTINATION share/cellguard-hil/scenarios COMPONENT hil)
  install(FILES ${_extra} DESTINATION share/cellguard-hil/scenarios/extra COMPONENT hil)
  install(PROGRAMS ${CMAKE_SOURCE_DIR}/hil/tools/plot_scenario.py DESTINATION share/cellguard-hil/tools COMPONENT hil)
  install(FILES ${CMAKE_SOURCE_DIR}/hil/README.md DESTINATION ${_doc}/cellguard-hil COMPONENT hil)
  list(APPEND _components hil)
endif()

set(_pkg_controller cellguard)
set(_pkg_robot cellguard-robot)
set(_pkg_hil cellguard-hil)
foreach(c IN LISTS _components)
  install(FILES ${_deb}/copyright ${CMAKE_CURRENT_BINARY_DIR}/changelog.Debian.gz
          DESTINATION ${_doc}/${_pkg_${c}} COMPONENT ${c})
endforeach()

# ---- CPack: one .deb per component ----------------------------------------------------------
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME cellguard)
set(CPACK_PACKAGE_VENDOR "cellguard")
set(CPACK_PACKAGE_CONTACT "cellguard maintainers <cellguard-maintainers@example.org>")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_COMPONENTS_ALL ${_components})
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_RELEASE 1)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_DEBIAN_ENABLE_COMPONENT_DEPENDS OFF)
set(_ver "${PROJECT_VERSION}-1")

set(CPACK_DEBIAN_CONTROLLER_PACKAGE_NAME cellguard)
set(CPACK_DEBIAN_CONTROLLER_PACKAGE_DEPENDS "adduser, init-system-helpers (>= 1.54)")
set(CPACK_DEBIAN_CONTROLLER_PACKAGE_RECOMMENDS "rt-tests, python3, python3-matplotlib")
set(CPACK_DEBIAN_CONTROLLER_PACKAGE_SUGGESTS "openssl")
string(CONCAT CPACK_DEBIAN_CONTROLLER_DESCRIPTION
    "robot-cell safety controller (camera + Kinect, SSM, hard real-time loop)\n"
    "cellguard keeps people and things in a robot cell from being hit by the\n"
    "robot: overhead camera and Kinect perception, Kalman tracking, danger\n"
    "index and ISO/TS 15066 speed and separation monitoring on a fixed-rate\n"
    "loop, Cyclone DDS to the robot interface. Ships the default cell in\n"
    "/etc/cellguard, the cellguard system user and a systemd unit that is\n"
    "neither enabled nor started on install.")
set(CPACK_DEBIAN_CONTROLLER_PACKAGE_CONTROL_EXTRA "${_deb}/cellguard/postinst;${_deb}/cellguard/prerm;${_deb}/cellguard/postrm;${_deb}/cellguard/conffiles")

set(CPACK_DEBIAN_ROBOT_PACKAGE_NAME cellguard-robot)
set(CPACK_DEBIAN_ROBOT_PACKAGE_DEPENDS "cellguard (= ${_ver}), init-system-helpers (>= 1.54)")
string(CONCAT CPACK_DEBIAN_ROBOT_DESCRIPTION
    "robot interface of the cellguard safety controller\n"
    "Applies cellguard's velocity override to the robot, publishes the robot\n"
    "state and stops the robot on its own when overrides stop, go stale or\n"
    "are invalid. Ships a systemd unit that is neither enabled nor started on\n"
    "install.")
set(CPACK_DEBIAN_ROBOT_PACKAGE_CONTROL_EXTRA "${_deb}/cellguard-robot/postinst;${_deb}/cellguard-robot/prerm;${_deb}/cellguard-robot/postrm")

set(CPACK_DEBIAN_HIL_PACKAGE_NAME cellguard-hil)
set(CPACK_DEBIAN_HIL_PACKAGE_DEPENDS "cellguard (= ${_ver}), cellguard-robot (= ${_ver})")
set(CPACK_DEBIAN_HIL_PACKAGE_RECOMMENDS "python3, python3-matplotlib")
string(CONCAT CPACK_DEBIAN_HIL_DESCRIPTION
    "hardware-in-the-loop rig of the cellguard safety controller\n"
    "Plays scenario files against the real controller and robot interface\n"
    "over DDS, with synthetic camera, depth and skeleton data and injected\n"
    "faults, and judges each run against the scripted truth.")

include(CPack)
