# Build-time proof that core/ stays pure (SPEC §1, STYLE 2). Run in script mode:
#   cmake -DSOURCE_DIR=<core dir> [-DARCHIVE=<libcellguard_core.a> -DNM=<nm>] -P check_core_purity.cmake
# 1. Source scan: no include of OpenCV, libfreenect, DDS, threads, clocks, I/O or allocating
#    containers, and no new/malloc/throw/try in core's own files.
# 2. Object scan: the compiled archive references no allocator, exception, clock, thread or
#    stdio symbol, whatever a header might have pulled in.
cmake_minimum_required(VERSION 3.25)

set(_forbidden_includes
  "opencv2/" "opencv/" "libfreenect" "dds/" "ddsc/" "yaml-cpp/" "spdlog/" "fmt/" "CLI/" "boost/"
  "thread" "mutex" "shared_mutex" "condition_variable" "future" "semaphore" "stop_token"
  "chrono" "ctime" "time.h" "iostream" "fstream" "sstream" "istream" "ostream" "cstdio" "stdio.h"
  "vector" "string" "map" "unordered_map" "set" "unordered_set" "list" "deque" "queue" "stack"
  "memory" "functional" "regex" "filesystem" "any" "exception" "stdexcept" "new")
set(_forbidden_tokens
  "[^A-Za-z0-9_]new[ \t]+[A-Za-z_:]" "[^A-Za-z0-9_]malloc[ \t]*\\(" "[^A-Za-z0-9_]calloc[ \t]*\\("
  "[^A-Za-z0-9_]realloc[ \t]*\\(" "[^A-Za-z0-9_]throw[^A-Za-z0-9_]" "[^A-Za-z0-9_]try[ \t]*{"
  "steady_clock" "system_clock" "high_resolution_clock" "clock_gettime" "std::vector" "std::string"
  "std::function" "make_unique" "make_shared")

file(GLOB_RECURSE _files "${SOURCE_DIR}/*.hpp" "${SOURCE_DIR}/*.cpp" "${SOURCE_DIR}/*.h")
set(_errors "")
foreach(f ${_files})
  file(STRINGS "${f}" _lines)
  set(_n 0)
  foreach(line IN LISTS _lines)
    math(EXPR _n "${_n} + 1")
    string(REGEX REPLACE "//.*$" "" code "${line}")
    if(code MATCHES "^[ \t]*#[ \t]*include[ \t]*[<\"]([^>\"]+)[>\"]")
      set(inc "${CMAKE_MATCH_1}")
      foreach(bad ${_forbidden_includes})
        if(inc STREQUAL bad OR inc MATCHES "^${bad}")
          if(NOT inc MATCHES "^cellguard/" AND NOT inc MATCHES "^Eigen/")
            string(APPEND _errors "${f}:${_n}: forbidden include <${inc}>\n")
          endif()
        endif()
      endforeach()
    endif()
    foreach(tok ${_forbidden_tokens})
      if(" ${code}" MATCHES "${tok}")
        string(APPEND _errors "${f}:${_n}: forbidden construct matching '${tok}': ${line}\n")
      endif()
    endforeach()
  endforeach()
endforeach()

if(ARCHIVE)
  execute_process(COMMAND ${NM} -u -C "${ARCHIVE}" OUTPUT_VARIABLE _syms RESULT_VARIABLE _rc)
  if(NOT _rc EQUAL 0)
    string(APPEND _errors "${ARCHIVE}: nm failed (${_rc})\n")
  endif()
  string(REPLACE "\n" ";" _symlist "${_syms}")
  foreach(s IN LISTS _symlist)
    string(STRIP "${s}" s)
    string(REGEX REPLACE "^U[ \t]+" "" s "${s}")
    if(s MATCHES "^(operator new|operator delete|malloc|calloc|realloc|posix_memalign|aligned_alloc|__cxa_throw|__cxa_allocate_exception|__cxa_begin_catch|clock_gettime|clock_nanosleep|nanosleep|time|gettimeofday|pthread_|fopen|fwrite|fread|printf|fprintf|puts|std::__throw_|std::thread|std::mutex|std::chrono::_V2::(steady|system)_clock::now)")
      string(APPEND _errors "${ARCHIVE}: core references forbidden symbol '${s}'\n")
    endif()
  endforeach()
endif()

if(_errors)
  message(FATAL_ERROR "core purity check failed:\n${_errors}")
endif()
message(STATUS "core purity check: ${SOURCE_DIR} clean")
