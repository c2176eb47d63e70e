# HIL tests (issue 6): unit tests of the rig's pieces (scenario parser, judge, record/robot log
# readers, child processes), the no-orphan guarantee with the real processes, and the shipped
# scenario set itself (label `hil`).
if(NOT TARGET cellguard::hil)
  message(STATUS "tests/hil: cellguard::hil is not built (dependencies missing): no HIL tests registered")
  return()
endif()

cellguard_add_test(test_hil_scenario SOURCES test_scenario.cpp LIBS cellguard::hil LABELS SR-03 SR-09 SR-14 TIMEOUT 60)
cellguard_add_test(test_hil_judge SOURCES test_judge.cpp LIBS cellguard::hil LABELS SR-01 SR-02 SR-03 SR-11 TIMEOUT 120)
cellguard_add_test(test_hil_process SOURCES test_process.cpp LIBS cellguard::hil LABELS SR-02 TIMEOUT 120)
cellguard_add_test(test_hil_cell_config SOURCES test_cell_config.cpp LIBS cellguard::hil LABELS SR-09 TIMEOUT 60)
cellguard_add_test(test_hil_link_judge SOURCES test_link_judge.cpp LIBS cellguard::hil LABELS SR-15 SR-01 TIMEOUT 60)

# The no-orphan guarantee of cellguard-hil with the real controller and robot interface.
cellguard_add_test(test_hil_rig_orphans SOURCES test_rig_orphans.cpp LIBS cellguard::hil LABELS SR-02 TIMEOUT 300)
target_compile_definitions(test_hil_rig_orphans PRIVATE CELLGUARD_HIL_EXE="$<TARGET_FILE:cellguard-hil>")
add_dependencies(test_hil_rig_orphans cellguard-hil)
set_tests_properties(test_hil_rig_orphans PROPERTIES FIXTURES_REQUIRED config_pki)

# The shipped scenario set, as the main job runs it. Its verdicts include timing figures
# (reaction, end-to-end latency, stop after faults): they are only meaningful for an optimised
# build without sanitizers, so the test exists in Release builds (presets release and ci) and
# nowhere else — said at configure time, not hidden as a passing test.
if(CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT CELLGUARD_SANITIZE)
  file(GLOB _hil_scenarios CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/hil/scenarios/*.yaml)
  list(SORT _hil_scenarios)
  # The timing evidence's first entry: core's instructions per full step (callgrind), measured
  # on this build before the scenarios and put first in the summary and in each timing report.
  set(_hil_cmd cellguard-hil run ${_hil_scenarios} --config ${CMAKE_SOURCE_DIR}/config/cell.yaml
               --out ${CMAKE_BINARY_DIR}/hil-out --no-progress)
  if(CELLGUARD_BUILD_BENCHMARKS)
    set(_core_cg ${CMAKE_BINARY_DIR}/core_step_instructions.json)
    add_test(NAME core_step_instructions
      COMMAND ${CMAKE_SOURCE_DIR}/tests/bench/callgrind_core.sh ${CMAKE_BINARY_DIR} 2000 ${_core_cg})
    set_tests_properties(core_step_instructions PROPERTIES LABELS "hil;SR-12" FIXTURES_SETUP core_cg TIMEOUT 300)
    list(APPEND _hil_cmd --core-instructions ${_core_cg})
  else()
    message(STATUS "cellguard: benchmarks off, so the HIL run has no core instruction count")
  endif()
  add_test(NAME hil_scenarios COMMAND ${_hil_cmd})
  # The second human-speed model (SPEC §7): every scenario with people once more, with the cell
  # override that switches the shipped cell's ssm.human_speed (issue 9; both models are held to
  # the truth in CI).
  set(_people_scenarios "")
  foreach(_f IN LISTS _hil_scenarios)
    file(STRINGS ${_f} _people REGEX "^people:")
    if(_people)
      list(APPEND _people_scenarios ${_f})
    endif()
  endforeach()
  add_test(NAME hil_scenarios_other_human_speed
    COMMAND cellguard-hil run ${_people_scenarios} --config ${CMAKE_SOURCE_DIR}/config/cell.yaml
            --cell-override ${CMAKE_SOURCE_DIR}/config/variants/human-speed-measured.yaml
            --out ${CMAKE_BINARY_DIR}/hil-out-measured --no-progress --no-plots)
  set_tests_properties(hil_scenarios_other_human_speed PROPERTIES LABELS "hil;SR-03" TIMEOUT 600 RUN_SERIAL TRUE
    FIXTURES_REQUIRED config_pki)
  # The whole set takes about 4 minutes of scenario time plus the plots; the bound leaves room
  # for a loaded machine. RUN_SERIAL: timing verdicts must not share the CPUs with other tests.
  # Labels: the union of the scenarios' `requirements:` (each scenario is traced on its own in the
  # audit from summary.json), SR-12 (every run's timing evidence is read by the rig) and SR-13
  # (the rig runs the shipped cell secured: its PKI from the config_pki fixture).
  set_tests_properties(hil_scenarios PROPERTIES LABELS "hil;SR-01;SR-02;SR-03;SR-04;SR-05;SR-06;SR-08;SR-11;SR-12;SR-13"
    TIMEOUT 1200 RUN_SERIAL TRUE FIXTURES_REQUIRED config_pki)
  if(CELLGUARD_BUILD_BENCHMARKS)
    set_tests_properties(hil_scenarios PROPERTIES FIXTURES_REQUIRED "core_cg;config_pki")
  endif()
else()
  message(STATUS "tests/hil: the shipped HIL scenario set (label hil) is registered in Release builds without "
                 "sanitizers only (its verdicts include timing figures); this build (CMAKE_BUILD_TYPE="
                 "${CMAKE_BUILD_TYPE}, CELLGUARD_SANITIZE=${CELLGUARD_SANITIZE}) runs the HIL unit and no-orphan "
                 "tests only")
endif()
