# libFuzzer targets (LBMTRACE_FUZZ=ON, clang): one per input the command line parses. Only the
# parts of common/ that the parsers need are built, instrumented with ASan and UBSan
# (README.md here), at -O1: the usual level for fuzzing, and cheap to compile.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LBMTRACE_FUZZ needs clang: configure with CC=clang CXX=clang++")
endif()

# UBSan findings stop the run like ASan's instead of printing and going on.
set(fuzz_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=all)
add_library(lbmtrace_fuzz_inputs STATIC
    ${PROJECT_SOURCE_DIR}/common/atomic_file.cpp
    ${PROJECT_SOURCE_DIR}/common/child_process.cpp
    ${PROJECT_SOURCE_DIR}/common/image_compare.cpp
    ${PROJECT_SOURCE_DIR}/common/image_io.cpp
    ${PROJECT_SOURCE_DIR}/common/json_fields.cpp
    ${PROJECT_SOURCE_DIR}/common/memory_estimate.cpp
    ${PROJECT_SOURCE_DIR}/common/plausibility.cpp
    ${PROJECT_SOURCE_DIR}/common/ray_log.cpp
    ${PROJECT_SOURCE_DIR}/common/render_settings.cpp
    ${PROJECT_SOURCE_DIR}/common/scene.cpp
    ${PROJECT_SOURCE_DIR}/common/vdb_io.cpp
    ${PROJECT_SOURCE_DIR}/tools/lbmtrace/user_grid.cpp
    fuzz_inputs.cpp)
target_include_directories(lbmtrace_fuzz_inputs PUBLIC ${PROJECT_SOURCE_DIR})
# Frame pointers: ASan's fast unwinder then reaches the library frames that tools/sanitizers/lsan.supp names.
target_compile_options(lbmtrace_fuzz_inputs PUBLIC -O1 -g -fno-omit-frame-pointer
    ${fuzz_sanitizers} -fsanitize-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/ubsan_ignore.txt
    PRIVATE -fsanitize=fuzzer-no-link)
target_link_libraries(lbmtrace_fuzz_inputs
    PUBLIC glm::glm nlohmann_json::nlohmann_json fmt::fmt TBB::tbb
    PRIVATE OpenVDB::openvdb PkgConfig::OIIO)

foreach(target scene image vdb ray_log)
    add_executable(${target}_fuzz ${target}_fuzz.cpp)
    target_compile_options(${target}_fuzz PRIVATE -fsanitize=fuzzer)
    target_link_libraries(${target}_fuzz PRIVATE lbmtrace_fuzz_inputs)
    target_link_options(${target}_fuzz PRIVATE -fsanitize=fuzzer ${fuzz_sanitizers})
endforeach()
