# One GoogleTest executable per label folder; every test case becomes a CTest test with the
# folder's label, so `ctest -L validation` runs one group.
include(GoogleTest)
foreach(label unit validation stability cli crossval)
    file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${label}/*.cpp)
    if(NOT test_sources)
        continue()
    endif()
    add_executable(${label}_tests ${test_sources})
    target_link_libraries(${label}_tests PRIVATE lbmtrace_reference lbmtrace_gpu GTest::gtest_main)
    target_compile_definitions(${label}_tests PRIVATE
        LBMTRACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        LBMTRACE_BINARY="$<TARGET_FILE:lbmtrace>"
        LBMTRACE_CMAKE="${CMAKE_COMMAND}")
    add_dependencies(${label}_tests lbmtrace)
    gtest_discover_tests(${label}_tests
        WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
        PROPERTIES LABELS ${label}
        DISCOVERY_TIMEOUT 60)
endforeach()

# The render validation tests build their input as `lbmtrace render --step N` does.
if(TARGET validation_tests)
    target_sources(validation_tests PRIVATE ${PROJECT_SOURCE_DIR}/tools/lbmtrace/render_input.cpp)
endif()

# The render cross-validation renders the golden frames as `lbmtrace golden` defines them.
if(TARGET crossval_tests)
    target_sources(crossval_tests PRIVATE ${PROJECT_SOURCE_DIR}/tools/lbmtrace/render_input.cpp
                                          ${PROJECT_SOURCE_DIR}/tools/lbmtrace/golden_frames.cpp)
endif()

# The fuzzing corpus runs through the fuzz targets' own code (tests/fuzz/fuzz_inputs.h).
if(TARGET unit_tests)
    target_sources(unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_inputs.cpp
                                      ${PROJECT_SOURCE_DIR}/tools/lbmtrace/user_grid.cpp)
endif()
