#include "app/lib/config.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>

#include "core/atomic_file.h"
#include "core/errors.h"

namespace graspcue::app {
namespace {

std::string format_double(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[64];
  for (int prec = 1; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  std::string s = buf;
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char b[8];
          std::snprintf(b, sizeof b, "\\u%04x", c);
          out += b;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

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

std::string join(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

std::vector<FieldInfo> collect(ExperimentConfig& config) {
  FieldCollector c;
  config.visit(c);
  return std::move(c.fields());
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

[[noreturn]] void bad(const std::string& origin, const std::string& key, const std::string& what) {
  throw BadInput(origin + ": key '" + key + "' " + what);
}

void check_range(const std::string& origin, const FieldInfo& f, double v, const std::string& text) {
  if (v < f.lo || v > f.hi) {
    std::string lo = std::holds_alternative<double*>(f.ref) ? format_double(f.lo)
                                                            : std::to_string(int64_t(f.lo));
    std::string hi = std::holds_alternative<double*>(f.ref) ? format_double(f.hi)
                                                            : std::to_string(int64_t(f.hi));
    bad(origin, f.key, "= " + text + " is out of range [" + lo + ", " + hi + "]");
  }
}

void check_choice(const std::string& origin, const FieldInfo& f, const std::string& v) {
  if (f.choices.empty()) return;
  if (std::find(f.choices.begin(), f.choices.end(), v) == f.choices.end()) {
    bad(origin, f.key, "= \"" + v + "\" is not one of: " + join(f.choices));
  }
}

// Applies one TOML value to one field; throws BadInput naming the origin and key.
void apply(const FieldInfo& f, const toml::node& n, const std::string& origin) {
  std::visit(
      [&](auto* p) {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, double>) {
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
          *p = v;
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
          auto a = n.as_array();
          if (!a) bad(origin, f.key, "must be an array of strings, got " + node_type_name(n));
          std::vector<std::string> out;
          for (const auto& e : *a) {
            auto s = e.as_string();
            if (!s) bad(origin, f.key, "must contain only strings, found " + node_type_name(e));
            check_choice(origin, f, s->get());
            out.push_back(s->get());
          }
          if (out.size() < f.min_size) {
            bad(origin, f.key, "needs at least " + std::to_string(f.min_size) + " element(s)");
          }
          *p = std::move(out);
        } else if constexpr (std::is_same_v<T, FingerSetting>) {
          if (auto i = n.as_integer()) {
            if (i->get() != 2 && i->get() != 3) {
              bad(origin, f.key, "= " + std::to_string(i->get()) + " must be 2, 3 or \"choose\"");
            }
            p->value = static_cast<int>(i->get());
          } else if (auto s = n.as_string()) {
            if (s->get() == "choose") {
              p->value = 0;
            } else if (s->get() == "2" || s->get() == "3") {
              p->value = s->get()[0] - '0';
            } else {
              bad(origin, f.key, "= \"" + s->get() + "\" must be 2, 3 or \"choose\"");
            }
          } else {
            bad(origin, f.key, "must be 2, 3 or \"choose\", got " + node_type_name(n));
          }
        } else if constexpr (std::is_same_v<T, EnumRef>) {
          std::vector<std::string> names;
          if (!p->list) {
            auto s = n.as_string();
            if (!s) bad(origin, f.key, "must be a string, got " + node_type_name(n));
            names.push_back(s->get());
          } else {
            auto a = n.as_array();
            if (!a) bad(origin, f.key, "must be an array of strings, got " + node_type_name(n));
            for (const auto& e : *a) {
              auto s = e.as_string();
              if (!s) bad(origin, f.key, "must contain only strings, found " + node_type_name(e));
              names.push_back(s->get());
            }
            if (names.size() < f.min_size) {
              bad(origin, f.key, "needs at least " + std::to_string(f.min_size) + " element(s)");
            }
          }
          for (const auto& name : names) check_choice(origin, f, name);
          p->set(names);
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

bool ExperimentConfig::IsValid(std::string* error) const {
  if (!check_ranges(*this, "", error) || !render.IsValid(error) || !grasp.IsValid(error) ||
      !servo.IsValid(error) || !vision.IsValid(error) || !learning.IsValid(error)) {
    return false;
  }
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  const auto& ctrls = compare.controllers;
  for (size_t i = 0; i < ctrls.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (ctrls[i] == ctrls[j]) {
        return fail("compare.controllers: \"" + to_string(ctrls[i]) + "\" is listed twice");
      }
    }
  }
  // A native run grasps with the native controllers only: without one it would run nothing.
  if (kind == ExperimentKind::kNative && std::find_if(ctrls.begin(), ctrls.end(), [](Controller c) {
                                           return c != Controller::kVision;
                                         }) == ctrls.end()) {
    return fail("compare.controllers: kind = \"native\" needs native2 or native3 in the list");
  }
  return true;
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
  for (const std::string& set : source.sets) {
    const auto eq = set.find('=');
    if (eq == std::string::npos) {
      throw BadInput("--set '" + set + "': expected KEY=VALUE (VALUE a TOML value)");
    }
    const std::string key = trim(set.substr(0, eq));
    const std::string value = trim(set.substr(eq + 1));
    if (key.empty()) throw BadInput("--set '" + set + "': empty key");
    const FieldInfo* f = find_field(fields, key);
    if (!f)
      throw BadInput("--set " + key + ": unknown key '" + key + "'" + suggestion(key, fields));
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

std::string toml_value_text(const FieldInfo& f) {
  return std::visit(
      [&](auto* p) -> std::string {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, double>) {
          return format_double(*p);
        } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, int64_t>) {
          return std::to_string(*p);
        } else if constexpr (std::is_same_v<T, bool>) {
          return *p ? "true" : "false";
        } else if constexpr (std::is_same_v<T, std::string>) {
          return quote(*p);
        } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
          std::string out = "[";
          for (size_t i = 0; i < p->size(); ++i) out += (i ? ", " : "") + quote((*p)[i]);
          return out + "]";
        } else if constexpr (std::is_same_v<T, FingerSetting>) {
          return p->choose() ? std::string("\"choose\"") : std::to_string(p->value);
        } else {
          const std::vector<std::string> names = p->get();
          if (!p->list) return quote(names.at(0));
          std::string out = "[";
          for (size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + quote(names[i]);
          return out + "]";
        }
      },
      f.ref);
}

std::string field_type_name(const FieldInfo& f) {
  return std::visit(
      [](auto* p) -> std::string {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, double>) {
          return "float";
        } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, int64_t>) {
          return "integer";
        } else if constexpr (std::is_same_v<T, bool>) {
          return "boolean";
        } else if constexpr (std::is_same_v<T, std::string>) {
          return "string";
        } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
          return "array of strings";
        } else if constexpr (std::is_same_v<T, FingerSetting>) {
          return "2, 3 or \"choose\"";
        } else {
          return p->list ? "array of strings" : "string";
        }
      },
      f.ref);
}

std::string field_range_text(const FieldInfo& f) {
  if (std::holds_alternative<double*>(f.ref)) {
    return format_double(f.lo) + " .. " + format_double(f.hi);
  }
  if (std::holds_alternative<int*>(f.ref) || std::holds_alternative<int64_t*>(f.ref)) {
    return std::to_string(int64_t(f.lo)) + " .. " + std::to_string(int64_t(f.hi));
  }
  if (!f.choices.empty()) return "one of: " + join(f.choices);
  return "";
}

std::string config_to_toml(ExperimentConfig config) {
  std::vector<FieldInfo> fields = collect(config);
  // Sections in order of first appearance; a section fed by several structs stays one table.
  std::vector<std::string> order;
  std::map<std::string, std::string> body;
  for (const auto& f : fields) {
    const auto dot = f.key.rfind('.');
    const std::string section = dot == std::string::npos ? "" : f.key.substr(0, dot);
    const std::string leaf = dot == std::string::npos ? f.key : f.key.substr(dot + 1);
    if (!body.count(section)) order.push_back(section);
    body[section] += leaf + " = " + toml_value_text(f) + "\n";
  }
  std::ostringstream out;
  out << "# graspcue configuration (fully resolved: defaults, then the file, then --set)\n";
  // Top-level keys must come before the first table header.
  if (body.count("")) out << body[""];
  for (const auto& section : order) {
    if (section.empty()) continue;
    out << "\n[" << section << "]\n" << body[section];
  }
  return out.str();
}

std::string config_reference_markdown() {
  ExperimentConfig config;
  std::vector<FieldInfo> fields = collect(config);
  std::ostringstream out;
  out << "| key | type | default | range | meaning |\n|---|---|---|---|---|\n";
  for (const auto& f : fields) {
    std::string def = toml_value_text(f);
    out << "| `" << f.key << "` | " << field_type_name(f) << " | `" << def << "` | "
        << field_range_text(f) << " | " << f.doc << " |\n";
  }
  return out.str();
}

}  // namespace graspcue::app
