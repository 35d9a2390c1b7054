// Actuation analysis of seed 000 (michieletto2018): force/moment coupling (Sec. III,
// Defs. 1-2, Table I), static hoverability with mono-directional rotors (Sec. IV,
// Def. 6, Prop. 4) and rotor-loss robustness (Sec. V, Defs. 7-9).
#pragma once

#include <limits>
#include <optional>
#include <vector>

#include "hil/core/allocation.hpp"

namespace hil::core {

// Singular values below kRankTolerance * scale count as zero.
inline constexpr double kRankTolerance = 1e-9;
// A hover margin (with sum u = 1, so at most 1/n) must exceed this to count as > 0.
inline constexpr double kMarginTolerance = 1e-7;

int numerical_rank(const Eigen::MatrixXd& M, double scale);

// Orthonormal basis B2 of ker(F2) (eq. 12); n x (n - rank F2).
Eigen::MatrixXd kernel_basis(const Eigen::MatrixXd& F2);

enum class Coupling { kFullyCoupled, kPartiallyCoupled, kUncoupled };
const char* to_string(Coupling c);  // "FC", "PC", "UC"

struct ActuationClass {
  int rank_F1 = 0;
  int rank_F2 = 0;
  int rank_F = 0;
  int free_force_dim = 0;  // dim F_B = rank(F1 B2), eq. 14
  int force_dim = 0;       // dim F = rank(F1)
  Coupling coupling = Coupling::kFullyCoupled;
  bool D1 = false, D2 = false, D3 = false;  // Def. 2
  bool SD1 = false, SD2 = false;
};
ActuationClass classify_actuation(const Allocation& a);

struct StaticHover {
  bool rank_F2_full = false;  // (11) rank F2 = 3
  // Largest t such that some u in ker F2 with sum(u) = 1 has u_i >= t for all i.
  // -infinity when ker F2 holds no u with sum(u) = 1. (26) holds iff hover_margin > 0.
  double hover_margin = -std::numeric_limits<double>::infinity();
  bool positive_kernel = false;       // (26): exists u > 0 in ker F2
  bool force_in_kernel = false;       // (28): exists u >= 0 in ker F2 with F1 u != 0
  bool statically_hoverable = false;  // Def. 6: (11), (26) and (28)
  // A hover input direction: the leximin point of {u >= 0 in ker F2, sum u = 1} (largest
  // smallest entry, i.e. the max-margin input when (26) holds, then the largest second
  // smallest, ...; unique, so independent of the LP solver's vertex and of the rotor order;
  // docs/analyze-json.md). Empty when that set is empty (neither (26) nor (28) holds).
  Eigen::VectorXd u_bar;
  // Preferential direction d* = F1 u_bar / |F1 u_bar| (Prop. 4, eq. 30); zero if undefined.
  Eigen::Vector3d d_star_B = Eigen::Vector3d::Zero();
};
StaticHover analyze_static_hover(const Allocation& a);

// Hover input at a given weight: u = u_bar * W / |F1 u_bar|, so that F1 u = W d*.
struct HoverInput {
  bool defined = false;
  Eigen::VectorXd u;               // w^2 per rotor
  Eigen::VectorXd speed_radps;     // sqrt(u)
  Eigen::VectorXd percent_of_max;  // 100 w / w_max
  bool within_limits = false;      // w_min <= w <= w_max for every rotor
};
HoverInput hover_input(const StaticHover& h, const Allocation& a, const std::vector<Rotor>& rotors, double weight_N);

// Limit-aware authority around the hover (issue 13, docs/analyze-json.md "Authority"):
// Def. 6 ignores the rotor speed limits. With the rotors' inputs u_i = w_i^2 confined to
// [w_min^2, w_max^2], the moments the remaining rotors can make while the thrust along d*
// holds the weight form the polytope
//   M = {F2 u : u_min <= u <= u_max, d*^T F1 u = W},
// a slice of the zonotope {[F2 u; d*^T F1 u]}. Its facets come from the zonotope's, whose
// normals are orthogonal to 3 of its generators (columns), so the largest ball around zero
// moment inside M is exact: the smallest distance to those planes. Measured as angular
// acceleration J^-1 tau, so that the axes compare.
struct HoverAuthority {
  bool defined = false;        // Def. 6 holds and d* is defined
  bool within_limits = false;  // zero moment with thrust W along d* is inside the limits
  // Radius of the largest ball of angular accelerations J^-1 tau around 0 that the rotors can
  // produce with the thrust along d* at the weight; < 0 when the hover itself is outside the
  // limits (the distance by which it is outside), -inf when M is empty.
  double angular_acceleration_margin_radps2 = -std::numeric_limits<double>::infinity();
  Eigen::Vector3d weakest_direction_B = Eigen::Vector3d::Zero();  // unit J^-1 tau of that margin
  // Angular acceleration reachable about the rotation that takes the body from level flight
  // (e3 up) to the hover attitude (d* up), e3 x d* in B: the transient's first need.
  double tilt_rad = 0.0;                          // angle between e3 and d*
  double tilt_axis_acceleration_radps2 = 0.0;     // largest |J^-1 tau| along +-(e3 x d*) in M
  double thrust_min_N = 0.0, thrust_max_N = 0.0;  // along d* with zero moment, in the limits
};
HoverAuthority hover_authority(const StaticHover& h, const Allocation& a, const std::vector<Rotor>& rotors,
                               const Eigen::Matrix3d& J_B, double weight_N);

enum class Robustness { kFullyRobust, kPartiallyRobust, kFullyVulnerable };
const char* to_string(Robustness r);  // "fully robust", ...

struct LossCase {
  std::vector<int> lost;  // 0-based indices into the airframe's rotor list
  ActuationClass actuation;
  StaticHover hover;
  HoverAuthority authority;
};

// The limit-aware prediction (docs/analyze-json.md "Authority"), beside Def. 6.
enum class LimitVerdict {
  kRecoverable,         // Def. 6, the hover within the limits, and authority for the transient
  kOutsideLimits,       // Def. 6 holds, but the hover input needs speeds outside [w_min, w_max]
  kTooLittleAuthority,  // hovers within the limits, too little authority for the transient
  kNotHoverable,        // Def. 6 fails
};
const char* to_string(LimitVerdict v);  // "recoverable", "outside_limits", ...
// Smallest angular-acceleration margin counted as authority (rad/s^2).
inline constexpr double kMinAuthorityRadps2 = 0.1;
// The transient check: the body must turn from level to the hover attitude (tilt_rad about
// the tilt axis, bang-bang at the tilt-axis acceleration: t = 2 sqrt(tilt / a)) before it
// falls `height_m` under the vertical thrust deficit at that tilt (g - T_max cos(tilt) / m;
// none when the thrust headroom makes up for the tilt).
LimitVerdict limit_verdict(const StaticHover& h, const HoverAuthority& a, double mass_kg, double gravity_mps2, double height_m);

struct AirframeAnalysis {
  std::vector<int> failed;  // 0-based rotors removed before the analysis (sorted)
  std::vector<int> active;  // 0-based healthy rotors, in order; columns of `allocation`
  Allocation allocation;
  ActuationClass actuation;
  StaticHover hover;
  HoverInput hover_input;
  HoverAuthority authority;
  std::vector<LossCase> single_losses;                   // one further healthy rotor lost (Def. 8)
  Robustness robustness = Robustness::kFullyVulnerable;  // Def. 9
  std::vector<LossCase> pair_losses;                     // two further rotors lost (only when asked)
};

// `failed` holds 0-based rotor indices; throws std::invalid_argument when one is out of range.
AirframeAnalysis analyze_airframe(const Airframe& af, const std::vector<int>& failed, bool pairs);

// A per-active-rotor vector laid out over all rotors (failed ones get `fill`).
Eigen::VectorXd expand_to_all(const Eigen::VectorXd& v_active, const std::vector<int>& active, int n_rotors, double fill = 0.0);

}  // namespace hil::core
