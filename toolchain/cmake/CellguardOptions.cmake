# Project-wide build options: warnings, sanitizers, clang-tidy, the real-time/pure code flags.
include_guard(GLOBAL)

option(CELLGUARD_WERROR "Treat warnings as errors (CI)" OFF)
set(CELLGUARD_SANITIZE "" CACHE STRING "Sanitizers: '', 'address,undefined' or 'thread'")
option(CELLGUARD_CLANG_TIDY "Run clang-tidy while compiling cellguard targets" OFF)
# Debug information of sanitizer builds: -g (full, for a debugger) or -g1 (line tables only:
# every sanitizer report still names file:line; the CI presets use it, it builds ~20% faster).
set(CELLGUARD_SANITIZE_DEBUG_INFO "-g" CACHE STRING "Debug information in sanitizer builds: -g or -g1")

if(CELLGUARD_SANITIZE)
  set(_cg_san_flags -fsanitize=${CELLGUARD_SANITIZE} -fno-omit-frame-pointer ${CELLGUARD_SANITIZE_DEBUG_INFO})
  if(CELLGUARD_SANITIZE MATCHES "undefined")
    list(APPEND _cg_san_flags -fno-sanitize-recover=undefined)
  endif()
  add_compile_options(${_cg_san_flags})
  add_link_options(-fsanitize=${CELLGUARD_SANITIZE})
  # GCC says which sanitizer runs with __SANITIZE_ADDRESS__/__SANITIZE_THREAD__ (rt's allocation
  # counters then use the sanitizer's hooks instead of replacing malloc); clang 14 does not.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    if(CELLGUARD_SANITIZE MATCHES "address")
      add_compile_definitions(__SANITIZE_ADDRESS__=1)
    endif()
    if(CELLGUARD_SANITIZE MATCHES "thread")
      add_compile_definitions(__SANITIZE_THREAD__=1)
    endif()
  endif()
endif()
option(CELLGUARD_FUZZ "Build the libFuzzer targets of tests/fuzz (clang, preset fuzz)" OFF)

if(CELLGUARD_CLANG_TIDY)
  find_program(CELLGUARD_CLANG_TIDY_EXE NAMES clang-tidy-14 clang-tidy REQUIRED)
endif()

# cellguard_target_defaults(<target> [PURE] [RT])
#   Warnings for every cellguard target (STYLE 15).
#   PURE/RT: -fno-exceptions -fno-rtti (STYLE 9): errors in the hot path are values.
function(cellguard_target_defaults target)
  cmake_parse_arguments(ARG "PURE;RT" "" "" ${ARGN})
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion
    -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
    -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
  if(CELLGUARD_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC 12's -Wmaybe-uninitialized reports false positives inside libstdc++ (std::regex's
    # std::function states) when sanitizer instrumentation meets -O1; GCC documents that
    # sanitizers make this warning unreliable. The Release -Werror build (CI step 4) keeps it.
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
  endif()
  if(CELLGUARD_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(ARG_PURE OR ARG_RT)
    target_compile_options(${target} PRIVATE -fno-exceptions -fno-rtti)
  endif()
  if(CELLGUARD_CLANG_TIDY)
    set_target_properties(${target} PROPERTIES CXX_CLANG_TIDY "${CELLGUARD_CLANG_TIDY_EXE}")
  endif()
endfunction()

# cellguard_header_checks(<target> <include_root> <glob>)
#   Each public header must compile on its own (ETL's syntax_check habit).
function(cellguard_header_checks target include_root)
  file(GLOB_RECURSE _headers RELATIVE ${include_root} CONFIGURE_DEPENDS ${include_root}/*.hpp)
  set(_srcs)
  foreach(h ${_headers})
    string(MAKE_C_IDENTIFIER ${h} _id)
    set(_src ${CMAKE_CURRENT_BINARY_DIR}/header_check/${_id}.cpp)
    file(GENERATE OUTPUT ${_src} CONTENT "#include <${h}>\n#include <${h}>\n")
    list(APPEND _srcs ${_src})
  endforeach()
  if(_srcs)
    add_library(${target}_header_check OBJECT ${_srcs})
    target_link_libraries(${target}_header_check PRIVATE ${target})
    cellguard_target_defaults(${target}_header_check)
  endif()
endfunction()
