// The problem-file reference (docs/problem-files.md) against the keys
// armtune reads: every key every section's Serialize lists is documented in
// that section's table, and every key a table names is one armtune reads.
// The keys are enumerated by an archive of this test, so the reference
// cannot drift from the code in either direction.
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gtest/gtest.h>

#include "problem/problem_file.h"

namespace armtune {
namespace {

template <class T>
struct IsOptionalT : std::false_type {};
template <class T>
struct IsOptionalT<std::optional<T>> : std::true_type {};

// Visits every key of a struct and of the structs inside it, recording
// each leaf key under its section ("" for the top level, "gains.pid", ...).
class KeyTree {
 public:
  static constexpr bool kReading = false;
  static constexpr bool kListsKeys = true;  // every key a struct can have, whatever its values
  KeyTree(std::string section, std::map<std::string, std::set<std::string>>* out)
      : section_(std::move(section)), out_(out) {}

  template <class T>
  void Visit(const NameValue<T>& nv) {
    const std::string name(nv.name);
    const std::string sub = section_.empty() ? name : section_ + "." + name;
    if constexpr (requires(T& t, KeyTree* a) { t.Serialize(a); }) {
      KeyTree tree(sub, out_);
      nv.value->Serialize(&tree);
    } else if constexpr (IsOptionalT<T>::value) {
      using V = typename T::value_type;
      if constexpr (requires(V& v, KeyTree* a) { v.Serialize(a); }) {
        V v{};
        KeyTree tree(sub, out_);
        v.Serialize(&tree);
      } else {
        (*out_)[section_].insert(name);
      }
    } else {
      (*out_)[section_].insert(name);
    }
  }

 private:
  std::string section_;
  std::map<std::string, std::set<std::string>>* out_;
};

// Section -> keys, from the tables of docs/problem-files.md: each table
// follows a "### `[section]`..." heading ("### Top level" for the top
// level), and its first column names keys in backticks.
std::map<std::string, std::set<std::string>> DocumentedKeys(const std::string& path, std::string* error) {
  std::ifstream in(path);
  if (!in) *error = "cannot read " + path;
  std::map<std::string, std::set<std::string>> keys;
  const std::regex heading(R"(^### `\[([a-z0-9.\-]+)\]`)"), top(R"(^### Top level)"), key("`([a-z0-9_\\-]+)`");
  std::optional<std::string> section;
  std::string line;
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, heading)) section = m[1];
    else if (std::regex_search(line, top)) section = "";
    else if (line.rfind("## ", 0) == 0 || line.rfind("### ", 0) == 0) section.reset();
    if (!section || line.rfind("| ", 0) != 0 || line.rfind("| key ", 0) == 0) continue;
    const std::string first = line.substr(2, line.find(" | ") - 2);
    for (auto it = std::sregex_iterator(first.begin(), first.end(), key); it != std::sregex_iterator(); ++it)
      keys[*section].insert((*it)[1]);
  }
  return keys;
}

TEST(ProblemReference, EveryKeyIsDocumentedAndEveryDocumentedKeyExists) {
  std::map<std::string, std::set<std::string>> code;
  ProblemConfig config;
  KeyTree tree("", &code);
  config.Serialize(&tree);
  ASSERT_GT(code.size(), 10u);  // the walk reached the sections
  ASSERT_TRUE(code.at("robot").count("urdf"));
  ASSERT_TRUE(code.at("tuning.robust").count("validate_draws"));

  std::string error;
  const auto docs = DocumentedKeys(std::string(ARMTUNE_SOURCE_DIR) + "/docs/problem-files.md", &error);
  ASSERT_TRUE(error.empty()) << error;
  for (const auto& [section, keys] : code)
    for (const std::string& k : keys)
      EXPECT_TRUE(docs.count(section) && docs.at(section).count(k))
          << "[" << section << "] " << k << " is read by armtune but missing from docs/problem-files.md";
  for (const auto& [section, keys] : docs)
    for (const std::string& k : keys)
      EXPECT_TRUE(code.count(section) && code.at(section).count(k))
          << "docs/problem-files.md documents [" << section << "] " << k << ", which armtune does not read";
}

}  // namespace
}  // namespace armtune
