# Build-time check that Cyclone DDS's C API stays inside drivers/dds (issue 10): no other
# production source includes dds/ headers or calls a dds_* function, and drivers/dds's public
# headers do not include dds/dds.h (so whoever includes them gets opaque handles, not the raw
# API). Everyone else reads through link::TypedReader and writes through link::RegisteredWriter.
# Tests of the link itself (tests/link, tests/bench/bench_link.cpp) may probe DDS directly.
# Script mode:  cmake -DSOURCE_DIR=<repo> -DSTAMP=<file> -P check_dds_confined.cmake
cmake_minimum_required(VERSION 3.25)

set(_roots apps config core hil rt drivers/camera drivers/common drivers/kinect drivers/robot drivers/sim)
set(_files "")
foreach(r ${_roots})
  file(GLOB_RECURSE _f "${SOURCE_DIR}/${r}/*.hpp" "${SOURCE_DIR}/${r}/*.cpp" "${SOURCE_DIR}/${r}/*.h")
  list(APPEND _files ${_f})
endforeach()
file(GLOB_RECURSE _public "${SOURCE_DIR}/drivers/dds/include/*.hpp")

set(_errors "")
foreach(f ${_files} ${_public})
  set(_is_public FALSE)
  if(f IN_LIST _public)
    set(_is_public TRUE)
  endif()
  file(STRINGS "${f}" _lines)
  set(_n 0)
  foreach(line IN LISTS _lines)
    math(EXPR _n "${_n} + 1")
    string(REGEX REPLACE "//.*$" "" code "${line}")
    if(code MATCHES "^[ \t]*#[ \t]*include[ \t]*[<\"](dds/[^>\"]+)[>\"]")
      string(APPEND _errors "${f}:${_n}: includes <${CMAKE_MATCH_1}> outside drivers/dds/src\n")
    endif()
    if(NOT _is_public AND " ${code}" MATCHES "[^A-Za-z0-9_:.]dds_[a-z_]+[ \t]*\\(")
      string(APPEND _errors "${f}:${_n}: calls Cyclone's C API outside drivers/dds: ${line}\n")
    endif()
  endforeach()
endforeach()

if(_errors)
  message(FATAL_ERROR "Cyclone DDS used outside drivers/dds (use link::TypedReader / RegisteredWriter):\n${_errors}")
endif()
file(WRITE "${STAMP}" "ok\n")
