#include "core/angles.h"

namespace graspcue {

double wrap_deg(double deg, double period) {
  double r = std::fmod(deg, period);
  if (r < 0) r += period;
  // fmod of a tiny negative number plus period can round up to exactly period.
  if (r >= period) r = 0.0;
  return r;
}

double wrap_signed_deg(double deg, double period) {
  double r = wrap_deg(deg + period / 2.0, period) - period / 2.0;
  return r;
}

double dist_deg(double a, double b, double period) {
  return std::fabs(wrap_signed_deg(a - b, period));
}

double wrap_rad(double rad) { return deg_to_rad(wrap_deg(rad_to_deg(rad))); }
double wrap_signed_rad(double rad) { return deg_to_rad(wrap_signed_deg(rad_to_deg(rad))); }

}  // namespace graspcue
