#pragma once
// Stage 5 of a trial, learn (training trials only): the grasp's outcome becomes an instance of the
// finger model, the section 4.2 step runs, and the features the learner asks for are made from
// this image and added to the model and its FeatureStore.
#include <cstdint>

#include "app/trial/observe.h"
#include "app/trial/perceive.h"
#include "app/trial/recommend.h"
#include "learning/learner.h"
#include "physics/grasp.h"
#include "vision/options.h"
#include "vision/planes.h"

namespace graspcue::trial {

// How the training signal is degraded (Fig. 8), and where new texels are sampled.
struct TrainingSignalOptions {
  double training_signal_noise_deg = 0.0;
  double outlier_fraction = 0.0;
  // Attention window (docs/reproduction.md, "Tuning"): 0 samples anywhere in the image; 35 px was
  // chosen on tuning seeds 1-5 against 0, 70 and 140.
  double sample_window_px = 35.0;
  template <class V>
  void visit(V& v) {
    v.field("training_signal_noise_deg", training_signal_noise_deg,
            "std of extra Gaussian noise on the recorded theta_H (Fig. 8)", 0.0, 90.0);
    v.field("outlier_fraction", outlier_fraction,
            "share of training grasps whose recorded theta_H is replaced by a random one", 0.0,
            1.0);
    v.field("sample_window_px", sample_window_px,
            "new texels are sampled at salient pixels within this distance of the servoing "
            "centroid (px; 0 = anywhere in the image)",
            0.0, 10000.0);
  }
};

// The theta_H given to the learner: the grasp's final orientation, with Gaussian noise, or
// replaced by a random orientation for an outlier; from Rng(seed, scene, kTrainingNoise, fingers).
struct TrainingSignal {
  double recorded_deg = 0;
  bool outlier = false;
};
TrainingSignal training_signal(const TrialScene& scene, int fingers, double final_orientation_deg,
                               const TrainingSignalOptions& options);

// A finger model with the parsed features it owns.
struct ModelFeatures {
  learning::FingerModel* model = nullptr;
  FeatureStore* store = nullptr;
};

struct LearnStep {
  TrainingSignal signal;
  learning::LearnOutcome outcome;
  int features_added = 0;
};

// Records the grasp, runs the learning step, and fulfils its feature requests: a texel primitive
// at a salient pixel within sample_window_px of the segmented centroid (the camera attends to
// where the hand goes; the whole image when nothing was segmented), and the expansion of the
// requested feature near its best match here. `stream` keys the step's three random streams,
// Rng(seed, scene, P, stream) for P = kFeatureChoice (the learner's pick of the feature to expand),
// kFeaturePrimitive (the new primitive's pixel) and kFeatureExpand (the primitive an expansion
// adds).
LearnStep learn(const ModelFeatures& mf, const ModelResponses& responses,
                const vision::ImagePlanes& planes, const Observation& obs, const TrialScene& scene,
                const Decision& decision, const physics::GraspResult& grasp,
                const TrainingSignalOptions& training, const vision::VisionOptions& vision,
                uint64_t stream);

}  // namespace graspcue::trial
