# Network tests (issue 13, SR-15, SR-01, SR-02): hosts in network namespaces joined by a bridge,
# faults between them (nftables loss and partitions, the userspace NFQUEUE stage for delay,
# jitter, reordering, duplication and bursts), the real processes across them. Everything but
# the model's unit test needs root; without it the tests FAIL (never skip). See README.md.
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETFILTER_QUEUE REQUIRED IMPORTED_TARGET libnetfilter_queue)

add_library(cellguard_netlab STATIC netlab.cpp netem/impair_model.cpp)
target_include_directories(cellguard_netlab PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
cellguard_target_defaults(cellguard_netlab)

# The userspace impairment stage (NFQUEUE).
add_executable(cellguard-netem netem/netem_main.cpp)
target_link_libraries(cellguard-netem PRIVATE cellguard_netlab PkgConfig::NETFILTER_QUEUE)
cellguard_target_defaults(cellguard-netem)

add_executable(cellguard-netlab netlab_main.cpp)
target_link_libraries(cellguard-netlab PRIVATE cellguard_netlab)
cellguard_target_defaults(cellguard-netlab)

cellguard_add_test(cellguard_test_netem_model
  SOURCES test_netem_model.cpp
  LIBS cellguard_netlab
  LABELS net SR-15
  TIMEOUT 60)

# The lab and the impairments measured on UDP probes (root). It tests the harness itself (no
# product code) and its timing (the stage's delays against the model): Release builds without
# sanitizers only, once per CI run; the sanitizer builds run the product across the lab in
# cellguard_test_net_dds.
if(TARGET cellguard::hil AND CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT CELLGUARD_SANITIZE)
  cellguard_add_test(cellguard_test_net_lab
    SOURCES test_net_lab.cpp
    LIBS cellguard_netlab cellguard::hil Threads::Threads
    LABELS net netns SR-15
    TIMEOUT 180)
  target_compile_definitions(cellguard_test_net_lab PRIVATE
    CELLGUARD_NETEM_EXE="$<TARGET_FILE:cellguard-netem>"
    CELLGUARD_NETLAB_PROBE_EXE="$<TARGET_FILE:cellguard-netlab>")
  add_dependencies(cellguard_test_net_lab cellguard-netem cellguard-netlab)
  set_tests_properties(cellguard_test_net_lab PROPERTIES RUN_SERIAL TRUE)
endif()

# One cell on the lab (real processes) and the fault matrix, judged from the logs.
if(TARGET cellguard::hil AND TARGET cellguard AND TARGET cellguard-robot)
  add_library(cellguard_netcell STATIC cell_lab.cpp)
  target_link_libraries(cellguard_netcell PUBLIC cellguard_netlab cellguard::hil cellguard::config)
  target_compile_definitions(cellguard_netcell PUBLIC
    CELLGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    CELLGUARD_EXE="$<TARGET_FILE:cellguard>"
    CELLGUARD_ROBOT_EXE="$<TARGET_FILE:cellguard-robot>"
    CELLGUARD_NETEM_EXE="$<TARGET_FILE:cellguard-netem>")
  cellguard_target_defaults(cellguard_netcell)

  add_executable(cellguard-net-faults fault_main.cpp)
  target_link_libraries(cellguard-net-faults PRIVATE cellguard_netcell)
  add_dependencies(cellguard-net-faults cellguard cellguard-robot cellguard-netem)
  cellguard_target_defaults(cellguard-net-faults)

  # Cyclone across the lab's hosts with the shipped configuration; traffic confined to the lab.
  cellguard_add_test(cellguard_test_net_dds
    SOURCES test_net_dds.cpp
    LIBS cellguard_netcell
    LABELS net netns SR-15 SR-02
    TIMEOUT 180)
  add_dependencies(cellguard_test_net_dds cellguard cellguard-robot cellguard-netem)
  set_tests_properties(cellguard_test_net_dds PROPERTIES RUN_SERIAL TRUE)

  # The fault matrix CI runs (the full one: cellguard-net-faults --matrix full, outside CI).
  # Timing verdicts: Release builds without sanitizers only, like the HIL scenarios.
  if(CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT CELLGUARD_SANITIZE)
    add_test(NAME cellguard_net_faults
      COMMAND cellguard-net-faults --matrix ci --out ${CMAKE_BINARY_DIR}/net-faults)
    set_tests_properties(cellguard_net_faults PROPERTIES LABELS "net;netns;SR-15;SR-01;SR-02"
      TIMEOUT 900 RUN_SERIAL TRUE)
    # The HIL rig across the lab with the camera on a sensor node (shipped scenarios 02 and 08).
    if(TARGET cellguard-hil)
      cellguard_add_test(cellguard_test_net_hil
        SOURCES test_net_hil.cpp
        LIBS cellguard_netcell
        LABELS net netns hil SR-01 SR-06 SR-15
        TIMEOUT 600)
      target_compile_definitions(cellguard_test_net_hil PRIVATE
        CELLGUARD_HIL_EXE="$<TARGET_FILE:cellguard-hil>" CELLGUARD_NET_HIL_OUT="${CMAKE_BINARY_DIR}/net-hil")
      add_dependencies(cellguard_test_net_hil cellguard-hil cellguard cellguard-robot)
      # The rig runs the shipped (secured) cell: its PKI comes from the config_pki fixture.
      set_tests_properties(cellguard_test_net_hil PROPERTIES RUN_SERIAL TRUE FIXTURES_REQUIRED config_pki)
    endif()
  else()
    message(STATUS "tests/net: the fault matrix (timing verdicts) is registered in Release builds without sanitizers only")
  endif()
endif()
