cmake_minimum_required(VERSION 3.25)
project(lbmtrace VERSION 0.1.0 LANGUAGES CXX)

option(LBMTRACE_OPENCL "Build the OpenCL port (tests need it)" ON)
option(LBMTRACE_GL "Build the EGL/GL pipeline (tests need it)" ON)
option(LBMTRACE_TESTS "Build the GoogleTest suites" ON)
option(LBMTRACE_NATIVE "Compile for the build machine's CPU (-march=native)" ON)
option(LBMTRACE_FUZZ "Build only the libFuzzer targets (clang; tests/fuzz/README.md)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# No contraction into fused multiply-adds: GCC fuses by default for C++ (-ffp-contract=fast)
# wherever -march=native finds FMA, so the reference's float results would depend on the build
# machine, and the OpenCL kernels (FP_CONTRACT OFF) could not reproduce them.
add_compile_options(-Wall -Wextra -fno-math-errno -ffp-contract=off)
if(LBMTRACE_NATIVE)
    add_compile_options(-march=native)
endif()

# Sanitizer builds (tools/test --sanitize): our targets only; the Debian libraries they link stay
# uninstrumented, which is why tools/sanitizers/*.supp may name them (and nothing of ours).
set(LBMTRACE_SANITIZE "" CACHE STRING "Sanitizer build: address (ASan + UBSan), thread (TSan) or empty")
set_property(CACHE LBMTRACE_SANITIZE PROPERTY STRINGS "" address thread)
if(LBMTRACE_SANITIZE STREQUAL "address")
    set(sanitize_flags -fsanitize=address,undefined -fno-omit-frame-pointer
                       -fno-sanitize-recover=undefined)
elseif(LBMTRACE_SANITIZE STREQUAL "thread")
    set(sanitize_flags -fsanitize=thread -fno-omit-frame-pointer)
elseif(NOT LBMTRACE_SANITIZE STREQUAL "")
    message(FATAL_ERROR "LBMTRACE_SANITIZE is '${LBMTRACE_SANITIZE}'; expected address, thread or empty")
endif()
add_compile_options(${sanitize_flags})
add_link_options(${sanitize_flags})

# Dependencies: Debian 12 packages only (tools/bootstrap installs them).
find_package(TBB REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(glm REQUIRED)
find_package(embree 3 REQUIRED)
# Debian's OpenVDB ships a find module rather than a config file.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
# Debian's OpenImageIO config references OpenCV headers that its -dev package does not pull in,
# so it is found through its pkg-config file instead.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
if(LBMTRACE_OPENCL)
    find_package(OpenCL REQUIRED)
endif()
if(LBMTRACE_GL)
    find_package(OpenGL REQUIRED COMPONENTS EGL)
    pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
endif()

if(LBMTRACE_FUZZ)
    add_subdirectory(tests/fuzz)
    return()
endif()
add_subdirectory(common)
add_subdirectory(reference)
add_subdirectory(gpu)
add_subdirectory(tools)
if(LBMTRACE_TESTS)
    enable_testing()
    find_package(GTest REQUIRED)
    add_subdirectory(tests)
endif()
