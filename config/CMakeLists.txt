# cellguard::config — the strict cell-configuration loader (SR-09), the default cell.yaml and
# calibration files, compiled into the binary so cellguard runs with no files around.
find_package(yaml-cpp REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core)

# Files embedded into the binary, relative to this folder. Edits re-embed on the next build.
set(_embedded cell.yaml calibration/camera.yaml calibration/kinect.yaml)
set(_embedded_abs)
foreach(f ${_embedded})
  list(APPEND _embedded_abs ${CMAKE_CURRENT_SOURCE_DIR}/${f})
endforeach()
set(_embedded_cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_files.cpp)
string(REPLACE ";" "|" _embedded_arg "${_embedded}")
add_custom_command(OUTPUT ${_embedded_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUT=${_embedded_cpp} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}
          "-DFILES=${_embedded_arg}" -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${_embedded_abs} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed.cmake
  COMMENT "Embedding the default cell configuration"
  VERBATIM)

add_library(cellguard_config STATIC src/filestorage_reader.cpp src/loader.cpp src/reference.cpp src/security_section.cpp src/yaml_reader.cpp
  ${_embedded_cpp})
# The folder the embedded default cell stands for: its link.security paths (the PKI, never
# embedded) resolve there. The source tree's config/ for a build; /etc/cellguard in a package.
set(CELLGUARD_DEFAULT_CONFIG_DIR "${CMAKE_CURRENT_SOURCE_DIR}" CACHE PATH
  "where the embedded default cell's link.security files (security/...) are looked for")
target_compile_definitions(cellguard_config PRIVATE CELLGUARD_DEFAULT_CONFIG_DIR="${CELLGUARD_DEFAULT_CONFIG_DIR}")
add_library(cellguard::config ALIAS cellguard_config)
target_include_directories(cellguard_config PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(cellguard_config PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(cellguard_config SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cellguard_config PUBLIC cellguard::core cellguard::rt cellguard::camera cellguard::kinect
  cellguard::link cellguard::robot yaml-cpp PRIVATE opencv_core)
cellguard_target_defaults(cellguard_config)
cellguard_header_checks(cellguard_config ${CMAKE_CURRENT_SOURCE_DIR}/include)
