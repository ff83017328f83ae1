#pragma once
// What the robot stands on (MODEL.md, "Substrates"): rigid ground, a compliant platform or a
// granular bed. A substrate is a description; its dynamics live in src/substrate/, one file each.

#include <limits>
#include <optional>
#include <variant>

namespace liftoff {

/// The paper's ground: an immovable floor (touchdown scales v by RobotParams::e).
struct RigidGround {
  static constexpr const char* name = "rigid";  ///< the substrate's name in files and messages
  /// Nothing to check.
  void validate() const {}
};

/// A platform of mass m_s on a spring k_s and damper c_s (a branch, a force plate): contact is
/// x - y_s < 0, touchdown conserves momentum and scales the closing speed by RobotParams::e.
struct CompliantPlatform {
  static constexpr const char* name = "compliant";  ///< the substrate's name in files and messages
  double m_s = std::numeric_limits<double>::quiet_NaN();  ///< platform mass [kg], > 0; must be set
  double k_s = std::numeric_limits<double>::quiet_NaN();  ///< platform spring [N/m], > 0; must be set
  std::optional<double> zeta_s = 0.0;  ///< platform damping ratio c_s / (2 sqrt(k_s m_s)) [-]; exactly one of zeta_s and c_s
  std::optional<double> c_s;           ///< platform damping [N s/m]; exactly one of zeta_s and c_s

  /// Throws InvalidArgument naming the first bad field ("substrate.k_s = ...").
  void validate() const;
  /// c_s [N s/m], from c_s or from zeta_s.
  double damping() const;
  /// The platform's own natural angular frequency sqrt(k_s / m_s) [rad/s].
  double omega() const;
};

/// A plastic granular bed (Katsuragi & Durian's force law): grains resist a foot moving down with
/// k_g z + b_g z'^2 and never push back. The foot is massless (m_f = 0, the default), or a body
/// that carries the grains it sets moving (alpha z, up to m_add_max) and rides on the spring in
/// the air (m_f > 0).
struct GranularBed {
  static constexpr const char* name = "granular";  ///< the substrate's name in files and messages
  double k_g = 2000.0;     ///< depth stiffness [N/m], > 0
  double b_g = 200.0;      ///< inertial drag coefficient [kg/m], > 0
  double m_f = 0.0;        ///< foot mass [kg], >= 0 (0: a massless foot)
  double alpha = 2.0;      ///< added grain mass per depth [kg/m], >= 0 (with m_f > 0)
  double m_add_max = 0.05; ///< the most added mass [kg], >= 0 (with m_f > 0)

  /// Throws InvalidArgument naming the first bad field ("substrate.k_g = ...").
  void validate() const;
  /// The foot's depth at rest under a weight W (the robot's, and the foot's if it has mass):
  /// z0 = W / k_g [m].
  double rest_depth(double weight) const { return weight / k_g; }
};

/// One substrate of any kind; rigid ground unless set.
class Substrate {
 public:
  /// The registered kinds.
  using Kind = std::variant<RigidGround, CompliantPlatform, GranularBed>;

  /// Rigid ground.
  Substrate() = default;
  /// A substrate of one kind (validated by validate(), not here).
  Substrate(RigidGround g) : kind_(g) {}
  /// A compliant platform.
  Substrate(CompliantPlatform p) : kind_(p) {}
  /// A granular bed.
  Substrate(GranularBed b) : kind_(b) {}

  /// The kind's name: "rigid", "compliant" or "granular".
  const char* name() const;
  /// True for rigid ground (the exact method's closed forms apply).
  bool rigid() const { return std::holds_alternative<RigidGround>(kind_); }
  /// Throws InvalidArgument naming the first bad field and its value.
  void validate() const;
  /// The kind's own parameters.
  const Kind& parameters() const { return kind_; }
  /// The compliant platform, or null for another kind.
  const CompliantPlatform* compliant() const { return std::get_if<CompliantPlatform>(&kind_); }
  /// The granular bed, or null for another kind.
  const GranularBed* granular() const { return std::get_if<GranularBed>(&kind_); }

 private:
  Kind kind_;
};

}  // namespace liftoff
