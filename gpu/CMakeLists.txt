# GPU port: OpenCL (cl/) and EGL/GL (gl/). Each external API is touched by one adapter file.
add_library(lbmtrace_gpu STATIC)
target_link_libraries(lbmtrace_gpu PUBLIC lbmtrace_common)
# The port's gas regions are plain C++ (labelled on the host): built without OpenCL too, so their
# unit test runs everywhere.
set(cl_host_sources ${CMAKE_CURRENT_SOURCE_DIR}/cl/cl_gas_regions.cpp)
target_sources(lbmtrace_gpu PRIVATE ${cl_host_sources})
# The tracer programs' host side that OpenCL and GL share (no API of either).
target_sources(lbmtrace_gpu PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/trace_host.cpp)

# The port shares only common/ with the reference: it neither links lbmtrace_reference nor may
# any file under gpu/ include from reference/ (checked before the library compiles).
file(GLOB_RECURSE gpu_port_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.h
     ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/*.cl
     ${CMAKE_CURRENT_SOURCE_DIR}/*.glsl ${CMAKE_CURRENT_SOURCE_DIR}/*.comp
     ${CMAKE_CURRENT_SOURCE_DIR}/*.vert ${CMAKE_CURRENT_SOURCE_DIR}/*.frag)
set(include_check ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_includes.cmake)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/include_check.stamp
    COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}
            -DSTAMP=${CMAKE_CURRENT_BINARY_DIR}/include_check.stamp -P ${include_check}
    DEPENDS ${gpu_port_files} ${include_check}
    COMMENT "Checking that gpu/ includes nothing from reference/")
add_custom_target(gpu_include_check DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/include_check.stamp)
add_dependencies(lbmtrace_gpu gpu_include_check)
if(LBMTRACE_OPENCL)
    file(GLOB cl_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cl/*.cpp)
    list(REMOVE_ITEM cl_sources ${cl_host_sources})
    target_sources(lbmtrace_gpu PRIVATE ${cl_sources})
    target_compile_definitions(lbmtrace_gpu PUBLIC LBMTRACE_WITH_OPENCL=1
                               CL_HPP_TARGET_OPENCL_VERSION=120 CL_HPP_MINIMUM_OPENCL_VERSION=120
                               CL_TARGET_OPENCL_VERSION=120)
    target_link_libraries(lbmtrace_gpu PRIVATE OpenCL::OpenCL)

    # Kernels: the lattice tables come from common/lattice.h through a generated header, and
    # every cl/kernels/*.cl, the tracer's joined parts and that header are embedded as C++
    # strings at build time.
    add_executable(lattice_defines cl/generate/lattice_defines.cpp)
    target_include_directories(lattice_defines PRIVATE ${PROJECT_SOURCE_DIR})
    set(cl_generated ${CMAKE_CURRENT_BINARY_DIR}/cl_generated)
    add_custom_command(OUTPUT ${cl_generated}/lattice_defines.h
        COMMAND ${CMAKE_COMMAND} -E make_directory ${cl_generated}
        COMMAND lattice_defines > ${cl_generated}/lattice_defines.h
        DEPENDS lattice_defines
        COMMENT "Generating the kernels' lattice header from common/lattice.h")
    # The tracer's program is one file per concept (cl/kernels/trace/), joined in this order, each
    # part after the ones it uses, with #line directives (concat_sources.cmake).
    set(trace_parts base volume dda cubic_root ray_log mesh_intersect surface_methods floor_boxes
                    scene optics shading tracer camera photons)
    set(trace_inputs)
    foreach(part ${trace_parts})
        list(APPEND trace_inputs ${CMAKE_CURRENT_SOURCE_DIR}/cl/kernels/trace/${part}.cl)
    endforeach()
    set(concat_script ${CMAKE_CURRENT_SOURCE_DIR}/cmake/concat_sources.cmake)
    string(REPLACE ";" "," trace_input_list "${trace_inputs}")  # one argument to the script
    add_custom_command(OUTPUT ${cl_generated}/trace.cl
        COMMAND ${CMAKE_COMMAND} -E make_directory ${cl_generated}
        COMMAND ${CMAKE_COMMAND} "-DINPUTS=${trace_input_list}" -DBASE=${CMAKE_CURRENT_SOURCE_DIR}/cl/kernels
                -DOUTPUT=${cl_generated}/trace.cl -P ${concat_script}
        DEPENDS ${trace_inputs} ${concat_script}
        COMMENT "Joining the tracer's kernel parts"
        VERBATIM)
    set(embed_script ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_source.cmake)
    file(GLOB cl_kernels CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cl/kernels/*.cl)
    set(embedded)
    foreach(input ${cl_kernels} ${cl_generated}/trace.cl ${cl_generated}/lattice_defines.h)
        get_filename_component(stem ${input} NAME_WE)
        set(output ${cl_generated}/${stem}_embedded.cpp)
        add_custom_command(OUTPUT ${output}
            COMMAND ${CMAKE_COMMAND} -DINPUT=${input} -DOUTPUT=${output} -DSYMBOL=${stem}_source
                    -P ${embed_script}
            DEPENDS ${input} ${embed_script}
            COMMENT "Embedding ${stem}")
        list(APPEND embedded ${output})
    endforeach()
    target_sources(lbmtrace_gpu PRIVATE ${embedded})
endif()
if(LBMTRACE_GL)
    file(GLOB gl_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gl/*.cpp)
    target_sources(lbmtrace_gpu PRIVATE ${gl_sources})
    # Every shader file under gl/shaders/ is embedded as a C++ string at build time, in one
    # table that gl/gl_shaders.h reads (by path relative to gl/shaders/).
    file(GLOB_RECURSE gl_shader_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gl/shaders/*.glsl
         ${CMAKE_CURRENT_SOURCE_DIR}/gl/shaders/*.comp ${CMAKE_CURRENT_SOURCE_DIR}/gl/shaders/*.vert
         ${CMAKE_CURRENT_SOURCE_DIR}/gl/shaders/*.frag)
    list(SORT gl_shader_files)
    set(gl_generated ${CMAKE_CURRENT_BINARY_DIR}/gl_generated)
    set(shader_script ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake)
    string(REPLACE ";" "," gl_shader_list "${gl_shader_files}")
    add_custom_command(OUTPUT ${gl_generated}/gl_shaders_embedded.cpp
        COMMAND ${CMAKE_COMMAND} -E make_directory ${gl_generated}
        COMMAND ${CMAKE_COMMAND} "-DINPUTS=${gl_shader_list}"
                -DBASE=${CMAKE_CURRENT_SOURCE_DIR}/gl/shaders
                -DOUTPUT=${gl_generated}/gl_shaders_embedded.cpp -P ${shader_script}
        DEPENDS ${gl_shader_files} ${shader_script}
        COMMENT "Embedding the GL shaders"
        VERBATIM)
    target_sources(lbmtrace_gpu PRIVATE ${gl_generated}/gl_shaders_embedded.cpp)
    target_compile_definitions(lbmtrace_gpu PUBLIC LBMTRACE_WITH_GL=1)
    target_link_libraries(lbmtrace_gpu PRIVATE OpenGL::EGL PkgConfig::EPOXY)
endif()
