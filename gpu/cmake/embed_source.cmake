# Turns one text file into a C++ source that defines `const char* const <SYMBOL>` holding it.
# Run as: cmake -DINPUT=... -DOUTPUT=... -DSYMBOL=... -P embed_source.cmake
file(READ "${INPUT}" text)
# A raw string literal: the delimiter must not occur in the text.
string(FIND "${text}" ")lbmtrace_cl\"" clash)
if(NOT clash EQUAL -1)
    message(FATAL_ERROR "${INPUT} contains the raw-string delimiter )lbmtrace_cl\"")
endif()
get_filename_component(name "${INPUT}" NAME)
file(WRITE "${OUTPUT}.tmp"
     "// Generated from ${name} at build time; do not edit.\n"
     "namespace lbmtrace::cl_sources {\n"
     "extern const char* const ${SYMBOL};\n"
     "const char* const ${SYMBOL} = R\"lbmtrace_cl(${text})lbmtrace_cl\";\n"
     "}  // namespace lbmtrace::cl_sources\n")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
