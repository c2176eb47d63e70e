# cellguard::link — Cyclone DDS types, QoS, the controller's publisher and receivers (SPEC §9).
find_package(CycloneDDS REQUIRED)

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
  src/doorbell.cpp
  src/mapping.cpp
  src/params.cpp
  src/participant.cpp
  src/publisher.cpp
  src/qos.cpp
  src/receiver.cpp
  src/topics.cpp
  src/writer.cpp)
add_library(cellguard::link ALIAS cellguard_link)
target_include_directories(cellguard_link PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(cellguard_link PUBLIC cellguard::core cellguard::driver_common cellguard_link_types
  CycloneDDS::ddsc Threads::Threads)
# Link threads are not the control loop, but their steady state is written to the same rules
# (errors as values, no allocation); start-up code reports failures with LinkError.
cellguard_target_defaults(cellguard_link)
cellguard_header_checks(cellguard_link ${CMAKE_CURRENT_SOURCE_DIR}/include)
