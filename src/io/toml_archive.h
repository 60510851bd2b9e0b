// Strict TOML reading and full-precision TOML writing for any config struct
// with a Serialize(Archive*) member (common/name_value.h). io/ knows no
// armtune type: it depends on common/ only.
//
// Reading (ReadToml):
//   1. every key of a table that the struct does not list is an error, with a
//      did-you-mean hint, reported before anything else (so a misspelled
//      required key is not reported as missing);
//   2. each listed key is read by its C++ type: double (finite), integers
//      (whole, within the type's range), bool, string, enums (EnumNames),
//      Vec2 (2 numbers), JVec (1..kMaxJoints numbers, one per joint); angle
//      strings and a scalar for every joint on request,
//      std::vector, std::map (a TOML table), Limit (number or "<r>x"),
//      std::pair<double, double> ([lo, hi]), std::optional (absent = unset),
//      and nested structs (sub-tables, read recursively by these rules);
//   3. the struct's Validate(), if it has one, runs on the result.
// Every failure is an InputError "<file>:<line>: [section] key: <what>",
// where line is that of the offending key (of its table if it is missing).
//
// Writing (WriteToml): every key, with its value as held (an optional only
// when set), doubles in shortest round-trip form, so that reading the text
// back gives an equal struct. Key-values of a table come before its
// sub-tables, as TOML requires.
#pragma once

#include <concepts>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "common/name_value.h"
#include "common/vec.h"

namespace armtune {

namespace toml_archive {

template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};
template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};
template <class T>
struct IsMap : std::false_type {};
template <class K, class V>
struct IsMap<std::map<K, V>> : std::true_type {};

// Lists the key names of a struct (the first pass of reading).
class KeyCollector {
 public:
  static constexpr bool kReading = false;
  static constexpr bool kListsKeys = true;
  template <class T>
  void Visit(const NameValue<T>& nv) { names.insert(std::string(nv.name)); }
  std::set<std::string> names;
};

template <class T>
concept Serializable = requires(T& t, KeyCollector* a) { t.Serialize(a); };
template <class T>
concept Validatable = requires(const T& t) { { t.Validate() } -> std::convertible_to<std::string>; };

// Where a value sits: for messages.
struct Where {
  std::string_view file;
  std::string section;  // "[robot] ", "" at the top level
};

[[noreturn]] void Fail(const Where& w, const toml::node* at, const toml::table& table, std::string_view key,
                       std::string_view message);
// A Validate() sentence: points at the key it begins with.
[[noreturn]] void FailValidation(const Where& w, const toml::table& table, const std::string& sentence);
void RejectUnknownKeys(const Where& w, const toml::table& table, const std::set<std::string>& known);
// The value as written, shortened for messages.
std::string Show(const toml::node& n);
std::optional<double> Number(const toml::node& n);
// A number, or an angle expression when `angle`.
std::optional<double> NumberOrAngle(const toml::node& n, bool angle, std::string* why);
// Shortest text that reads back to exactly v.
std::string FormatDouble(double v);
std::string Quote(std::string_view s);
std::string Key(std::string_view k);  // bare if possible, else quoted

// ---- scalar conversion (node -> value); return "" or what was expected ----
std::string ReadScalar(const toml::node& n, double* out, bool angle);
std::string ReadScalar(const toml::node& n, bool* out, bool angle);
std::string ReadScalar(const toml::node& n, std::string* out, bool angle);
std::string ReadScalar(const toml::node& n, Limit* out, bool angle);
std::string ReadScalar(const toml::node& n, std::pair<double, double>* out, bool angle);
std::string ReadWhole(const toml::node& n, double lo, double hi, double* out);

template <std::integral I>
  requires(!std::same_as<I, bool>)
std::string ReadScalar(const toml::node& n, I* out, bool) {
  // Integers beyond 2^53 cannot all be told apart from doubles: cap there.
  const double lo = std::max<double>(static_cast<double>(std::numeric_limits<I>::min()), -9007199254740992.0);
  const double hi = std::min<double>(static_cast<double>(std::numeric_limits<I>::max()), 9007199254740992.0);
  double v;
  if (std::string e = ReadWhole(n, lo, hi, &v); !e.empty()) return e;
  *out = static_cast<I>(v);
  return {};
}

template <class E>
  requires std::is_enum_v<E>
std::string ReadScalar(const toml::node& n, E* out, bool) {
  if (n.is_string() && EnumFromString(n.as_string()->get(), out)) return {};
  std::string all;
  for (const EnumName<E>& e : EnumNames(E{})) all += (all.empty() ? "" : ", ") + std::string(e.name);
  return fmt::format("expected one of {}", all);
}

// ---- writing a value ----
inline std::string WriteScalar(double v) { return FormatDouble(v); }
inline std::string WriteScalar(bool v) { return v ? "true" : "false"; }
inline std::string WriteScalar(const std::string& v) { return Quote(v); }
inline std::string WriteScalar(const Limit& v) {
  return v.relative ? Quote(fmt::format("{}x", FormatDouble(v.value))) : FormatDouble(v.value);
}
inline std::string WriteScalar(const std::pair<double, double>& v) {
  return fmt::format("[{}, {}]", FormatDouble(v.first), FormatDouble(v.second));
}
template <std::integral I>
  requires(!std::same_as<I, bool>)
std::string WriteScalar(I v) { return std::to_string(v); }
template <class E>
  requires std::is_enum_v<E>
std::string WriteScalar(E v) { return Quote(EnumToString(v)); }

}  // namespace toml_archive

// Reads one table into *out by the rules above.
template <class T>
void ReadTomlTable(const toml::table& table, const toml_archive::Where& where, T* out);

class TomlReader {
 public:
  static constexpr bool kReading = true;
  TomlReader(const toml::table& table, toml_archive::Where where) : t_(table), w_(std::move(where)) {}

  template <class T>
  void Visit(const NameValue<T>& nv) {
    const toml::node* n = t_.get(nv.name);
    if constexpr (toml_archive::IsOptional<T>::value) {
      if (!n) {
        nv.value->reset();
        return;
      }
      nv.value->emplace();
      ReadNode(*n, nv, &**nv.value);
    } else {
      if (!n) {
        if (nv.required) toml_archive::Fail(w_, nullptr, t_, nv.name, "is required but missing");
        return;
      }
      ReadNode(*n, nv, nv.value);
    }
  }

 private:
  template <class U, class T>
  void ReadNode(const toml::node& n, const NameValue<T>& nv, U* out) {
    using toml_archive::Fail;
    if constexpr (toml_archive::Serializable<U>) {
      if (!n.is_table()) Fail(w_, &n, t_, nv.name, "expected a table");
      const std::string sub = w_.section.empty() ? std::string(nv.name)
                                                 : fmt::format("{}.{}", w_.section.substr(1, w_.section.size() - 3), nv.name);
      ReadTomlTable(*n.as_table(), toml_archive::Where{w_.file, fmt::format("[{}] ", sub)}, out);
    } else if constexpr (std::is_same_v<U, Vec2> || std::is_same_v<U, JVec>) {
      // Vec2: exactly 2 numbers; JVec: one per joint, 1..kMaxJoints (the
      // problem checks the count against the arm's N once it knows N).
      constexpr bool kFixed = std::is_same_v<U, Vec2>;
      const std::string count = kFixed ? std::string("2") : fmt::format("1 to {}", kMaxJoints);
      const std::string expect = fmt::format("expected {}an array of {} finite numbers{}", nv.scalar ? "a number or " : "",
                                             kFixed ? "2" : count + " (one per joint)",
                                             nv.angle ? " (a number or an angle string such as \"pi/2\")" : "");
      std::string why;
      if (nv.scalar && !n.is_array()) {
        const auto v = toml_archive::NumberOrAngle(n, nv.angle, &why);
        if (!v || !std::isfinite(*v)) Fail(w_, &n, t_, nv.name, fmt::format("{}, got {}", expect, toml_archive::Show(n)));
        if constexpr (kFixed)
          *out = Vec2(*v, *v);
        else
          *out = JVec::Constant(1, *v);
        *nv.scalar = true;
        return;
      }
      const toml::array* a = n.as_array();
      const bool size_ok = a && (kFixed ? a->size() == 2 : a->size() >= 1 && a->size() <= static_cast<size_t>(kMaxJoints));
      if (!size_ok) Fail(w_, &n, t_, nv.name, fmt::format("{}, got {}", expect, toml_archive::Show(n)));
      if constexpr (!kFixed) out->resize(static_cast<Eigen::Index>(a->size()));
      for (size_t i = 0; i < a->size(); ++i) {
        const auto v = toml_archive::NumberOrAngle(*a->get(i), nv.angle, &why);
        if (!v || !std::isfinite(*v))
          Fail(w_, &n, t_, nv.name,
               fmt::format("{}; element {} is {}{}", expect, i + 1, toml_archive::Show(*a->get(i)),
                           why.empty() ? std::string() : fmt::format(" ({})", why)));
        (*out)[static_cast<int>(i)] = *v;
      }
      if (nv.scalar) *nv.scalar = false;
    } else if constexpr (toml_archive::IsVector<U>::value) {
      const toml::array* a = n.as_array();
      if (!a) Fail(w_, &n, t_, nv.name, fmt::format("expected an array, got {}", toml_archive::Show(n)));
      out->clear();
      for (size_t i = 0; i < a->size(); ++i) {
        typename U::value_type v{};
        if (std::string e = toml_archive::ReadScalar(*a->get(i), &v, nv.angle); !e.empty())
          Fail(w_, a->get(i), t_, nv.name, fmt::format("element {}: {}, got {}", i + 1, e, toml_archive::Show(*a->get(i))));
        out->push_back(std::move(v));
      }
    } else if constexpr (toml_archive::IsMap<U>::value) {
      const toml::table* tt = n.as_table();
      if (!tt) Fail(w_, &n, t_, nv.name, fmt::format("expected a table {{ key = value, ... }}, got {}", toml_archive::Show(n)));
      out->clear();
      for (auto&& [k, v] : *tt) {
        typename U::key_type key{};
        const std::string path = fmt::format("{}.{}", nv.name, k.str());
        if constexpr (std::is_same_v<typename U::key_type, std::string>) {
          key = std::string(k.str());
        } else {
          const toml::value<std::string> kn(std::string(k.str()));
          if (std::string e = toml_archive::ReadScalar(kn, &key, false); !e.empty())
            Fail(w_, &v, t_, path, fmt::format("unknown key ({})", e));
        }
        typename U::mapped_type val{};
        if (std::string e = toml_archive::ReadScalar(v, &val, false); !e.empty())
          Fail(w_, &v, t_, path, fmt::format("{}, got {}", e, toml_archive::Show(v)));
        (*out)[key] = std::move(val);
      }
    } else {
      if (std::string e = toml_archive::ReadScalar(n, out, nv.angle); !e.empty())
        Fail(w_, &n, t_, nv.name, fmt::format("{}, got {}", e, toml_archive::Show(n)));
    }
  }

  const toml::table& t_;
  toml_archive::Where w_;
};

template <class T>
void ReadTomlTable(const toml::table& table, const toml_archive::Where& where, T* out) {
  toml_archive::KeyCollector keys;
  out->Serialize(&keys);
  toml_archive::RejectUnknownKeys(where, table, keys.names);
  TomlReader reader(table, where);
  out->Serialize(&reader);
  if constexpr (toml_archive::Validatable<T>) {
    if (const std::string err = out->Validate(); !err.empty()) toml_archive::FailValidation(where, table, err);
  }
}

// Parses TOML text (syntax errors become InputError "<file>:<line>: TOML
// syntax error: ...") and reads the root table into *out.
toml::table ParseTomlText(std::string_view text, std::string_view file);
template <class T>
void ReadToml(std::string_view text, std::string_view file, T* out) {
  const toml::table root = ParseTomlText(text, file);
  ReadTomlTable(root, toml_archive::Where{file, ""}, out);
}

class TomlWriter {
 public:
  static constexpr bool kReading = false;
  explicit TomlWriter(std::string path) : path_(std::move(path)) {}

  template <class T>
  void Visit(const NameValue<T>& nv) {
    if constexpr (toml_archive::IsOptional<T>::value) {
      if (*nv.value) Write(nv, **nv.value, true);
    } else {
      Write(nv, *nv.value, false);
    }
  }

  // This table's text: "[path]" (when it has keys, or is an optional that is
  // set), its key-values, then its sub-tables.
  std::string Text(bool force_header) const {
    std::string out;
    if (!path_.empty() && (force_header || !lines_.empty())) out += fmt::format("\n[{}]\n", path_);
    out += lines_;
    for (const std::string& c : children_) out += c;
    return out;
  }

 private:
  template <class U, class T>
  void Write(const NameValue<T>& nv, const U& v, bool optional_set) {
    using namespace toml_archive;
    const std::string key = Key(nv.name);
    if constexpr (Serializable<U>) {
      TomlWriter sub(path_.empty() ? key : fmt::format("{}.{}", path_, key));
      const_cast<U&>(v).Serialize(&sub);  // Serialize is shared with reading; writing does not modify
      children_.push_back(sub.Text(optional_set));
    } else if constexpr (std::is_same_v<U, Vec2> || std::is_same_v<U, JVec>) {
      if (nv.scalar && *nv.scalar) {
        lines_ += fmt::format("{} = {}\n", key, FormatDouble(v[0]));
      } else {
        std::string s;
        for (int i = 0; i < static_cast<int>(v.size()); ++i) s += (i ? ", " : "") + FormatDouble(v[i]);
        lines_ += fmt::format("{} = [{}]\n", key, s);
      }
    } else if constexpr (IsVector<U>::value) {
      std::string s;
      for (const auto& e : v) {
        if (!s.empty()) s += ", ";
        s += WriteScalar(e);
      }
      lines_ += fmt::format("{} = [{}]\n", key, s);
    } else if constexpr (IsMap<U>::value) {
      std::string s;
      for (const auto& [k, e] : v) {
        std::string ks;
        if constexpr (std::is_same_v<typename U::key_type, std::string>)
          ks = Key(k);
        else
          ks = Key(EnumToString(k));
        s += fmt::format("{}{} = {}", s.empty() ? " " : ", ", ks, WriteScalar(e));
      }
      lines_ += fmt::format("{} = {{{}{}\n", key, s, s.empty() ? "}" : " }");
    } else {
      lines_ += fmt::format("{} = {}\n", key, WriteScalar(v));
    }
  }

  std::string path_;
  std::string lines_;
  std::vector<std::string> children_;
};

template <class T>
std::string WriteToml(const T& value) {
  TomlWriter w("");
  const_cast<T&>(value).Serialize(&w);
  return w.Text(false);
}

}  // namespace armtune
