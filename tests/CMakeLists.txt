# One GoogleTest executable per label folder; every test suite becomes a CTest test with the
# folder's label, so `ctest -L validation` runs one group and `ctest -R Vdb` the suites named so
# (tests/cmake/register_suites.cmake says why suites, not cases).
# The offline shader check (tests/unit/gl_shaders_offline_test.cpp) runs Debian's
# glslangValidator (glslang-tools, which tools/bootstrap installs); without it that test fails
# and says so.
find_program(LBMTRACE_GLSLANG_EXECUTABLE glslangValidator)
if(NOT LBMTRACE_GLSLANG_EXECUTABLE)
    set(LBMTRACE_GLSLANG_EXECUTABLE glslangValidator-not-found)
endif()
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
        LBMTRACE_CMAKE="${CMAKE_COMMAND}"
        LBMTRACE_GLSLANG="${LBMTRACE_GLSLANG_EXECUTABLE}")
    add_dependencies(${label}_tests lbmtrace)
    set(suites_file ${CMAKE_CURRENT_BINARY_DIR}/${label}_suites.cmake)
    # Seconds each of the longest suites took on 2 cores (a clean-clone run of the suite).
    set(suite_costs "GoldenCli=61|LbmCrossval=34|MassConservation=32|FreeSurfaceFeatures=31")
    string(APPEND suite_costs "|Files/BadSceneTest=27|DropSplash=22|CheckpointCli=18")
    string(APPEND suite_costs "|AllScenes/GoldenOnOpenCl=18|MemoryLimit=17|RenderCli=15")
    string(APPEND suite_costs "|AllScenes/GoldenOnGl=63|GoldenTraceFrames/RayLogsOnGl=60")
    string(APPEND suite_costs "|FillTextureOnGl=23")
    add_custom_command(OUTPUT ${suites_file}
        COMMAND ${CMAKE_COMMAND} -D EXE=$<TARGET_FILE:${label}_tests> -D LABEL=${label}
                -D WORKDIR=${PROJECT_BINARY_DIR} -D OUT=${suites_file} "-D COSTS=${suite_costs}"
                -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/register_suites.cmake
        DEPENDS ${label}_tests ${CMAKE_CURRENT_SOURCE_DIR}/cmake/register_suites.cmake
        COMMENT "Registering the suites of ${label}_tests with CTest"
        VERBATIM)
    add_custom_target(${label}_suites ALL DEPENDS ${suites_file})
    # Until the executable is built there are no suites to run: a test that says so fails.
    file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${label}_include.cmake
        "if(EXISTS [=[${suites_file}]=])\n  include([=[${suites_file}]=])\nelse()\n"
        "  add_test(${label}_tests_NOT_BUILT ${label}_tests_NOT_BUILT)\nendif()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
        ${CMAKE_CURRENT_BINARY_DIR}/${label}_include.cmake)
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
