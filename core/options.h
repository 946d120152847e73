#pragma once
// The options protocol. Each module has one plain options struct with defaults in its members and
// one visit() listing its fields once, with a doc string and a valid range:
//
//   struct GraspOptions {
//     double max_step_m = 0.01;
//     template <class V> void visit(V& v) {
//       v.field("max_step_m", max_step_m, "largest finger step per probe", 1e-4, 0.1);
//     }
//   };
//
// The configuration layer (app/config) binds the fields to TOML keys (section.key), validates
// types and ranges at the boundary, prints the resolved configuration and documents it. A visitor
// V provides these overloads (ranges are inclusive):
//   v.field(key, double&, doc, lo, hi)
//   v.field(key, int&, doc, lo, hi)
//   v.field(key, int64_t&, doc, lo, hi)
//   v.field(key, bool&, doc)
//   v.field(key, std::string&, doc, std::vector<std::string> choices /* empty: any */)
//   v.field(key, std::vector<std::string>&, doc, std::vector<std::string> choices, size_t min_size)
//   v.field(key, std::vector<std::string>& names, std::vector<P>& entries, doc, size_t min_size)
//       // names mixed with structured entries (scene.objects: names, paths and polygon tables;
//       // each entry is listed in `names` by its name)
//   v.field(key, E&, doc, const EnumNames<E>& names)               // an enum, named in TOML
//   v.field(key, std::vector<E>&, doc, const EnumNames<E>& names, size_t min_size)
//
// The same visit() drives validation (docs/configuration.md, "Validation"): check_ranges() below
// walks the fields and reports the first one outside its declared range or choices, so a range is
// written once. Each options struct adds the rules that relate several fields in
//   bool IsValid(std::string* error) const;
// (Ceres style: false with a one-line message naming the key), which every library entry point
// that takes the struct calls.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <type_traits>
#include <vector>

namespace graspcue {

// The names of an enum's values at the boundary (TOML text, saved config.toml, result files).
template <class E>
struct EnumName {
  E value;
  const char* name;
};
template <class E>
using EnumNames = std::vector<EnumName<E>>;

// The name of e, or nullptr for a value the table does not list.
template <class E>
const char* enum_name(const EnumNames<E>& names, E e) {
  for (const auto& n : names) {
    if (n.value == e) return n.name;
  }
  return nullptr;
}

// Parses a name; false (and *out unchanged) for a name the table does not list.
template <class E>
bool enum_parse(const EnumNames<E>& names, const std::string& text, E* out) {
  for (const auto& n : names) {
    if (text == n.name) {
      *out = n.value;
      return true;
    }
  }
  return false;
}

template <class E>
std::vector<std::string> enum_choices(const EnumNames<E>& names) {
  std::vector<std::string> out;
  for (const auto& n : names) out.emplace_back(n.name);
  return out;
}

// Shortest text that reads back as x ("0.001", "1e-05"); whole numbers in full ("500", not
// "5e+02").
inline std::string option_value_text(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[64];
  if (x == std::floor(x) && std::fabs(x) < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f", x);
    return buf;
  }
  for (int prec = 1; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  return buf;
}
inline std::string option_value_text(int64_t x) { return std::to_string(x); }
inline std::string option_value_text(int x) { return std::to_string(x); }

inline std::string join_choices(const std::vector<std::string>& choices) {
  std::string out;
  for (const auto& c : choices) out += (out.empty() ? "" : ", ") + c;
  return out;
}

// A visitor that checks every field against its declared range or choices and keeps the first
// violation as one line: "<prefix><key>: <value> is below <lo>" (or "is above <hi>", "is not one
// of: a, b", "needs at least N element(s)"). Sections (ExperimentConfig) extend the prefix.
// Fields of other types are checked by an overload check_option_value(const T&, std::string*
// why) found by argument-dependent lookup.
class RangeCheck {
 public:
  explicit RangeCheck(std::string prefix = "") : base_(std::move(prefix)), prefix_(base_) {}

  void section(const std::string& name) { prefix_ = name.empty() ? base_ : base_ + name + "."; }

  void field(const char* key, double& x, const char* doc, double lo, double hi) {
    (void)doc;
    if (!std::isfinite(x)) return fail(key, option_value_text(x) + " is not a finite number");
    number(key, x, lo, hi);
  }
  void field(const char* key, int& x, const char* doc, int lo, int hi) {
    (void)doc;
    number(key, x, lo, hi);
  }
  void field(const char* key, int64_t& x, const char* doc, int64_t lo, int64_t hi) {
    (void)doc;
    number(key, x, lo, hi);
  }
  void field(const char* key, bool& x, const char* doc) { (void)key, (void)x, (void)doc; }
  void field(const char* key, std::string& x, const char* doc,
             const std::vector<std::string>& choices = {}) {
    (void)doc;
    choice(key, x, choices);
  }
  void field(const char* key, std::vector<std::string>& x, const char* doc,
             const std::vector<std::string>& choices = {}, size_t min_size = 0) {
    (void)doc;
    for (const auto& s : x) choice(key, s, choices);
    size(key, x.size(), min_size);
  }
  template <class P>
  void field(const char* key, std::vector<std::string>& names, std::vector<P>& entries,
             const char* doc, size_t min_size) {
    (void)doc;
    size(key, names.size(), min_size);
    for (const P& e : entries) {
      std::string why;
      if (!check_option_value(e, &why)) fail(key, why);
    }
  }
  template <class E, class = std::enable_if_t<std::is_enum_v<E>>>
  void field(const char* key, E& x, const char* doc, const EnumNames<E>& names) {
    (void)doc;
    enum_value(key, x, names);
  }
  template <class E, class = std::enable_if_t<std::is_enum_v<E>>>
  void field(const char* key, std::vector<E>& x, const char* doc, const EnumNames<E>& names,
             size_t min_size = 0) {
    (void)doc;
    for (const E e : x) enum_value(key, e, names);
    size(key, x.size(), min_size);
  }
  template <class T>
  void field(const char* key, T& x, const char* doc) {
    (void)doc;
    std::string why;
    if (!check_option_value(x, &why)) fail(key, why);
  }

  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

 private:
  template <class T>
  void number(const char* key, T x, T lo, T hi) {
    if (x < lo) fail(key, option_value_text(x) + " is below " + option_value_text(lo));
    if (x > hi) fail(key, option_value_text(x) + " is above " + option_value_text(hi));
  }
  void choice(const char* key, const std::string& x, const std::vector<std::string>& choices) {
    if (choices.empty()) return;
    for (const auto& c : choices) {
      if (x == c) return;
    }
    fail(key, "\"" + x + "\" is not one of: " + join_choices(choices));
  }
  void size(const char* key, size_t n, size_t min_size) {
    if (n < min_size) {
      fail(key,
           "needs at least " + std::to_string(min_size) + " element(s), got " + std::to_string(n));
    }
  }
  template <class E>
  void enum_value(const char* key, E e, const EnumNames<E>& names) {
    if (enum_name(names, e) != nullptr) return;
    fail(key, "value " + std::to_string(static_cast<int64_t>(e)) +
                  " is not one of: " + join_choices(enum_choices(names)));
  }
  void fail(const char* key, const std::string& what) {
    if (error_.empty()) error_ = prefix_ + key + ": " + what;
  }

  std::string base_, prefix_, error_;
};

// The range check generated from visit(): true when every field lies in its declared range or
// choices, else false with *error (if given) naming the first offending key after `prefix`.
template <class T>
bool check_ranges(const T& options, const std::string& prefix, std::string* error) {
  RangeCheck check(prefix);
  // visit() takes its fields by reference for the config layer; RangeCheck only reads them.
  const_cast<T&>(options).visit(check);
  if (check.ok()) return true;
  if (error) *error = check.error();
  return false;
}

// A cross-field rule "lo_key <= hi_key": false with *error "<prefix><lo_key>: <lo> is above
// <prefix><hi_key> = <hi>".
template <class T>
bool check_not_above(const std::string& prefix, const char* lo_key, T lo, const char* hi_key, T hi,
                     std::string* error) {
  if (!(lo > hi)) return true;
  if (error) {
    *error = prefix + lo_key + ": " + option_value_text(lo) + " is above " + prefix + hi_key +
             " = " + option_value_text(hi);
  }
  return false;
}

}  // namespace graspcue
