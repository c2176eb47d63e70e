# Link tests (issue 5): mapping and QoS units, the override monitor and simulated robot, and the
# two-process fault tests over loopback DDS (SR-02, SR-07, SR-10).
find_package(CLI11 REQUIRED)

# The fault injector standing in for the controller's output side (see fake_controller.cpp).
add_executable(cellguard-test-controller fake_controller.cpp)
target_link_libraries(cellguard-test-controller PRIVATE cellguard::link cellguard::config cellguard::rt CLI11::CLI11)
target_include_directories(cellguard-test-controller PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
cellguard_target_defaults(cellguard-test-controller)

# The attacker of issue 11: raw Cyclone C API and the project's IDL, no cellguard code.
add_executable(cellguard-test-attacker attacker.cpp)
target_link_libraries(cellguard-test-attacker PRIVATE cellguard_link_types)
target_compile_definitions(cellguard-test-attacker PRIVATE
  CELLGUARD_DDS_SECURITY_PLUGIN_DIR="${CELLGUARD_DDS_SECURITY_PLUGIN_DIR}")
cellguard_target_defaults(cellguard-test-attacker)

cellguard_add_test(cellguard_test_link_units
  SOURCES test_mapping.cpp test_override_monitor.cpp test_sim_robot.cpp test_topics.cpp test_clock.cpp
    test_writer_pin.cpp test_security.cpp
  LIBS cellguard::link cellguard::robot
  LABELS link SR-01 SR-02 SR-10 SR-13
  TIMEOUT 120)
target_compile_definitions(cellguard_test_link_units PRIVATE
  CELLGUARD_MAKE_PKI="${CMAKE_SOURCE_DIR}/toolchain/make-pki.sh")

cellguard_add_test(cellguard_test_link_loopback
  SOURCES test_link_loopback.cpp
  LIBS cellguard::link cellguard::robot cellguard::rt
  LABELS link concurrent SR-01 SR-07
  TIMEOUT 120)

# Clock probes, dated receivers and node health over loopback DDS in one process (issue 13).
cellguard_add_test(cellguard_test_clock_sync
  SOURCES test_clock_sync.cpp
  LIBS cellguard::link
  LABELS link concurrent SR-15 SR-01
  TIMEOUT 120)

if(TARGET cellguard-robot)
  cellguard_add_test(cellguard_test_link_processes
    SOURCES test_link_processes.cpp
    LIBS cellguard::link cellguard::config
    LABELS link concurrent SR-02 SR-10
    TIMEOUT 300)
  target_compile_definitions(cellguard_test_link_processes PRIVATE
    CELLGUARD_ROBOT_EXE="$<TARGET_FILE:cellguard-robot>"
    CELLGUARD_TEST_CONTROLLER_EXE="$<TARGET_FILE:cellguard-test-controller>")
  add_dependencies(cellguard_test_link_processes cellguard-robot cellguard-test-controller)
endif()

# The real controller and robot interface together (needs the cellguard executable).
if(TARGET cellguard-robot AND TARGET cellguard)
  cellguard_add_test(cellguard_test_run_processes
    SOURCES test_run_processes.cpp
    LIBS cellguard::link cellguard::config
    LABELS link SR-02 SR-12
    TIMEOUT 300)
  target_compile_definitions(cellguard_test_run_processes PRIVATE
    CELLGUARD_ROBOT_EXE="$<TARGET_FILE:cellguard-robot>"
    CELLGUARD_EXE="$<TARGET_FILE:cellguard>")
  add_dependencies(cellguard_test_run_processes cellguard-robot cellguard)
  # Issue 15: a sample any receiver rejects reaches the supervisor and stops the robot (per
  # stream and reason), judged from the robot's trajectory log.
  cellguard_add_test(cellguard_test_invalid_input_processes
    SOURCES test_invalid_input_processes.cpp
    LIBS cellguard::link cellguard::config
    LABELS link SR-01
    TIMEOUT 300)
  target_compile_definitions(cellguard_test_invalid_input_processes PRIVATE
    CELLGUARD_ROBOT_EXE="$<TARGET_FILE:cellguard-robot>"
    CELLGUARD_EXE="$<TARGET_FILE:cellguard>")
  add_dependencies(cellguard_test_invalid_input_processes cellguard-robot cellguard)
endif()

# Attack tests (SR-13): the real robot interface (and controller) against the issue's attacker
# with every kind of credential an attacker could hold, and a second permitted controller.
if(TARGET cellguard-robot AND TARGET cellguard)
  cellguard_add_test(cellguard_test_security_attacks
    SOURCES test_security_attacks.cpp
    LIBS cellguard::rt_clock
    LABELS link security SR-13
    TIMEOUT 400)
  target_compile_definitions(cellguard_test_security_attacks PRIVATE
    CELLGUARD_ROBOT_EXE="$<TARGET_FILE:cellguard-robot>"
    CELLGUARD_EXE="$<TARGET_FILE:cellguard>"
    CELLGUARD_TEST_CONTROLLER_EXE="$<TARGET_FILE:cellguard-test-controller>"
    CELLGUARD_TEST_ATTACKER_EXE="$<TARGET_FILE:cellguard-test-attacker>"
    CELLGUARD_MAKE_PKI="${CMAKE_SOURCE_DIR}/toolchain/make-pki.sh")
  add_dependencies(cellguard_test_security_attacks cellguard-robot cellguard cellguard-test-controller
    cellguard-test-attacker)
endif()

# Under TSan: Cyclone DDS (a system library) is not instrumented; see tsan.supp.
if(CELLGUARD_SANITIZE MATCHES "thread")
  foreach(t cellguard_test_link_loopback cellguard_test_clock_sync cellguard_test_link_processes cellguard_test_run_processes
            cellguard_test_invalid_input_processes)
    if(TEST ${t})
      set_property(TEST ${t} APPEND PROPERTY ENVIRONMENT
        "TSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/tsan.supp")
    endif()
  endforeach()
endif()
