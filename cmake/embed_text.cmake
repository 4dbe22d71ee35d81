# cmake -DINPUT=FILE -DOUTPUT=FILE.cpp -DFUNCTION=NAME -P embed_text.cmake: writes a C++ source
# defining `const char* unstuck::render::NAME()`, which returns FILE's text (the live page's
# WebAssembly module, embedded into the CLI: CMakeLists.txt, UNSTUCK_WASM).
file(READ ${INPUT} text)
set(delimiter "UNSTUCK_EMBED")
string(FIND "${text}" ")${delimiter}\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${INPUT} contains the raw string's delimiter")
endif()
file(WRITE ${OUTPUT}.tmp "// Generated from ${INPUT} by cmake/embed_text.cmake; do not edit.\n"
     "namespace unstuck::render {\nconst char* ${FUNCTION}() {\n  return R\"${delimiter}(${text})${delimiter}\";\n}\n}  // namespace unstuck::render\n")
file(RENAME ${OUTPUT}.tmp ${OUTPUT})
