// The problem-file reference (docs/problem-files.md) against the keys
// armtune reads: every key every section's Serialize lists is documented in
// that section's table, and every key a table names is one armtune reads.
// The keys are enumerated by an archive of this test, so the reference
// cannot drift from the code in either direction. The same archive reads
// each key's default from the structs' member initializers (the only place
// defaults live) and whether it is required, and the second test checks them
// against the table's "required / default" column wherever it gives a literal.
#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gtest/gtest.h>

#include "common/name_value.h"
#include "problem/problem_file.h"

namespace armtune {
namespace {

template <class T>
struct IsOptionalT : std::false_type {};
template <class T>
struct IsOptionalT<std::optional<T>> : std::true_type {};

// What the code says of one key: required, and its default as the table
// would write it (a number, true/false, or a quoted name), when it is a
// scalar.
struct CodeKey {
  bool required = false;
  std::optional<double> number;
  std::optional<std::string> text;  // "true", "false", "\"name\""
};

// Visits every key of a struct and of the structs inside it, recording each
// leaf key under its section ("" for the top level, "gains.pid", ...).
class KeyTree {
 public:
  static constexpr bool kReading = false;
  static constexpr bool kListsKeys = true;
  KeyTree(std::string section, std::map<std::string, std::map<std::string, CodeKey>>* out)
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
        (*out_)[section_][name].required = nv.required;
      }
    } else {
      CodeKey& k = (*out_)[section_][name];
      k.required = nv.required;
      if constexpr (std::is_same_v<T, bool>) k.text = *nv.value ? "true" : "false";
      else if constexpr (std::is_arithmetic_v<T>) k.number = static_cast<double>(*nv.value);
      else if constexpr (std::is_enum_v<T>) k.text = "\"" + std::string(EnumToString(*nv.value)) + "\"";
      else if constexpr (std::is_same_v<T, std::string>) k.text = "\"" + *nv.value + "\"";
    }
  }

 private:
  std::string section_;
  std::map<std::string, std::map<std::string, CodeKey>>* out_;
};

// `s` cut at every `sep`.
std::vector<std::string> Split(const std::string& s, const std::string& sep) {
  std::vector<std::string> out;
  for (size_t at = 0;;) {
    const size_t end = s.find(sep, at);
    out.push_back(s.substr(at, end == std::string::npos ? std::string::npos : end - at));
    if (end == std::string::npos) return out;
    at = end + sep.size();
  }
}

// Section -> key -> its "required / default" cell ("" in a table without
// one), from the tables of docs/problem-files.md: each table follows a
// "### `[section]`..." heading ("### Top level" for the top level), its
// header row names the columns ("| key | type, unit | required / default |
// meaning |" or "| key | default | meaning |"), and its first column names
// keys in backticks. A row for several keys ("`rtol`, `atol`") gives each
// its own value when the cell lists one per key ("1e-8, 1e-10").
std::map<std::string, std::map<std::string, std::string>> DocumentedKeys(const std::string& path, std::string* error) {
  std::ifstream in(path);
  if (!in) *error = "cannot read " + path;
  std::map<std::string, std::map<std::string, std::string>> cells;
  const std::regex heading(R"(^### `\[([a-z0-9.\-]+)\]`)"), top(R"(^### Top level)"), key("`([a-z0-9_\\-]+)`");
  std::optional<std::string> section;
  size_t default_col = 0;  // of the current table; 0: none
  std::string line;
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, heading)) section = m[1];
    else if (std::regex_search(line, top)) section = "";
    else if (line.rfind("## ", 0) == 0 || line.rfind("### ", 0) == 0) section.reset();
    if (!section || line.rfind("| ", 0) != 0) continue;
    const std::vector<std::string> col = Split(line.substr(2), " | ");
    if (line.rfind("| key ", 0) == 0) {
      default_col = 0;
      for (size_t i = 1; i < col.size(); ++i)
        if (col[i].find("default") != std::string::npos) default_col = i;
      continue;
    }
    const std::string cell = default_col > 0 && col.size() > default_col ? col[default_col] : "";
    std::vector<std::string> names;
    for (auto it = std::sregex_iterator(col[0].begin(), col[0].end(), key); it != std::sregex_iterator(); ++it)
      names.push_back((*it)[1]);
    const std::vector<std::string> parts = Split(cell, ", ");
    for (size_t i = 0; i < names.size(); ++i)
      cells[*section][names[i]] = names.size() > 1 && parts.size() == names.size() ? parts[i] : cell;
  }
  return cells;
}

TEST(ProblemReference, EveryKeyIsDocumentedAndEveryDocumentedKeyExists) {
  std::map<std::string, std::map<std::string, CodeKey>> tree_keys;
  ProblemConfig config;
  KeyTree tree("", &tree_keys);
  config.Serialize(&tree);
  std::map<std::string, std::set<std::string>> code;
  for (const auto& [section, keys] : tree_keys)
    for (const auto& [name, k] : keys) code[section].insert(name);
  ASSERT_GT(code.size(), 10u);  // the walk reached the sections
  ASSERT_TRUE(code.at("robot").count("urdf"));
  ASSERT_TRUE(code.at("tuning.robust").count("validate_draws"));

  std::string error;
  std::map<std::string, std::set<std::string>> docs;
  for (const auto& [section, keys] : DocumentedKeys(std::string(ARMTUNE_SOURCE_DIR) + "/docs/problem-files.md", &error))
    for (const auto& [name, cell] : keys) docs[section].insert(name);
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

// The literal a cell starts with ("9.81", "`\"lagrange\"` (the paper)" ->
// "\"lagrange\"", "true"), or "" when it starts with prose.
std::string Literal(std::string cell) {
  if (const size_t paren = cell.find(" ("); paren != std::string::npos) cell.erase(paren);
  while (!cell.empty() && cell.back() == ' ') cell.pop_back();
  if (cell.size() > 2 && cell.front() == '`' && cell.back() == '`') cell = cell.substr(1, cell.size() - 2);
  if (cell == "true" || cell == "false" || (cell.size() > 1 && cell.front() == '"' && cell.back() == '"')) return cell;
  char* end = nullptr;
  std::strtod(cell.c_str(), &end);
  return !cell.empty() && end && *end == '\0' ? cell : "";
}

TEST(ProblemReference, EveryDocumentedDefaultAndRequiredKeyIsTheCodes) {
  std::map<std::string, std::map<std::string, CodeKey>> code;
  ProblemConfig config;
  KeyTree tree("", &code);
  config.Serialize(&tree);
  std::string error;
  const auto docs = DocumentedKeys(std::string(ARMTUNE_SOURCE_DIR) + "/docs/problem-files.md", &error);
  ASSERT_TRUE(error.empty()) << error;
  int compared = 0, required = 0;
  for (const auto& [section, keys] : code)
    for (const auto& [name, k] : keys) {
      if (!docs.count(section) || !docs.at(section).count(name)) continue;  // the test above reports it
      const std::string& cell = docs.at(section).at(name);
      const std::string where = "[" + section + "] " + name + ": docs/problem-files.md says \"" + cell + "\"";
      if (k.required) {
        EXPECT_EQ(cell.rfind("required", 0), 0u) << where << ", but a file must give the key";
        ++required;
        continue;
      }
      EXPECT_NE(cell, "required") << where << ", but armtune has a default";
      const std::string lit = Literal(cell);
      if (lit.empty()) continue;  // a default stated in words
      if (k.number) {
        EXPECT_EQ(std::strtod(lit.c_str(), nullptr), *k.number) << where << ", the code's default is " << *k.number;
        ++compared;
      } else if (k.text) {
        EXPECT_EQ(lit, *k.text) << where << ", the code's default is " << *k.text;
        ++compared;
      }
    }
  // The check reached most of the reference (a parsing slip would compare nothing).
  EXPECT_GT(compared, 30);
  EXPECT_GT(required, 5);
}

}  // namespace
}  // namespace armtune
