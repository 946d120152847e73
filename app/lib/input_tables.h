#pragma once
// The small CSV inputs of the analysis commands: `fit-mixture` (one angle per line) and `ks`
// (strength,correct). Both allow a header on the first non-empty line (one whose first field does
// not start with a number) and ignore blank lines. Every problem is a BadInput naming
// "--input PATH:LINE".
#include <string>
#include <vector>

namespace graspcue::app {

// Angles in degrees, one per line; at least one.
std::vector<double> read_angle_table(const std::string& path);

// Columns strength (finite) and correct (0 or 1); at least one row.
void read_strength_table(const std::string& path, std::vector<double>* strengths,
                         std::vector<bool>* correct);

}  // namespace graspcue::app
