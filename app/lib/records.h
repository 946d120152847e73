#pragma once
// One row of trials.csv per grasp, the statistics of results.json, and their text forms.
// Text forms are pure functions of the records (fixed formatting, fixed order), so the same
// configuration gives byte-identical files.
#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace graspcue::app {

struct TrialRecord {
  int fold = 0;
  std::string phase;       // "train" | "test"
  int trial = 0;           // scene index (the key of all its random streams)
  std::string controller;  // "native2" | "native3" | "vision"
  std::string object;
  double object_x_m = 0, object_y_m = 0, object_yaw_deg = 0;
  int fingers = 2;
  double initial_orientation_deg = 0;
  std::optional<double> recommended_orientation_deg;  // vision trials with a recommendation
  double final_orientation_deg = 0;
  // Distance of the orientation the grasp started from (the recommendation, or the random start
  // when there was none) to the nearest best orientation of the oracle (app/trial/score.h,
  // docs/evaluation.md); correct = error_deg < t_e; correction_deg = how far the controller turned
  // the hand (start to final). All three are empty for native trials, for a grasp whose simulation
  // failed a health check, and where every orientation is optimal (oracle_all_optimal).
  std::optional<double> error_deg;
  std::optional<double> correction_deg;
  std::optional<bool> correct;
  std::optional<double> mu0;  // empty when infeasible
  int probes = 0;
  bool stable = false;
  bool stable_measured = true;  // false with grasp.hold_test off: `stable` is written empty
  // Training rows: the recorded training signal was replaced by a random orientation; test rows:
  // the object was turned after the image was taken (crossval.test_outliers).
  bool outlier = false;
  // Extras (the contract allows more columns).
  std::optional<double> recorded_orientation_deg;  // training signal given to the learner
  int feature_id = -1;                             // feature behind the recommendation
  int model_features = 0;                          // features in the model when recommending
  double hand_center_error_m = 0;                  // servoing error (diagnostic only)
  long long sim_steps = 0;
  bool new_features = false;  // the learner asked for new features after this trial
  // The oracle of the scored prediction: "all" in trials.csv when every orientation is optimal,
  // else the number of best orientations (0: the hand closes on nothing), and their mu0.
  bool oracle_all_optimal = false;
  std::optional<int> oracle_optima;
  std::optional<double> oracle_mu0;
  // The training stream's pass (1-based; crossval.train_passes) of a training row, 0 (empty in
  // trials.csv) on test rows.
  int train_pass = 0;
  // A scene with several objects (scene.objects_per_scene; docs/physics.md, "Grasping in
  // clutter"): the object the grasp met (its index in the scene, 0 = the scene's first) and the
  // grasp's place in the scene's sequence (0 = the first image; N - scene_grasp objects were on
  // the table). Both 0 in a scene with one object.
  int scene_object = 0;
  int scene_grasp = 0;
  // Lowerings of the hand that met a neighbouring object (physics::GraspResult), each one of the
  // probes; probes == blocked_descents: the grasp never started.
  int blocked_descents = 0;
  // The configuration (docs/learning.md, "The configuration"), world frame: the hand position the
  // recommendation's mode predicts and where the palm axis ended, each as an offset from the
  // servoing centre (m), and the fingers' azimuths (deg, thumb first) the mode predicts and of the
  // final contacts seen from the final palm axis. Empty when the recommendation has no
  // configuration, or the grasp did not end with every finger on a contact (azimuths only).
  std::optional<double> recommended_offset_x_m, recommended_offset_y_m;
  double final_offset_x_m = 0, final_offset_y_m = 0;
  // The oracle's best hand position (physics::best_hand_xy: the point under the object's centre
  // of mass, from its geometry and density), as the same offset; scoring only, never seen by the
  // learner or the controller. Empty when the scene carries no simulated surface.
  std::optional<double> best_offset_x_m, best_offset_y_m;
  std::array<std::optional<double>, 3> recommended_azimuth_deg, final_azimuth_deg;
  // The oracle's finger placement (trial::Score::best_azimuths_deg: from its best hand position,
  // at the best orientation nearest the recommended theta_h), world degrees, thumb first; scoring
  // only. Only on rows whose grasp started from the recommended configuration (and K = 2 empty
  // with two fingers).
  std::array<std::optional<double>, 3> best_azimuth_deg;
  // The simulation's health warning (physics::GraspResult::health_warning; docs/physics.md,
  // "Health checks"), empty when healthy. Last column of trials.csv. A warned trial is counted
  // in results.json ("sim_warnings") and left out of the controller statistics.
  std::string sim_warning;
};

std::string trials_csv_header();
std::string trials_csv_row(const TrialRecord& r);
// Parses a row written by trials_csv_row (journal replay, merge). Throws BadInput on malformed.
TrialRecord parse_trials_csv_row(const std::string& line, const std::string& origin);

// Canonical order of rows in trials.csv: fold, phase (train before test), pass, controller, trial,
// scene_grasp, fingers.
void sort_records(std::vector<TrialRecord>& records);

// {"trials", "median_error_deg", "correct_rate", "mean_abs_error_deg", "objects", "outliers",
// "poor_on_outliers"} over rows with an error; "objects" names the objects those rows pool,
// "outliers" counts the rows flagged outlier and "poor_on_outliers" is the share of the incorrect
// rows that are outliers (null when none is incorrect). null when no row has an error and the
// oracle found every orientation optimal on them (the cylinder: nothing to predict).
nlohmann::json error_stats(const std::vector<const TrialRecord*>& rows);
// {"mu0_median", "mu0_p90", "probes_median", "single_probe_fraction", "over20_fraction",
//  "trials", "stable_fraction", "infeasible_fraction", "sim_warnings"}: rows with a sim_warning
// are only counted in "sim_warnings"; every other statistic, "trials" included, is over the rest.
nlohmann::json controller_stats(const std::vector<const TrialRecord*>& rows);
// The recommended finger azimuths against the oracle's placement (best_azimuth_deg): the largest
// circular distance over the fingers, degrees; empty unless the row has both for the same fingers.
std::optional<double> recommended_azimuth_error_deg(const TrialRecord& r);

double median(std::vector<double> v);
// A statistic for results.json: rounded to 1e-9, null when not finite.
nlohmann::json number_or_null(double x);
double quantile(std::vector<double> v, double q);  // linear interpolation (type 7)

}  // namespace graspcue::app
