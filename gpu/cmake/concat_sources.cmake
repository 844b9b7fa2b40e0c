# Joins kernel source files, in the order given, into one, each preceded by a #line directive
# naming it (relative to BASE), so that the OpenCL compiler's messages name the file and line.
# Run as: cmake -DINPUTS=a.cl,b.cl -DBASE=... -DOUTPUT=... -P concat_sources.cmake
string(REPLACE "," ";" inputs "${INPUTS}")
set(text "")
foreach(input ${inputs})
    file(READ "${input}" part)
    file(RELATIVE_PATH name "${BASE}" "${input}")
    string(APPEND text "#line 1 \"${name}\"\n${part}")
    if(NOT part MATCHES "\n$")
        string(APPEND text "\n")
    endif()
endforeach()
file(WRITE "${OUTPUT}.tmp" "${text}")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
