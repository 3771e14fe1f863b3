# Writes a C++ source that holds the text of each scenario file as a raw string literal.
# Run at build time with -DOUTPUT=... -DFILES="a.yaml;b.yaml".
set(entries "")
foreach(file IN LISTS FILES)
  get_filename_component(name ${file} NAME_WE)
  file(READ ${file} text)
  string(APPEND entries "    {\"${name}\", R\"quadtrack_yaml(${text})quadtrack_yaml\"},\n")
endforeach()
file(WRITE ${OUTPUT}.tmp "// Generated from scenarios/*.yaml by EmbedScenarios.cmake; do not edit.
#include \"scenario/builtin_scenarios.hpp\"

namespace quadtrack::scenario {

std::span<const BuiltinScenario> builtinScenarios() {
  static constexpr BuiltinScenario kScenarios[] = {
${entries}  };
  return kScenarios;
}

}  // namespace quadtrack::scenario
")
file(COPY_FILE ${OUTPUT}.tmp ${OUTPUT} ONLY_IF_DIFFERENT)
