// Writing the experiment configuration: the fully resolved TOML (`config show`, config.toml of a
// run) and the key table (docs/configuration.md), both from the visit() metadata.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

#include "app/lib/config.h"
#include "app/lib/config_parts.h"

namespace graspcue::app {

namespace config_parts {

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

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

}  // namespace config_parts

using namespace config_parts;

namespace {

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

// A float that reads back as x, whole numbers in full ("700.0", not "7e+02").
std::string table_number(double x) {
  if (std::isfinite(x) && x == std::floor(x) && std::fabs(x) < 1e15) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", x);
    return buf;
  }
  return format_double(x);
}

// An extruded polygon as a TOML inline table, every field written out.
std::string polygon_table_text(const PolygonSpec& p) {
  std::string out = "{ name = " + quote(p.name) + ", polygon = [";
  for (size_t i = 0; i < p.vertices.size(); ++i) {
    out += (i ? ", [" : "[") + table_number(p.vertices[i].x()) + ", " +
           table_number(p.vertices[i].y()) + "]";
  }
  return out + "], height = " + table_number(p.height_m) +
         ", density = " + table_number(p.density_kg_m3) + " }";
}

}  // namespace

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
        } else if constexpr (std::is_same_v<T, ObjectList>) {
          std::string out = "[";
          for (size_t i = 0; i < p->names->size(); ++i) {
            const std::string& name = (*p->names)[i];
            out += i ? ", " : "";
            const PolygonSpec* polygon = nullptr;
            for (const PolygonSpec& q : *p->polygons) {
              if (q.name == name) polygon = &q;
            }
            out += polygon ? polygon_table_text(*polygon) : quote(name);
          }
          return out + "]";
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
        } else if constexpr (std::is_same_v<T, ObjectList>) {
          return "array of strings and polygon tables";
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
