#pragma once
// Vehicle description (docs/model.md §1, §7) and every constant derived from it (docs/model.md
// §2–§4), computed once.
#include <array>
#include <optional>
#include <string>

#include "omniplan/dynamics/motor.hpp"
#include "omniplan/dynamics/types.hpp"

namespace omniplan {

struct WheelParams {
  double distance = 0;        // δ_i, horizontal |QP_i|
  double position_angle = 0;  // α_i, direction of QP_i in the platform frame
  double axle_angle = 0;      // β_i, axle direction n_i
  double roller_angle = 0;    // γ_i, roller axis vs axle (π/2 ordinary, ±π/4 Mecanum)
};

struct VehicleParams {
  std::string name = "vehicle";
  double mass = 0;                // m
  double com_height = 0;          // h, height of S above the plane
  double com_offset = 0;          // Δ_η: S along Qη (the file's |QS|, ≥ 0 there)
  double com_offset_xi = 0;       // Δ_ξ: S along Qξ (docs/model.md §10); 0 in the paper
  double wheel_radius = 0;        // R
  double yaw_inertia = 0;         // Λ², whole system about the vertical through S
  double wheel_spin_inertia = 0;  // λ², each wheel about its axle [kg m²]
  double motor_c1 = 0;            // c1, torque per volt [N m/V]
  double motor_c2 = 0;            // c2, back-EMF / viscous coefficient [N m s]
  // The datasheet form (docs/model.md §13), instead of motor_c1/motor_c2 (which are then 0):
  // the Vehicle derives c1, c2 and adds n² J to λ² (here the wheel's own).
  std::optional<MotorDatasheet> motor;
  double gravity = 9.81;        // g
  double footprint_radius = 0;  // disk around S used for obstacle clearance
  std::array<WheelParams, 3> wheels{};
};

// The paper's symmetric vehicle (docs/model.md §6, §7).
VehicleParams paperSymmetricParams();

// A validated vehicle with its derived matrices. The offsets Δ_ξ, Δ_η may have either sign here
// (a perturbed vehicle, docs/robust.md); a vehicle file's `com_offset` must not be negative.
// Construction throws InputError
// ("vehicle.<field>: <reason>") for invalid parameters, a singular vehicle (collinear contact
// points, det A = 0) or a singular Σ.
class Vehicle {
 public:
  explicit Vehicle(const VehicleParams& params);

  // The parameters the model uses: with a motor block, c1, c2 and λ² derived from it (and
  // `motor` empty, so that Vehicle(params()) is this vehicle again).
  const VehicleParams& params() const { return params_; }
  // The parameters as given (a motor block kept as such): what a vehicle file of it holds.
  const VehicleParams& givenParams() const { return given_; }
  // The datasheet the constants came from, if the vehicle was given one.
  const std::optional<MotorDatasheet>& motor() const { return given_.motor; }
  double lambda() const { return lambda_; }  // Λ = sqrt(yaw_inertia)

  // Contact points relative to S: SM_i = a_i e_ξ + b_i e_η − h e_z.
  const Vec3& contactXi() const { return contact_a_; }       // a_i
  const Vec3& contactEta() const { return contact_b_; }      // b_i
  const Vec3& axleCos() const { return cos_beta_; }          // cos β_i
  const Vec3& axleSin() const { return sin_beta_; }          // sin β_i
  const Vec3& rollerScale() const { return roller_scale_; }  // 1 / (R sin γ_i)

  const Mat3& sigma() const { return sigma_; }  // Σ: χ̇ = Σ v
  const Mat3& sigmaTransposeInverse() const { return sigma_t_inv_; }
  const Mat3& kinetic() const { return kinetic_; }  // K = M + λ² ΣᵀΣ
  const Mat3& kineticInverse() const { return kinetic_inv_; }
  const Mat3& kineticCholeskyL() const { return kinetic_l_; }  // K = L Lᵀ
  const Mat3& sigmaGram() const { return sigma_gram_; }        // ΣᵀΣ

  const Mat3& supportMatrix() const { return support_; }  // A in A N = r
  double supportDeterminant() const { return support_det_; }

  // v̇ = (A^v v) v3/Λ + B^v v + C^v U
  const Mat3& Av() const { return Av_; }
  const Mat3& Bv() const { return Bv_; }
  const Mat3& Cv() const { return Cv_; }
  // N = (A^N v) v3/Λ + B^N v + C^N U + D^N g   (paper's (2.17)); row i belongs to wheel i.
  const Mat3& AN() const { return AN_; }
  const Mat3& BN() const { return BN_; }
  const Mat3& CN() const { return CN_; }
  const Vec3& DN() const { return DN_; }
  const Vec3& CNRowNorms() const { return cn_row_norms_; }  // ‖c_i‖

  // Static reactions D^N g (Statement 3); all > 0 iff S projects inside the contact triangle.
  Vec3 staticReactions() const { return DN_ * params_.gravity; }
  double staticMargin() const { return staticReactions().minCoeff(); }

 private:
  VehicleParams params_;
  VehicleParams given_;
  double lambda_ = 0;
  Vec3 contact_a_, contact_b_, cos_beta_, sin_beta_, roller_scale_;
  Mat3 sigma_, sigma_t_inv_, kinetic_, kinetic_inv_, kinetic_l_, sigma_gram_;
  Mat3 support_;
  double support_det_ = 0;
  Mat3 Av_, Bv_, Cv_, AN_, BN_, CN_;
  Vec3 DN_, cn_row_norms_;
};

}  // namespace omniplan
