#pragma once
// Grasp quality mu0 (docs/objects.md, "Grasp quality mu0"): the smallest Coulomb
// friction coefficient with which 2 or 3 point contacts hold an object in equilibrium when every
// finger pushes with the SAME force magnitude, as the grasp controller does.
//
//  - 2 contacts: the forces lie along the line joining the contacts (equal and opposite);
//    mu0 = max over both of tan(angle between the force and the normal).
//  - 3 contacts: three equal forces in equilibrium lie in the contacts' plane, 120 degrees apart,
//    their lines of action meeting in one point. For each of the two cyclic orders the zero-moment
//    condition a sin(psi) + b cos(psi) = 0 fixes their common rotation psi up to psi + pi; a
//    candidate counts only if every force pushes (positive component along its normal), and
//    mu0 = min over candidates of max over the three of tan(angle between force and normal). The
//    angle is taken in 3D, so a normal tilted out of the contact plane costs its tilt.
//
// Degenerate sets, documented in docs/objects.md: coincident contacts (all within 1e-12 of the
// coordinate magnitude) are infeasible; three collinear contacts leave the force plane free to
// turn about their line, and an exactly equilateral contact triangle in the "wrong" cyclic order
// makes every psi moment-free: both are minimised numerically over the free angle instead.
//
// mu0 is invariant under rotation, translation and uniform scaling of the contact set.
#include <Eigen/Core>
#include <array>
#include <limits>
#include <vector>

namespace graspcue::physics {

struct ContactPoint {
  Eigen::Vector3d position;
  Eigen::Vector3d normal;  // points INTO the object; need not be unit length, must be non-zero
};

struct Mu0Result {
  bool feasible = false;
  double mu0 = std::numeric_limits<double>::infinity();
  // Unit force directions of the best candidate, one per contact (only the first
  // contacts.size() entries are meaningful; zero when infeasible).
  std::array<Eigen::Vector3d, 3> force_directions = {
      Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
};

// 2 or 3 contacts, else throws std::invalid_argument; also throws std::invalid_argument for
// non-finite coordinates or a zero-length normal. Infeasible sets are a result, not an error.
Mu0Result compute_mu0(const std::vector<ContactPoint>& contacts);

// tan of the angle between a force direction and an inward normal (both any non-zero length);
// +infinity when the force does not push (non-positive component along the normal).
double friction_tan(const Eigen::Vector3d& force, const Eigen::Vector3d& normal);

}  // namespace graspcue::physics
