#pragma once
// Field model of the configuration: the visitor protocol of core/options.h, turned into a flat list
// of typed, documented, range-checked keys ("section.key"). Used by the TOML reader, the TOML
// writer
// (`config show`, the saved config.toml) and the documentation table.
#include <cstdint>
#include <functional>
#include <string>
#include <variant>
#include <vector>

namespace graspcue::app {

// A finger-count setting: 2, 3, or 0 meaning "choose" (the learner picks per trial, the lower
// E^[M0]).
struct FingerSetting {
  int value = 0;
  bool choose() const { return value == 0; }
};

using FieldRef = std::variant<double*, int*, int64_t*, bool*, std::string*,
                              std::vector<std::string>*, FingerSetting*>;

struct FieldInfo {
  std::string key;  // dotted: "render.noise", or "seed" at top level
  std::string doc;
  FieldRef ref;
  double lo = 0, hi = 0;             // numeric range, inclusive
  std::vector<std::string> choices;  // strings / string lists: allowed values (empty: any)
  size_t min_size = 0;               // string lists: minimum length
};

// Collects the fields of a visit()-able struct tree. Sections are set with section().
class FieldCollector {
 public:
  void section(const std::string& name) { section_ = name; }
  void field(const char* key, double& x, const char* doc, double lo, double hi) {
    add(key, doc, &x, lo, hi);
  }
  void field(const char* key, int& x, const char* doc, int lo, int hi) {
    add(key, doc, &x, lo, hi);
  }
  void field(const char* key, int64_t& x, const char* doc, int64_t lo, int64_t hi) {
    add(key, doc, &x, static_cast<double>(lo), static_cast<double>(hi));
  }
  void field(const char* key, bool& x, const char* doc) { add(key, doc, &x, 0, 0); }
  void field(const char* key, std::string& x, const char* doc,
             std::vector<std::string> choices = {}) {
    add(key, doc, &x, 0, 0).choices = std::move(choices);
  }
  void field(const char* key, std::vector<std::string>& x, const char* doc,
             std::vector<std::string> choices = {}, size_t min_size = 0) {
    FieldInfo& f = add(key, doc, &x, 0, 0);
    f.choices = std::move(choices);
    f.min_size = min_size;
  }
  void field(const char* key, FingerSetting& x, const char* doc) { add(key, doc, &x, 0, 0); }

  std::vector<FieldInfo>& fields() { return fields_; }

 private:
  FieldInfo& add(const char* key, const char* doc, FieldRef ref, double lo, double hi) {
    FieldInfo f;
    f.key = section_.empty() ? std::string(key) : section_ + "." + key;
    f.doc = doc;
    f.ref = ref;
    f.lo = lo;
    f.hi = hi;
    fields_.push_back(std::move(f));
    return fields_.back();
  }
  std::string section_;
  std::vector<FieldInfo> fields_;
};

// Renders a field's current value as TOML text ("8.0", "\"choose\"", "[\"box\"]").
std::string toml_value_text(const FieldInfo& f);
// Type name for documentation ("float", "integer", "boolean", "string", "array of strings").
std::string field_type_name(const FieldInfo& f);
// Range / choices for documentation ("0 .. 64", "one of: a, b").
std::string field_range_text(const FieldInfo& f);

}  // namespace graspcue::app
