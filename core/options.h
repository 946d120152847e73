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
#include <cstdint>
#include <string>
#include <vector>
