// `fuzzyrl version`: what this build is: version, source commit, build type, compiler
// and flags (-march=native when FUZZYRL_NATIVE is on: its figures are this CPU's).
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "fuzzyrl_build_info.hpp"
#include "tools/cli/command.hpp"

namespace fuzzyrl::cli {
namespace {

// The vector instructions this binary was compiled for (what the fitness engine's
// speed depends on), read from the compiler's own macros rather than from the options.
constexpr const char* kVectorIsa =
#if defined(__AVX512F__)
    "avx512";
#elif defined(__AVX2__)
    "avx2";
#elif defined(__AVX__)
    "avx";
#else
    "sse2";
#endif

const Registrar kRegistrar{"version", [](CLI::App& app) {
  auto* cmd = app.add_subcommand("version", "Print the fuzzyrl version, source commit and build settings");
  auto json = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json, "Print one JSON object");
  cmd->callback([json] {
    const bool native = FUZZYRL_NATIVE_BUILD;
    nlohmann::json j{{"name", "fuzzyrl"},         {"version", FUZZYRL_VERSION},
                     {"commit", FUZZYRL_COMMIT},  {"build_type", FUZZYRL_BUILD_TYPE},
                     {"compiler", FUZZYRL_CXX_COMPILER}, {"cxx_flags", FUZZYRL_CXX_FLAGS},
                     {"native", native}, {"vector_isa", kVectorIsa}};
    if (*json) {
      std::printf("%s\n", j.dump().c_str());
    } else {
      std::printf("fuzzyrl %s (%s)\ncommit %s\ncompiler %s, flags:%s%s\nvector instructions %s\n", FUZZYRL_VERSION,
                  FUZZYRL_BUILD_TYPE, FUZZYRL_COMMIT, FUZZYRL_CXX_COMPILER, FUZZYRL_CXX_FLAGS,
                  native ? " -march=native" : "", kVectorIsa);
    }
  });
}};

}  // namespace
}  // namespace fuzzyrl::cli
