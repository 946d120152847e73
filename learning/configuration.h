#pragma once
// The grasp configuration beyond theta_H (docs/learning.md, "The configuration"): where the palm
// axis ended and each finger's final azimuth, recorded in the frame of a feature that fired (its
// location, turned by its orientation theta_f), so that the record does not depend on the object's
// pose; and the fit of such records for one mode of a feature's mixture: a weighted maximum-
// likelihood Gaussian of the hand offsets and one weighted von Mises mean direction per finger,
// the weights being the mode's posterior probabilities of the records' offsets theta_H - theta_f.
//
// Units: table coordinates in metres (the pipeline maps image points onto the table), angles in
// degrees counterclockwise, world frame for a configuration, feature frame for a record.
#include <vector>

namespace graspcue::learning {

// A grasp's final configuration, world frame.
struct GraspConfiguration {
  double hand_x_m = 0, hand_y_m = 0;        // the palm axis on the table
  std::vector<double> finger_azimuths_deg;  // thumb first; each contact's direction from the axis
};

// The same configuration seen from a feature at (x, y) with orientation theta_f.
struct ConfigurationRecord {
  double offset_x_m = 0, offset_y_m = 0;  // R(-theta_f) (hand - feature location)
  std::vector<double> azimuths_deg;       // finger azimuth - theta_f, in [0, 360)
};

ConfigurationRecord record_in_feature_frame(const GraspConfiguration& c, double feature_x_m,
                                            double feature_y_m, double theta_f_deg);
GraspConfiguration configuration_from_record(const ConfigurationRecord& r, double feature_x_m,
                                             double feature_y_m, double theta_f_deg);

// The fit for one mode. `valid` when the records' weights sum to more than zero and every record
// has the same finger count.
struct ConfigurationModel {
  bool valid = false;
  double weight = 0;                  // sum of the weights (the mode's effective points)
  double mean_x_m = 0, mean_y_m = 0;  // the Gaussian's mean offset
  double var_xx = 0, var_xy = 0, var_yy = 0;
  std::vector<double> azimuth_mean_deg;  // per finger, [0, 360)
  std::vector<double> azimuth_kappa;     // per finger, the ML concentration (capped)
};

// Weighted ML estimates: the mean and covariance of the offsets, and per finger the mean
// direction and A^-1 of the weighted mean resultant length (capped at kappa_max).
ConfigurationModel fit_configuration(const std::vector<ConfigurationRecord>& records,
                                     const std::vector<double>& weights, double kappa_max);

// A mode's prediction of the configuration on one image, world frame: the mode's Gaussian turned
// to the feature's location and orientation theta_f (mean and covariance), and per finger the
// mean azimuth with its concentration.
struct ConfigurationPrediction {
  double x_m = 0, y_m = 0;
  double var_xx = 0, var_xy = 0, var_yy = 0;
  std::vector<double> azimuth_deg;
  std::vector<double> azimuth_kappa;
};

ConfigurationPrediction predict_configuration(const ConfigurationModel& m, double feature_x_m,
                                              double feature_y_m, double theta_f_deg);

// Several features' predictions as one (learning.configuration_combine = "precision";
// docs/learning.md, "The configuration"): the product of their Gaussians, i.e. the mean weighted
// by each covariance's inverse, each covariance first widened by position_floor_m^2 on the
// diagonal (a fit of a few identical records must not outweigh everything); per finger the
// direction of the kappa-weighted sum of unit vectors (the product of the von Mises densities).
// All predictions must have the same finger count; throws std::invalid_argument otherwise or when
// `predictions` is empty.
GraspConfiguration combine_predictions(const std::vector<ConfigurationPrediction>& predictions,
                                       double position_floor_m);

}  // namespace graspcue::learning
