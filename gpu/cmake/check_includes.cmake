# Fails when a file of the GPU port includes anything from reference/: the port is a second
# implementation that the crossval tests compare with the reference, so it may share only
# common/ with it. Run by the build before lbmtrace_gpu compiles, and by the test
# gpu_includes_nothing_from_reference.
#   cmake -DROOT=<folder to scan> [-DSTAMP=<file to touch when clean>] -P check_includes.cmake
if(NOT ROOT)
    message(FATAL_ERROR "check_includes.cmake: ROOT is not set")
endif()
file(GLOB_RECURSE files ${ROOT}/*.h ${ROOT}/*.hpp ${ROOT}/*.cpp ${ROOT}/*.cl ${ROOT}/*.glsl
     ${ROOT}/*.comp ${ROOT}/*.vert ${ROOT}/*.frag)
set(found "")
foreach(file ${files})
    file(STRINGS ${file} lines REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]([^>\"]*/)?reference/")
    foreach(line ${lines})
        string(STRIP "${line}" line)
        file(RELATIVE_PATH name ${ROOT} ${file})
        string(APPEND found "\n  ${name}: ${line}")
    endforeach()
endforeach()
if(found)
    message(FATAL_ERROR "the GPU port (${ROOT}) includes the reference; it may share only "
                        "common/ with it:${found}")
endif()
list(LENGTH files count)
message(STATUS "${count} files under ${ROOT} include nothing from reference/")
if(STAMP)
    file(TOUCH ${STAMP})
endif()
