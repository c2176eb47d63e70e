# Tests of cellguard::rt (issue 3). Simulated-time tests are "unit"; tests with real threads
# are "concurrent" and also run under the TSan preset. SR-IDs are named in each file.
cellguard_add_test(rt_ring_test SOURCES test_spsc_ring.cpp LIBS cellguard::rt LABELS unit concurrent SR-01 SR-07 TIMEOUT 120)
cellguard_add_test(rt_latest_value_test SOURCES test_latest_value.cpp LIBS cellguard::rt LABELS unit concurrent SR-07
  TIMEOUT 120)
cellguard_add_test(rt_histogram_test SOURCES test_histogram.cpp LIBS cellguard::rt LABELS unit SR-12 TIMEOUT 60)
cellguard_add_test(rt_realtime_params_test SOURCES test_realtime_params.cpp LIBS cellguard::rt
  LABELS unit concurrent SR-07 SR-08 SR-09 SR-16 TIMEOUT 60)
cellguard_add_test(rt_loop_runner_test SOURCES test_loop_runner.cpp LIBS cellguard::rt LABELS unit SR-07 SR-08 SR-12 TIMEOUT 60)
cellguard_add_test(rt_watchdog_test SOURCES test_watchdog.cpp LIBS cellguard::rt LABELS unit SR-01 TIMEOUT 120)
cellguard_add_test(rt_control_loop_test SOURCES test_control_loop.cpp LIBS cellguard::rt LABELS unit SR-01 SR-07 SR-08 TIMEOUT 120)
cellguard_add_test(rt_record_replay_test SOURCES test_record_replay.cpp LIBS cellguard::rt LABELS unit SR-11 TIMEOUT 240)
# The one record-log reader and the record logs kept as test data (data/record_logs).
cellguard_add_test(rt_record_reader_test SOURCES test_record_reader.cpp LIBS cellguard::rt LABELS unit SR-11
  TIMEOUT 120)
cellguard_add_test(rt_evidence_test SOURCES test_evidence.cpp LIBS cellguard::rt LABELS unit concurrent SR-12 TIMEOUT 120)
# Counts heap operations (replaced operator new / interposed malloc, or sanitizer hooks) and runs
# the whole runtime on real threads.
cellguard_add_test(rt_alloc_runtime_test SOURCES test_alloc_runtime.cpp LIBS cellguard::rt
  LABELS unit concurrent SR-07 SR-11 SR-12 TIMEOUT 180)
# The `cellguard replay` command line, when the executable is part of this build.
if(TARGET cellguard)
  cellguard_add_test(rt_replay_cli_test SOURCES test_replay_cli.cpp LIBS cellguard::rt LABELS unit SR-11 TIMEOUT 240)
  target_compile_definitions(rt_replay_cli_test PRIVATE CELLGUARD_EXE="$<TARGET_FILE:cellguard>")
  add_dependencies(rt_replay_cli_test cellguard)
endif()

# The real-time host audit (SR-16): every check against fake /proc + /sys trees, and the
# command line (`cellguard rt-check`, enforce-mode refusal of `cellguard run`) on this host.
cellguard_add_test(rt_host_audit_test SOURCES test_host_audit.cpp LIBS cellguard::rt LABELS unit SR-16 TIMEOUT 60)
if(TARGET cellguard)
  cellguard_add_test(rt_check_cli_test SOURCES test_rt_check_cli.cpp LIBS cellguard::rt LABELS SR-16 TIMEOUT 120)
  target_compile_definitions(rt_check_cli_test PRIVATE CELLGUARD_EXE="$<TARGET_FILE:cellguard>")
  add_dependencies(rt_check_cli_test cellguard)
endif()
