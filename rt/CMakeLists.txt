# cellguard::rt — the real-time runtime (SPEC §1, SR-01/07/08/11/12): lock-free rings, the
# fixed-rate loop runner, watchdogs, timing evidence, allocation guard, record and replay.
#
# Two libraries, because the loop thread and the service threads follow different rules:
#   cellguard_rt_loop  code that runs on the control-loop thread (RT flags: no exceptions; RTTI
#                      kept, see below),
#   cellguard_rt       the non-real-time service threads around it (record writer, replay reader,
#                      evidence JSON, spdlog logger, the Runtime assembly). Links rt_loop.
# cellguard::rt is the one target the rest of the tree links.
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)

# The one clock helper (clock.hpp: monotonic_now_ns, sleep_until_ns), header-only, for code that
# does not link rt (drivers, the Kinect helper process).
add_library(cellguard_rt_clock INTERFACE)
add_library(cellguard::rt_clock ALIAS cellguard_rt_clock)
target_include_directories(cellguard_rt_clock INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)

add_library(cellguard_rt_loop STATIC
  src/alloc_guard.cpp
  src/clock.cpp
  src/control_loop.cpp
  src/crc32.cpp
  src/loop_runner.cpp
  src/names.cpp
  src/params.cpp
  src/realtime.cpp
  src/record_format.cpp
  src/watchdog.cpp)
target_include_directories(cellguard_rt_loop PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(cellguard_rt_loop PUBLIC cellguard::core Threads::Threads)
cellguard_target_defaults(cellguard_rt_loop RT)
# RT flags, but RTTI kept: rt's public interfaces (Clock, Tickable, HeartbeatSource) are
# polymorphic and implemented by code built with RTTI (tests, apps); their vtables must carry
# typeinfo or UBSan's vptr check fails to link / misfires. rt uses no dynamic_cast or typeid,
# so this costs nothing at run time. Exceptions stay off.
target_compile_options(cellguard_rt_loop PRIVATE -frtti)
# The replaced global operator new must keep the standard contract (throw std::bad_alloc) for the
# other threads of the process, so this one file is built with exceptions (see alloc_guard.cpp).
set_source_files_properties(src/alloc_guard.cpp PROPERTIES COMPILE_OPTIONS "-fexceptions")

add_library(cellguard_rt STATIC
  src/evidence.cpp
  src/host_audit.cpp
  src/loop_logger.cpp
  src/record_reader.cpp
  src/record_writer.cpp
  src/replay.cpp
  src/runtime.cpp
  src/service_threads.cpp)
add_library(cellguard::rt ALIAS cellguard_rt)
target_link_libraries(cellguard_rt PUBLIC cellguard_rt_loop nlohmann_json::nlohmann_json
  spdlog::spdlog Threads::Threads)
cellguard_target_defaults(cellguard_rt)

cellguard_header_checks(cellguard_rt ${CMAKE_CURRENT_SOURCE_DIR}/include)
