# Native x86-64 Linux with Debian's clang 14: the libFuzzer build (preset `fuzz`, SR-14).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR x86_64)
set(CMAKE_C_COMPILER clang-14)
set(CMAKE_CXX_COMPILER clang++-14)
