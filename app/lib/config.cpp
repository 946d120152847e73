#include "app/lib/config.h"

// Reading the experiment configuration: the TOML file, then each --set, applied to the fields of
// the visit() metadata with "did you mean" for unknown keys. The checks are in
// config_validate.cpp, the TOML writing in config_write.cpp.

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "app/lib/config_parts.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/object.h"
#include "core/polygon.h"

namespace graspcue::app {
using namespace config_parts;

namespace config_parts {

std::vector<FieldInfo> collect(ExperimentConfig& config) {
  FieldCollector c;
  config.visit(c);
  return std::move(c.fields());
}

}  // namespace config_parts

namespace {

std::string node_type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    default:
      return "something else";
  }
}

std::string suggestion(const std::string& key, const std::vector<FieldInfo>& fields) {
  std::string best;
  size_t best_d = SIZE_MAX;
  for (const auto& f : fields) {
    size_t d = edit_distance(key, f.key);
    // Also compare the last component, so "objcts" suggests "scene.objects".
    const auto dot = f.key.rfind('.');
    const auto kdot = key.rfind('.');
    if (dot != std::string::npos) {
      const std::string leaf = f.key.substr(dot + 1);
      const std::string kleaf = kdot == std::string::npos ? key : key.substr(kdot + 1);
      d = std::min(d, edit_distance(kleaf, leaf) + (kdot == std::string::npos ? 0 : 1));
    }
    if (d < best_d) {
      best_d = d;
      best = f.key;
    }
  }
  const size_t limit = std::max<size_t>(2, key.size() / 3);
  if (best_d <= limit) return " (did you mean '" + best + "'?)";
  return "";
}

// The strings of a TOML array (at least f.min_size of them); with `check_each`, each is checked
// against the field's choices as it is read.
std::vector<std::string> string_list(const FieldInfo& f, const toml::node& n,
                                     const std::string& origin, bool check_each) {
  auto a = n.as_array();
  if (!a) bad(origin, f.key, "must be an array of strings, got " + node_type_name(n));
  std::vector<std::string> out;
  for (const auto& e : *a) {
    auto s = e.as_string();
    if (!s) bad(origin, f.key, "must contain only strings, found " + node_type_name(e));
    if (check_each) check_choice(origin, f, s->get());
    out.push_back(s->get());
  }
  if (out.size() < f.min_size) {
    bad(origin, f.key, "needs at least " + std::to_string(f.min_size) + " element(s)");
  }
  return out;
}

double number_value(const FieldInfo& f, const toml::node& n, const std::string& origin) {
  double v;
  if (auto fp = n.as_floating_point()) {
    v = fp->get();
  } else if (auto i = n.as_integer()) {
    v = static_cast<double>(i->get());
  } else {
    bad(origin, f.key, "must be a number, got " + node_type_name(n));
  }
  if (!std::isfinite(v)) bad(origin, f.key, "must be finite, got " + format_double(v));
  check_range(origin, f, v, format_double(v));
  return v;
}

// 2, 3 (as integers or strings) or "choose" (value 0).
int finger_value(const FieldInfo& f, const toml::node& n, const std::string& origin) {
  if (auto i = n.as_integer()) {
    if (i->get() != 2 && i->get() != 3) {
      bad(origin, f.key, "= " + std::to_string(i->get()) + " must be 2, 3 or \"choose\"");
    }
    return static_cast<int>(i->get());
  }
  if (auto s = n.as_string()) {
    if (s->get() == "choose") return 0;
    if (s->get() == "2" || s->get() == "3") return s->get()[0] - '0';
    bad(origin, f.key, "= \"" + s->get() + "\" must be 2, 3 or \"choose\"");
  }
  bad(origin, f.key, "must be 2, 3 or \"choose\", got " + node_type_name(n));
}

// The names of an enum field: one string, or an array of them for a list.
std::vector<std::string> enum_names(const FieldInfo& f, const EnumRef& r, const toml::node& n,
                                    const std::string& origin) {
  if (r.list) return string_list(f, n, origin, false);
  auto s = n.as_string();
  if (!s) bad(origin, f.key, "must be a string, got " + node_type_name(n));
  return {s->get()};
}

// A number of a polygon table (an integer or a float; finiteness and ranges are checked with the
// polygon).
double polygon_number(const toml::node& n, const std::string& key, const std::string& origin,
                      const char* what) {
  if (auto fp = n.as_floating_point()) return fp->get();
  if (auto i = n.as_integer()) return static_cast<double>(i->get());
  bad(origin, key, std::string("must be ") + what + ", got " + node_type_name(n));
}

// One extruded polygon of scene.objects, the table at `item` ("scene.objects[i]"): polygon (an
// array of [x, y] pairs, metres) required; height (m), density (kg/m^3) and name optional.
PolygonSpec read_polygon(const toml::table& t, const std::string& item, size_t index,
                         const std::string& origin) {
  PolygonSpec spec;
  spec.name = "polygon" + std::to_string(index);
  bool has_polygon = false;
  for (const auto& [k, node] : t) {
    const std::string key(k.str());
    const std::string full = item + "." + key;
    if (key == "polygon") {
      has_polygon = true;
      auto a = node.as_array();
      if (!a) bad(origin, full, "must be an array of [x, y] pairs, got " + node_type_name(node));
      for (size_t i = 0; i < a->size(); ++i) {
        auto xy = a->get(i)->as_array();
        const std::string vertex = full + "[" + std::to_string(i) + "]";
        if (!xy || xy->size() != 2) bad(origin, vertex, "must be a pair [x, y] of numbers");
        spec.vertices.emplace_back(polygon_number(*xy->get(0), vertex, origin, "[x, y] numbers"),
                                   polygon_number(*xy->get(1), vertex, origin, "[x, y] numbers"));
      }
    } else if (key == "height") {
      spec.height_m = polygon_number(node, full, origin, "a number (m)");
    } else if (key == "density") {
      spec.density_kg_m3 = polygon_number(node, full, origin, "a number (kg/m^3)");
    } else if (key == "name") {
      auto n = node.as_string();
      if (!n) bad(origin, full, "must be a string, got " + node_type_name(node));
      spec.name = n->get();
      if (is_builtin_object(spec.name)) {
        bad(origin, full, "= \"" + spec.name + "\" is a built-in object's name");
      }
    } else {
      throw BadInput(origin + ": unknown key '" + full +
                     "' (a polygon entry takes polygon, height, density and name)");
    }
  }
  if (!has_polygon) {
    bad(origin, item,
        "is a table without 'polygon': an extruded polygon is { polygon = [[x, y], ...], "
        "height = 0.04, density = 600 }");
  }
  // "FIELD: what is wrong" -> ORIGIN: key 'ITEM.FIELD' what is wrong.
  const std::string problem = polygon_spec_problem(spec);
  if (!problem.empty()) {
    const auto colon = problem.find(": ");
    bad(origin, item + "." + problem.substr(0, colon), problem.substr(colon + 2));
  }
  return spec;
}

// scene.objects: strings (built-in names, mesh paths) and polygon tables, in order.
void read_object_list(const FieldInfo& f, const ObjectList& list, const toml::node& n,
                      const std::string& origin) {
  auto a = n.as_array();
  if (!a) {
    bad(origin, f.key,
        "must be an array of strings (names, mesh paths) and polygon tables, got " +
            node_type_name(n));
  }
  std::vector<std::string> names;
  std::vector<PolygonSpec> polygons;
  for (size_t i = 0; i < a->size(); ++i) {
    const toml::node& e = *a->get(i);
    if (auto s = e.as_string()) {
      names.push_back(s->get());
    } else if (auto t = e.as_table()) {
      polygons.push_back(read_polygon(*t, f.key + "[" + std::to_string(i) + "]", i, origin));
      names.push_back(polygons.back().name);
    } else {
      bad(origin, f.key,
          "must contain only strings (names, mesh paths) and polygon tables, found " +
              node_type_name(e));
    }
  }
  if (names.size() < f.min_size) {
    bad(origin, f.key, "needs at least " + std::to_string(f.min_size) + " element(s)");
  }
  for (const PolygonSpec& p : polygons) {
    if (std::count(names.begin(), names.end(), p.name) > 1) {
      bad(origin, f.key, "names \"" + p.name + "\" twice (a polygon's name must be unique)");
    }
  }
  *list.names = std::move(names);
  *list.polygons = std::move(polygons);
}

// Applies one TOML value to one field; throws BadInput naming the origin and key.
void apply(const FieldInfo& f, const toml::node& n, const std::string& origin) {
  std::visit(
      [&](auto* p) {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, double>) {
          *p = number_value(f, n, origin);
        } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, int64_t>) {
          auto i = n.as_integer();
          if (!i) bad(origin, f.key, "must be an integer, got " + node_type_name(n));
          const int64_t v = i->get();
          check_range(origin, f, static_cast<double>(v), std::to_string(v));
          *p = static_cast<T>(v);
        } else if constexpr (std::is_same_v<T, bool>) {
          auto b = n.as_boolean();
          if (!b) bad(origin, f.key, "must be true or false, got " + node_type_name(n));
          *p = b->get();
        } else if constexpr (std::is_same_v<T, std::string>) {
          auto s = n.as_string();
          if (!s) bad(origin, f.key, "must be a string, got " + node_type_name(n));
          check_choice(origin, f, s->get());
          *p = s->get();
        } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
          *p = string_list(f, n, origin, true);
        } else if constexpr (std::is_same_v<T, FingerSetting>) {
          p->value = finger_value(f, n, origin);
        } else if constexpr (std::is_same_v<T, EnumRef>) {
          const std::vector<std::string> names = enum_names(f, *p, n, origin);
          for (const auto& name : names) check_choice(origin, f, name);
          p->set(names);
        } else if constexpr (std::is_same_v<T, ObjectList>) {
          read_object_list(f, *p, n, origin);
        }
      },
      f.ref);
}

const FieldInfo* find_field(const std::vector<FieldInfo>& fields, const std::string& key) {
  for (const auto& f : fields) {
    if (f.key == key) return &f;
  }
  return nullptr;
}

bool is_section(const std::vector<FieldInfo>& fields, const std::string& prefix) {
  for (const auto& f : fields) {
    if (f.key.size() > prefix.size() && f.key.compare(0, prefix.size(), prefix) == 0 &&
        f.key[prefix.size()] == '.') {
      return true;
    }
  }
  return false;
}

void apply_table(const toml::table& table, const std::string& prefix,
                 const std::vector<FieldInfo>& fields, const std::string& origin) {
  for (const auto& [k, node] : table) {
    const std::string key =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    const FieldInfo* f = find_field(fields, key);
    if (f) {
      apply(*f, node, origin);
    } else if (node.is_table() && is_section(fields, key)) {
      apply_table(*node.as_table(), key, fields, origin);
    } else if (is_section(fields, key)) {
      throw BadInput(origin + ": key '" + key + "' is a section and must be a table, got " +
                     node_type_name(node));
    } else {
      throw BadInput(origin + ": unknown key '" + key + "'" + suggestion(key, fields));
    }
  }
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

std::string parse_error_text(const toml::parse_error& e, const std::string& origin) {
  std::ostringstream ss;
  ss << origin << ":" << e.source().begin.line << ":" << e.source().begin.column
     << ": malformed TOML: " << e.description();
  return ss.str();
}

// Applies one --set KEY=VALUE (VALUE a TOML value).
void apply_set(const std::string& set, const std::vector<FieldInfo>& fields) {
  const auto eq = set.find('=');
  if (eq == std::string::npos) {
    throw BadInput("--set '" + set + "': expected KEY=VALUE (VALUE a TOML value)");
  }
  const std::string key = trim(set.substr(0, eq));
  const std::string value = trim(set.substr(eq + 1));
  if (key.empty()) throw BadInput("--set '" + set + "': empty key");
  const FieldInfo* f = find_field(fields, key);
  if (!f) throw BadInput("--set " + key + ": unknown key '" + key + "'" + suggestion(key, fields));
  if (value.empty()) throw BadInput("--set " + key + ": empty value");
  toml::table t;
  try {
    t = toml::parse("v = " + value, "--set " + key);
  } catch (const toml::parse_error& e) {
    throw BadInput("--set " + key + ": '" + value + "' is not a TOML value (" +
                   std::string(e.description()) + "; strings need quotes: 'KEY=\"text\"')");
  }
  if (t.size() != 1 || !t.get("v")) {
    throw BadInput("--set " + key + ": '" + value + "' is not a single TOML value");
  }
  apply(*f, *t.get("v"), "--set");
}

}  // namespace

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

ExperimentConfig resolve_config(const ConfigSource& source) {
  ExperimentConfig config;
  const std::vector<FieldInfo> fields = collect(config);
  if (!source.text.empty()) {
    toml::table table;
    try {
      table = toml::parse(source.text, source.origin);
    } catch (const toml::parse_error& e) {
      throw BadInput(parse_error_text(e, source.origin));
    }
    apply_table(table, "", fields, source.origin);
  }
  for (const std::string& set : source.sets) apply_set(set, fields);
  // Each key is in range by now; what is left are the rules between keys (docs/configuration.md,
  // "Validation").
  std::string error;
  if (!config.IsValid(&error)) {
    throw BadInput(source.origin + (source.sets.empty() ? "" : " with --set") + ": " + error);
  }
  return config;
}

ConfigSource make_config_source(const std::string& config_path,
                                const std::vector<std::string>& sets,
                                const std::string& fallback_text,
                                const std::string& fallback_name) {
  ConfigSource src;
  src.sets = sets;
  if (config_path.empty()) {
    src.text = fallback_text;
    src.origin = fallback_name;
  } else {
    src.file = config_path;
    src.text = read_file(config_path, "CONFIG");
    src.origin = config_path;
  }
  return src;
}

}  // namespace graspcue::app
