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
  bool positive_kernel = false;  // (26): exists u > 0 in ker F2
  bool force_in_kernel = false;  // (28): exists u >= 0 in ker F2 with F1 u != 0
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
HoverInput hover_input(const StaticHover& h, const Allocation& a, const std::vector<Rotor>& rotors,
                       double weight_N);

enum class Robustness { kFullyRobust, kPartiallyRobust, kFullyVulnerable };
const char* to_string(Robustness r);  // "fully robust", ...

struct LossCase {
  std::vector<int> lost;  // 0-based indices into the airframe's rotor list
  ActuationClass actuation;
  StaticHover hover;
};

struct AirframeAnalysis {
  std::vector<int> failed;  // 0-based rotors removed before the analysis (sorted)
  std::vector<int> active;  // 0-based healthy rotors, in order; columns of `allocation`
  Allocation allocation;
  ActuationClass actuation;
  StaticHover hover;
  HoverInput hover_input;
  std::vector<LossCase> single_losses;  // one further healthy rotor lost (Def. 8)
  Robustness robustness = Robustness::kFullyVulnerable;  // Def. 9
  std::vector<LossCase> pair_losses;    // two further rotors lost (only when asked)
};

// `failed` holds 0-based rotor indices; throws std::invalid_argument when one is out of range.
AirframeAnalysis analyze_airframe(const Airframe& af, const std::vector<int>& failed, bool pairs);

// A per-active-rotor vector laid out over all rotors (failed ones get `fill`).
Eigen::VectorXd expand_to_all(const Eigen::VectorXd& v_active, const std::vector<int>& active,
                              int n_rotors, double fill = 0.0);

}  // namespace hil::core
