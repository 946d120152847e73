#pragma once
// The pieces of the configuration code (config.h) shared by its files, not for other callers:
// config.cpp reads TOML and --set, config_write.cpp writes TOML and the key table,
// config_validate.cpp holds the range, choice and cross-field checks.
#include <string>
#include <vector>

#include "app/lib/config_fields.h"
#include "app/lib/experiment_config.h"

namespace graspcue::app::config_parts {

// The shortest text that reads back as x ("nan", "inf", "-inf"; "1.0" rather than "1").
std::string format_double(double x);
std::string join(const std::vector<std::string>& v, const char* sep = ", ");
// Every settable field of `config`, in visit() order.
std::vector<FieldInfo> collect(ExperimentConfig& config);

// Throws BadInput "ORIGIN: key 'KEY' WHAT".
[[noreturn]] void bad(const std::string& origin, const std::string& key, const std::string& what);
// Throws BadInput when v (printed as `text`) is outside the field's range.
void check_range(const std::string& origin, const FieldInfo& f, double v, const std::string& text);
// Throws BadInput when the field has choices and v is not one of them.
void check_choice(const std::string& origin, const FieldInfo& f, const std::string& v);

}  // namespace graspcue::app::config_parts
