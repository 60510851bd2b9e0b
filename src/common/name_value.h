// The vocabulary of typed configuration: every config struct that a problem
// file feeds lists its keys once, in a member template
//
//   template <class Archive> void Serialize(Archive* a) {
//     a->Visit(Field("m", &m).Required());
//     a->Visit(Field("g", &g));
//   }
//
// and an archive (io/toml_archive.h) reads, writes or enumerates them. This is
// Drake's Serialize(Archive*) pattern. Defaults live only in the struct's
// member initializers; domain rules only in its Validate(), which returns ""
// or one sentence that begins with the offending key ("m[1] = -1 must be ...")
// so that a reader can point at the key's line in the file.
//
// Archives expose `static constexpr bool kReading`, so a Serialize can keep a
// derived field in step (for example the horizon the simulator copies from
// [task]) only when reading.
#pragma once

#include <span>
#include <string_view>

namespace armtune {

// One key of a config struct: its name in the file and the field it fills.
template <class T>
struct NameValue {
  std::string_view name;
  T* value;
  bool required = false;   // no default: a file must give it
  bool angle = false;      // numbers may be written as angle strings ("pi/2")
  bool* scalar = nullptr;  // a per-joint pair that may be one number for both
                           // joints: set when reading, honoured when writing

  NameValue Required(bool yes = true) const { NameValue c = *this; c.required = yes; return c; }
  NameValue Angle() const { NameValue c = *this; c.angle = true; return c; }
  NameValue ScalarOr(bool* was_scalar) const { NameValue c = *this; c.scalar = was_scalar; return c; }
};

template <class T>
NameValue<T> Field(std::string_view name, T* value) {
  return {name, value};
}

// The names of an enum's values, as files spell them. Each config enum
// provides `std::span<const EnumName<E>> EnumNames(E)` (found by ADL).
// Whether an archive only lists key names (the first pass of a strict
// reader, which must see every key a struct can have, whatever its values).
template <class Archive>
constexpr bool kListsKeys = requires { Archive::kListsKeys; };

template <class E>
struct EnumName {
  E value;
  std::string_view name;
};

// The file name of an enum value, and the value of a file name: the one
// place that reads the EnumNames tables (ToString/Parse of each enum call these).
template <class E>
std::string_view EnumToString(E value) {
  for (const EnumName<E>& e : EnumNames(E{}))
    if (e.value == value) return e.name;
  return "?";
}
template <class E>
bool EnumFromString(std::string_view text, E* out) {
  for (const EnumName<E>& e : EnumNames(E{}))
    if (e.name == text) {
      *out = e.value;
      return true;
    }
  return false;
}

// An upper limit given as an absolute value or as a ratio to a reference
// value; in files a number, or a string "<ratio>x" such as "1.0x".
struct Limit {
  double value = 0;       // the limit, or the ratio when relative
  bool relative = false;
  bool operator==(const Limit&) const = default;
};

}  // namespace armtune
