# cellguard::link — Cyclone DDS types, QoS, the controller's publisher and receivers (SPEC §9).
find_package(CycloneDDS REQUIRED)
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)

# DDS Security (SR-13): Cyclone's built-in plugins (Debian ships them in a folder of their own,
# outside the loader's search path, so the participant QoS names them by absolute path).
get_target_property(_ddsc_lib CycloneDDS::ddsc LOCATION)
get_filename_component(_ddsc_dir "${_ddsc_lib}" DIRECTORY)
find_path(CELLGUARD_DDS_SECURITY_PLUGIN_DIR libdds_security_auth.so
  PATHS ${_ddsc_dir}/libddsc0debian ${_ddsc_dir} NO_DEFAULT_PATH
  DOC "folder of Cyclone DDS's security plugins (libdds_security_{auth,ac,crypto}.so)")
if(NOT CELLGUARD_DDS_SECURITY_PLUGIN_DIR)
  message(WARNING "cellguard: Cyclone DDS's security plugins not found beside ${_ddsc_lib}; secured "
                  "participants will fail to start (set CELLGUARD_DDS_SECURITY_PLUGIN_DIR)")
  set(CELLGUARD_DDS_SECURITY_PLUGIN_DIR "")
endif()
set(CELLGUARD_MAKE_PKI_COMMAND "${CMAKE_SOURCE_DIR}/toolchain/make-pki.sh" CACHE STRING
  "the command named in the error when a cell's credentials are missing (packages: the installed script)")

# One IDL body, generated under two module names: native (cellguard::msg::X) and ROS 2
# (cellguard_msgs::msg::dds_::X_). See idl/cellguard_types.idl.in.
set(_idl_dir ${CMAKE_CURRENT_BINARY_DIR}/idl)
set(MODULE_OPEN "module cellguard { module msg {")
set(MODULE_CLOSE "}; };")
set(S "")
configure_file(idl/cellguard_types.idl.in ${_idl_dir}/cellguard_types.idl @ONLY)
set(MODULE_OPEN "module cellguard_msgs { module msg { module dds_ {")
set(MODULE_CLOSE "}; }; };")
set(S "_")
configure_file(idl/cellguard_types.idl.in ${_idl_dir}/cellguard_types_ros2.idl @ONLY)
idlc_generate(TARGET cellguard_link_idl
  FILES ${_idl_dir}/cellguard_types.idl ${_idl_dir}/cellguard_types_ros2.idl
  DEFAULT_EXTENSIBILITY final)

# Generated C in its own library, without cellguard's C++ warning set.
add_library(cellguard_link_types STATIC)
target_link_libraries(cellguard_link_types PRIVATE cellguard_link_idl)
target_link_libraries(cellguard_link_types PUBLIC CycloneDDS::ddsc)
target_include_directories(cellguard_link_types PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
set_target_properties(cellguard_link_types PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(cellguard_link STATIC
  src/clock_estimate.cpp
  src/clock_sync.cpp
  src/dds_xml.cpp
  src/doorbell.cpp
  src/mapping.cpp
  src/node_health.cpp
  src/params.cpp
  src/participant.cpp
  src/publisher.cpp
  src/qos.cpp
  src/reader.cpp
  src/receiver.cpp
  src/security.cpp
  src/topics.cpp
  src/writer.cpp)
add_library(cellguard::link ALIAS cellguard_link)
target_include_directories(cellguard_link PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(cellguard_link PUBLIC cellguard::core cellguard::driver_common cellguard_link_types
  CycloneDDS::ddsc Threads::Threads PRIVATE OpenSSL::Crypto)
set_source_files_properties(src/security.cpp PROPERTIES COMPILE_DEFINITIONS
  "CELLGUARD_DDS_SECURITY_PLUGIN_DIR=\"${CELLGUARD_DDS_SECURITY_PLUGIN_DIR}\";CELLGUARD_MAKE_PKI_COMMAND=\"${CELLGUARD_MAKE_PKI_COMMAND}\"")
# Link threads are not the control loop, but their steady state is written to the same rules
# (errors as values, no allocation); start-up code reports failures with LinkError.
cellguard_target_defaults(cellguard_link)
cellguard_header_checks(cellguard_link ${CMAKE_CURRENT_SOURCE_DIR}/include)

# The build proves Cyclone's C API stays in here (issue 10): a scan of every other production
# source and of this library's public headers, re-run whenever one of them changes.
set(_dds_scan_roots apps config core hil rt drivers/camera drivers/common drivers/kinect drivers/robot drivers/sim
  drivers/dds/include)
set(_dds_scan_globs "")
foreach(r ${_dds_scan_roots})
  list(APPEND _dds_scan_globs ${PROJECT_SOURCE_DIR}/${r}/*.hpp ${PROJECT_SOURCE_DIR}/${r}/*.cpp)
endforeach()
file(GLOB_RECURSE _dds_scanned CONFIGURE_DEPENDS ${_dds_scan_globs})
set(_dds_stamp ${CMAKE_CURRENT_BINARY_DIR}/dds_confined.stamp)
add_custom_command(OUTPUT ${_dds_stamp}
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DSTAMP=${_dds_stamp}
          -P ${PROJECT_SOURCE_DIR}/toolchain/cmake/check_dds_confined.cmake
  DEPENDS ${_dds_scanned} ${PROJECT_SOURCE_DIR}/toolchain/cmake/check_dds_confined.cmake
  COMMENT "Checking that Cyclone DDS is used only inside drivers/dds"
  VERBATIM)
add_custom_target(cellguard_dds_confined ALL DEPENDS ${_dds_stamp})
