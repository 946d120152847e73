#pragma once
// Field model of the configuration: the visitor protocol of core/options.h, turned into a flat list
// of typed, documented, range-checked keys ("section.key"). Used by the TOML reader, the TOML
// writer (`config show`, the saved config.toml) and the documentation table.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "core/options.h"
#include "core/polygon.h"

namespace graspcue::app {

// A finger-count setting: 2, 3, or 0 meaning "choose" (the learner picks per trial, the lower
// E^[M0]).
struct FingerSetting {
  int value = 0;
  bool choose() const { return value == 0; }
};

// The generated range check (core/options.h) of a finger setting: 0 ("choose"), 2 or 3.
inline bool check_option_value(const FingerSetting& f, std::string* why) {
  if (f.value == 0 || f.value == 2 || f.value == 3) return true;
  *why = std::to_string(f.value) + " must be 2, 3 or \"choose\"";
  return false;
}

// An enum field (or a list of them) seen through its names: in TOML it is a string (an array of
// strings) restricted to FieldInfo::choices.
struct EnumRef {
  bool list = false;
  std::function<std::vector<std::string>()> get;             // the name(s) of the current value(s)
  std::function<void(const std::vector<std::string>&)> set;  // names already checked
};

// scene.objects: names and mesh paths (TOML strings) mixed with extruded polygons (TOML inline
// tables), each polygon listed in `names` by its name.
struct ObjectList {
  std::vector<std::string>* names = nullptr;
  std::vector<PolygonSpec>* polygons = nullptr;
};

using FieldRef = std::variant<double*, int*, int64_t*, bool*, std::string*,
                              std::vector<std::string>*, FingerSetting*, EnumRef*, ObjectList*>;

struct FieldInfo {
  std::string key;  // dotted: "render.noise", or "seed" at top level
  std::string doc;
  FieldRef ref;
  double lo = 0, hi = 0;                    // numeric range, inclusive
  std::vector<std::string> choices;         // strings / string lists: allowed values (empty: any)
  size_t min_size = 0;                      // string lists: minimum length
  std::shared_ptr<EnumRef> enum_ref;        // owns what ref points to for enum fields
  std::shared_ptr<ObjectList> object_list;  // owns what ref points to for scene.objects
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
  void field(const char* key, std::vector<std::string>& names, std::vector<PolygonSpec>& polygons,
             const char* doc, size_t min_size) {
    auto r = std::make_shared<ObjectList>(ObjectList{&names, &polygons});
    FieldInfo& f = add(key, doc, r.get(), 0, 0);
    f.object_list = std::move(r);
    f.min_size = min_size;
  }
  void field(const char* key, FingerSetting& x, const char* doc) { add(key, doc, &x, 0, 0); }
  template <class E, class = std::enable_if_t<std::is_enum_v<E>>>
  void field(const char* key, E& x, const char* doc, const EnumNames<E>& names) {
    auto r = std::make_shared<EnumRef>();
    r->get = [&x, names] {
      const char* n = enum_name(names, x);
      return std::vector<std::string>{n ? n : "?"};
    };
    r->set = [&x, names](const std::vector<std::string>& v) { enum_parse(names, v.at(0), &x); };
    add_enum(key, doc, std::move(r), enum_choices(names), 0);
  }
  template <class E, class = std::enable_if_t<std::is_enum_v<E>>>
  void field(const char* key, std::vector<E>& x, const char* doc, const EnumNames<E>& names,
             size_t min_size = 0) {
    auto r = std::make_shared<EnumRef>();
    r->list = true;
    r->get = [&x, names] {
      std::vector<std::string> out;
      for (const E e : x) {
        const char* n = enum_name(names, e);
        out.emplace_back(n ? n : "?");
      }
      return out;
    };
    r->set = [&x, names](const std::vector<std::string>& v) {
      std::vector<E> out(v.size());
      for (size_t i = 0; i < v.size(); ++i) enum_parse(names, v[i], &out[i]);
      x = std::move(out);
    };
    add_enum(key, doc, std::move(r), enum_choices(names), min_size);
  }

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
  void add_enum(const char* key, const char* doc, std::shared_ptr<EnumRef> r,
                std::vector<std::string> choices, size_t min_size) {
    FieldInfo& f = add(key, doc, r.get(), 0, 0);
    f.enum_ref = std::move(r);
    f.choices = std::move(choices);
    f.min_size = min_size;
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
