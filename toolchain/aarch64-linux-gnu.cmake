# Cross build for aarch64 Linux (an ARM industrial PC or safety co-processor) with Debian's
# cross compiler (package g++-aarch64-linux-gnu). Eigen is header-only and architecture
# independent, so the host's /usr/include/eigen3 serves the target; nothing else is searched
# on the host.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_NM aarch64-linux-gnu-nm)
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# Eigen3's CMake package lives on the host (header-only): allow finding it there.
set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "header-only Eigen from the host")
