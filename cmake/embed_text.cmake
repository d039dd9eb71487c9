# cmake -DINPUT=file -DOUTPUT=name.cpp -DNAME=name -P embed_text.cmake
# Writes INPUT's text as a raw string literal returned by anamorph::NAME().
file(READ ${INPUT} text)
set(delimiter "embed")
string(FIND "${text}" ")${delimiter}\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${INPUT} contains )${delimiter}\", which would end the raw string early")
endif()
file(WRITE ${OUTPUT}.tmp "// Generated from ${INPUT} by cmake/embed_text.cmake.\n#include <string_view>\n\nnamespace anamorph {\n\nstd::string_view ${NAME}() {\n  static constexpr const char text[] = R\"${delimiter}(")
file(APPEND ${OUTPUT}.tmp "${text}")
file(APPEND ${OUTPUT}.tmp ")${delimiter}\";\n  return {text, sizeof text - 1};\n}\n\n}  // namespace anamorph\n")
file(RENAME ${OUTPUT}.tmp ${OUTPUT})
