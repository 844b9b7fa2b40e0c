# Turns the GL shader files into one C++ source holding a table of (path relative to BASE, text),
# read through gpu/gl/gl_shaders.h.
# Run as: cmake -DINPUTS=a.glsl,b.comp -DBASE=... -DOUTPUT=... -P embed_shaders.cmake
string(REPLACE "," ";" inputs "${INPUTS}")
set(entries "")
foreach(input ${inputs})
    file(READ "${input}" text)
    # A raw string literal: the delimiter must not occur in the text.
    string(FIND "${text}" ")lbmtrace_gl\"" clash)
    if(NOT clash EQUAL -1)
        message(FATAL_ERROR "${input} contains the raw-string delimiter )lbmtrace_gl\"")
    endif()
    file(RELATIVE_PATH name "${BASE}" "${input}")
    string(APPEND entries "    {\"${name}\", R\"lbmtrace_gl(${text})lbmtrace_gl\"},\n")
endforeach()
file(WRITE "${OUTPUT}.tmp"
     "// Generated from gpu/gl/shaders/ at build time; do not edit.\n"
     "#include \"gpu/gl/gl_shaders.h\"\n"
     "namespace lbmtrace::gpu {\n"
     "namespace {\n"
     "const ShaderFile files[] = {\n${entries}};\n"
     "}  // namespace\n"
     "std::span<const ShaderFile> gl_shader_files() { return files; }\n"
     "}  // namespace lbmtrace::gpu\n")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
