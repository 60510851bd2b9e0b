// The byte form in which results travel between the ranks of one MPI job.
//
// Both ends are the same armtune binary on the same architecture, so a value
// is its own bytes: a double travels as its 8 bytes and arrives bit for bit,
// which is what makes a result independent of the rank that computed it. No
// versioning, no endianness, no schema: this format never reaches a file.
// (A general library, Boost.Serialization or cereal, would add a dependency
// and a portable encoding this one job does not need.)
//
// One function serves both directions, as the problem file's Serialize does:
//   template <class Ar> void Wire(Ar& ar, Thing& t) { ar(t.a, t.b, t.c); }
// found by argument-dependent lookup beside the type it sends.
#pragma once

#include <array>
#include <cstring>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace armtune::wire {

class Writer {
 public:
  static constexpr bool kReading = false;
  template <class... T>
  void operator()(const T&... v) {
    (Put(v), ...);
  }
  std::string& bytes() { return buf_; }

  void Raw(const void* p, size_t n) {
    if (n > 0) buf_.append(static_cast<const char*>(p), n);  // an empty vector's data() may be null
  }

 private:
  template <class T>
  void Put(const T& v);
  std::string buf_;
};

class Reader {
 public:
  static constexpr bool kReading = true;
  Reader(const char* p, size_t n) : p_(p), end_(p + n) {}
  template <class... T>
  void operator()(T&... v) {
    (Get(v), ...);
  }
  bool done() const { return p_ == end_; }

  void Raw(void* out, size_t n) {
    if (static_cast<size_t>(end_ - p_) < n) throw std::logic_error("wire: a message ended early");
    if (n == 0) return;  // an empty vector's data() may be null
    std::memcpy(out, p_, n);
    p_ += n;
  }

 private:
  template <class T>
  void Get(T& v);
  const char* p_;
  const char* end_;
};

// Sizes travel as 64-bit counts.
template <class Ar>
void Size(Ar& ar, size_t& n) {
  std::uint64_t m = n;
  ar.Raw(&m, sizeof m);
  n = static_cast<size_t>(m);
}

template <class T>
inline constexpr bool kPlain = std::is_arithmetic_v<T> || std::is_enum_v<T>;

// The types every message is built of. Wire(ar, v) for a user type is found
// by argument-dependent lookup; these cover the standard ones.
template <class Ar, class T>
  requires kPlain<T>
void Wire(Ar& ar, T& v) {
  ar.Raw(&v, sizeof v);
}
template <class Ar>
void Wire(Ar& ar, std::string& s) {
  size_t n = s.size();
  Size(ar, n);
  if constexpr (Ar::kReading) s.resize(n);
  ar.Raw(s.data(), n);
}
template <class Ar, class T>
void Wire(Ar& ar, std::vector<T>& v) {
  size_t n = v.size();
  Size(ar, n);
  if constexpr (Ar::kReading) v.resize(n);
  if constexpr (kPlain<T>) {
    ar.Raw(v.data(), n * sizeof(T));
  } else {
    for (T& e : v) ar(e);
  }
}
template <class Ar, class T, size_t N>
void Wire(Ar& ar, std::array<T, N>& a) {
  for (T& e : a) ar(e);
}
template <class Ar, class T>
void Wire(Ar& ar, std::optional<T>& o) {
  bool has = o.has_value();
  ar(has);
  if constexpr (Ar::kReading) {
    if (has) o.emplace();
    else o.reset();
  }
  if (has) ar(*o);
}
template <class Ar, class A, class B>
void Wire(Ar& ar, std::pair<A, B>& p) {
  ar(p.first, p.second);
}
template <class Ar, class K, class V>
void Wire(Ar& ar, std::map<K, V>& m) {
  size_t n = m.size();
  Size(ar, n);
  if constexpr (Ar::kReading) {
    m.clear();
    for (size_t i = 0; i < n; ++i) {
      std::pair<K, V> kv;
      ar(kv);
      m.emplace(std::move(kv));
    }
  } else {
    for (auto& [k, v] : m) {
      K key = k;
      ar(key, v);
    }
  }
}
// Eigen column vectors of any size bound (JVec).
template <class Ar, class S, int R, int O, int MR>
void Wire(Ar& ar, Eigen::Matrix<S, R, 1, O, MR, 1>& v) {
  size_t n = static_cast<size_t>(v.size());
  Size(ar, n);
  if constexpr (Ar::kReading) v.resize(static_cast<Eigen::Index>(n));
  ar.Raw(v.data(), n * sizeof(S));
}
// JSON (a report's settings block): its text; a double's text round-trips exactly.
template <class Ar>
void Wire(Ar& ar, nlohmann::json& j) {
  std::string s;
  if constexpr (!Ar::kReading) s = j.dump();
  ar(s);
  if constexpr (Ar::kReading) j = nlohmann::json::parse(s);
}

template <class T>
void Writer::Put(const T& v) {
  Wire(*this, const_cast<T&>(v));  // a Writer only reads v
}
template <class T>
void Reader::Get(T& v) {
  Wire(*this, v);
}

template <class T>
std::string ToBytes(const T& v) {
  Writer w;
  w(v);
  return std::move(w.bytes());
}
template <class T>
T FromBytes(const std::string& s) {
  T v{};
  Reader r(s.data(), s.size());
  r(v);
  if (!r.done()) throw std::logic_error("wire: a message has bytes left over");
  return v;
}

}  // namespace armtune::wire
