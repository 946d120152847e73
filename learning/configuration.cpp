#include "learning/configuration.h"

#include <cmath>
#include <stdexcept>

#include "core/angles.h"
#include "learning/circular.h"

namespace graspcue::learning {

ConfigurationRecord record_in_feature_frame(const GraspConfiguration& c, double feature_x_m,
                                            double feature_y_m, double theta_f_deg) {
  const double a = deg_to_rad(theta_f_deg);
  const double dx = c.hand_x_m - feature_x_m, dy = c.hand_y_m - feature_y_m;
  ConfigurationRecord r;
  r.offset_x_m = std::cos(a) * dx + std::sin(a) * dy;
  r.offset_y_m = -std::sin(a) * dx + std::cos(a) * dy;
  for (const double az : c.finger_azimuths_deg)
    r.azimuths_deg.push_back(wrap_deg(az - theta_f_deg));
  return r;
}

GraspConfiguration configuration_from_record(const ConfigurationRecord& r, double feature_x_m,
                                             double feature_y_m, double theta_f_deg) {
  const double a = deg_to_rad(theta_f_deg);
  GraspConfiguration c;
  c.hand_x_m = feature_x_m + std::cos(a) * r.offset_x_m - std::sin(a) * r.offset_y_m;
  c.hand_y_m = feature_y_m + std::sin(a) * r.offset_x_m + std::cos(a) * r.offset_y_m;
  for (const double az : r.azimuths_deg)
    c.finger_azimuths_deg.push_back(wrap_deg(az + theta_f_deg));
  return c;
}

ConfigurationModel fit_configuration(const std::vector<ConfigurationRecord>& records,
                                     const std::vector<double>& weights, double kappa_max) {
  ConfigurationModel m;
  if (records.empty() || records.size() != weights.size()) return m;
  const size_t fingers = records.front().azimuths_deg.size();
  double w_sum = 0, sx = 0, sy = 0;
  for (size_t i = 0; i < records.size(); ++i) {
    if (records[i].azimuths_deg.size() != fingers) return m;
    const double w = weights[i];
    if (!(w >= 0) || !std::isfinite(w)) return m;
    w_sum += w;
    sx += w * records[i].offset_x_m;
    sy += w * records[i].offset_y_m;
  }
  if (!(w_sum > 0)) return m;
  m.valid = true;
  m.weight = w_sum;
  m.mean_x_m = sx / w_sum;
  m.mean_y_m = sy / w_sum;
  std::vector<double> c(fingers, 0.0), s(fingers, 0.0);
  for (size_t i = 0; i < records.size(); ++i) {
    const double w = weights[i];
    const double dx = records[i].offset_x_m - m.mean_x_m, dy = records[i].offset_y_m - m.mean_y_m;
    m.var_xx += w * dx * dx;
    m.var_xy += w * dx * dy;
    m.var_yy += w * dy * dy;
    for (size_t f = 0; f < fingers; ++f) {
      const double a = deg_to_rad(records[i].azimuths_deg[f]);
      c[f] += w * std::cos(a);
      s[f] += w * std::sin(a);
    }
  }
  m.var_xx /= w_sum;
  m.var_xy /= w_sum;
  m.var_yy /= w_sum;
  for (size_t f = 0; f < fingers; ++f) {
    m.azimuth_mean_deg.push_back(wrap_deg(rad_to_deg(std::atan2(s[f], c[f]))));
    const double r = std::hypot(c[f], s[f]) / w_sum;
    m.azimuth_kappa.push_back(inverse_mean_resultant_length(std::min(r, 1.0 - 1e-12), kappa_max));
  }
  return m;
}

ConfigurationPrediction predict_configuration(const ConfigurationModel& m, double feature_x_m,
                                              double feature_y_m, double theta_f_deg) {
  ConfigurationRecord mean;
  mean.offset_x_m = m.mean_x_m;
  mean.offset_y_m = m.mean_y_m;
  mean.azimuths_deg = m.azimuth_mean_deg;
  const GraspConfiguration c =
      configuration_from_record(mean, feature_x_m, feature_y_m, theta_f_deg);
  ConfigurationPrediction p;
  p.x_m = c.hand_x_m;
  p.y_m = c.hand_y_m;
  p.azimuth_deg = c.finger_azimuths_deg;
  p.azimuth_kappa = m.azimuth_kappa;
  // R S R^T with R the turn by theta_f.
  const double a = deg_to_rad(theta_f_deg), co = std::cos(a), si = std::sin(a);
  p.var_xx = co * co * m.var_xx - 2 * co * si * m.var_xy + si * si * m.var_yy;
  p.var_yy = si * si * m.var_xx + 2 * co * si * m.var_xy + co * co * m.var_yy;
  p.var_xy = co * si * (m.var_xx - m.var_yy) + (co * co - si * si) * m.var_xy;
  return p;
}

GraspConfiguration combine_predictions(const std::vector<ConfigurationPrediction>& predictions,
                                       double position_floor_m) {
  if (predictions.empty()) throw std::invalid_argument("combine_predictions: no prediction");
  const size_t fingers = predictions.front().azimuth_deg.size();
  const double floor2 = position_floor_m * position_floor_m;
  // Sum of the precisions P_i and of P_i mu_i.
  double pxx = 0, pxy = 0, pyy = 0, bx = 0, by = 0;
  std::vector<double> c(fingers, 0.0), s(fingers, 0.0);
  for (const ConfigurationPrediction& p : predictions) {
    if (p.azimuth_deg.size() != fingers || p.azimuth_kappa.size() != fingers) {
      throw std::invalid_argument("combine_predictions: finger counts differ");
    }
    const double sxx = p.var_xx + floor2, syy = p.var_yy + floor2, sxy = p.var_xy;
    const double det = sxx * syy - sxy * sxy;
    if (!(det > 0)) throw std::invalid_argument("combine_predictions: covariance not positive");
    const double ixx = syy / det, iyy = sxx / det, ixy = -sxy / det;
    pxx += ixx;
    pxy += ixy;
    pyy += iyy;
    bx += ixx * p.x_m + ixy * p.y_m;
    by += ixy * p.x_m + iyy * p.y_m;
    for (size_t f = 0; f < fingers; ++f) {
      const double az = deg_to_rad(p.azimuth_deg[f]);
      c[f] += p.azimuth_kappa[f] * std::cos(az);
      s[f] += p.azimuth_kappa[f] * std::sin(az);
    }
  }
  const double det = pxx * pyy - pxy * pxy;
  GraspConfiguration out;
  out.hand_x_m = (pyy * bx - pxy * by) / det;
  out.hand_y_m = (-pxy * bx + pxx * by) / det;
  for (size_t f = 0; f < fingers; ++f) {
    // No concentration at all (every kappa 0): the first prediction's direction.
    out.finger_azimuths_deg.push_back(std::hypot(c[f], s[f]) > 0
                                          ? wrap_deg(rad_to_deg(std::atan2(s[f], c[f])))
                                          : wrap_deg(predictions.front().azimuth_deg[f]));
  }
  return out;
}

}  // namespace graspcue::learning
