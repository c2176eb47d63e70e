# Config loader tests (SR-09): the default loads; every kind of invalid file is rejected with
# the right line, column and key. The link.security section and its credential checks (SR-13).
cellguard_add_test(cellguard_test_config
  SOURCES test_config.cpp
  LIBS cellguard::config
  LABELS config SR-09
  TIMEOUT 60)

cellguard_add_test(cellguard_test_config_security
  SOURCES test_config_security.cpp
  LIBS cellguard::config
  LABELS config security SR-09 SR-13
  TIMEOUT 120)
target_compile_definitions(cellguard_test_config_security PRIVATE
  CELLGUARD_MAKE_PKI="${CMAKE_SOURCE_DIR}/toolchain/make-pki.sh")

# check-config's warnings about clocks across hosts (issue 13), through the real executable.
if(TARGET cellguard)
  cellguard_add_test(cellguard_test_check_config_clock
    SOURCES test_check_config_clock.cpp
    LABELS config SR-15 SR-01
    TIMEOUT 60)
  target_compile_definitions(cellguard_test_check_config_clock PRIVATE
    CELLGUARD_EXE="$<TARGET_FILE:cellguard>" CELLGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(cellguard_test_check_config_clock cellguard)
endif()

# The calibration files' own FileStorage reader (SR-09, SR-14): OpenCV's writer is the oracle.
cellguard_add_test(cellguard_test_filestorage_reader
  SOURCES test_filestorage_reader.cpp
  LIBS cellguard::config opencv_core
  LABELS config SR-09 SR-14
  TIMEOUT 60)
target_include_directories(cellguard_test_filestorage_reader PRIVATE ${CMAKE_SOURCE_DIR}/config/src)
