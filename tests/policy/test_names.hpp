#pragma once
// Names of table-driven test cases: the case's `name` with non-alphanumerics as '_'.
#include <cctype>
#include <string>

namespace fuzzyrl::policy::test {
struct CaseName {
  template <class Info>
  std::string operator()(const Info& info) const {
    std::string name = info.param.name;
    for (char& ch : name) {
      if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
    }
    return name;
  }
};
}  // namespace fuzzyrl::policy::test
