// The sparsity structure of the full-collocation NLP: every Jacobian and Hessian entry its
// callbacks write, as slots assigned once (nlp/slot_table.hpp), in the order the callbacks
// visit them. Hessian: lower triangle; Dual2 lower-triangle order (0,0) (1,0) (1,1) (2,0) (2,1)
// (2,2) for the 3 x 3 blocks of y_k = (theta_k, phi_k, u1_k) and of the positions.
#pragma once

#include <array>
#include <cstddef>
#include <utility>
#include <vector>

#include "flatquad/core/state.hpp"
#include "flatquad/nlp/problem.hpp"
#include "flatquad/nlp/slot_table.hpp"
#include "flatquad/planning/full_collocation/full_collocation_model.hpp"

namespace flatquad::detail {

struct DefectSlots {
  std::vector<int> linear;         ///< n slots: columns X_(j, i), j = 0..n-1
  std::array<int, 3> nonlinear{};  ///< columns of df_i/dz_k (see build_full_collocation_slots)
  int horizon = -1;
};

struct FullCollocationSlots {
  nlp::Sparsity jacobian, hessian;
  std::vector<DefectSlots> defect;                ///< per defect row
  std::vector<std::array<int, 3>> lift;           ///< per lift row: over y_k
  std::vector<std::array<int, 3>> speed;          ///< per node (interior ones used)
  std::vector<std::array<int, 3>> speed_hessian;  ///< per node (interior ones used)
  std::vector<std::array<int, 3>> obstacle;       ///< per obstacle row: over the position
  std::vector<std::array<int, 6>> attitude;       ///< per node: the y_k block
  std::vector<std::array<int, 6>> position;       ///< per node carrying obstacle rows
  std::vector<std::array<int, 2>> torque;         ///< per node: (u2, u2), (u3, u3) (effort)
  std::vector<std::array<int, FullCollocationModel::kNodeSize>> horizon;  ///< per node: (T, z_k)
  std::vector<int> cross;  ///< derivative cost: y_i y_j blocks, cross_index(i, j, a, b)
  std::vector<std::vector<int>> site_jacobian;  ///< 3 n per site: (node, axis)
  std::vector<int> position_pair;               ///< (3n)^2, lower triangle used
  int horizon_horizon = -1;

  int n = 0;
  int cross_index(int i, int j, int a, int b) const { return ((i * n + j) * 3 + a) * 3 + b; }
};

inline FullCollocationSlots build_full_collocation_slots(const FullCollocationModel& m) {
  using namespace state_index;
  using Model = FullCollocationModel;
  constexpr int kStates = Model::kStates, kInputs = Model::kInputs;
  const int n = m.num_nodes();
  const bool free_horizon = m.free_horizon();
  const PlanningProblem& problem = m.planning_problem();
  FullCollocationSlots s;
  s.n = n;
  nlp::SlotTable J(m.row_count(), m.variable_count());
  nlp::SlotTable H(m.variable_count(), m.variable_count(), true);
  const int T_index = m.horizon_variable();
  s.defect.assign(static_cast<std::size_t>(m.num_defect_rows()), DefectSlots{});
  // Columns of df_i/dz_k in the order used by jacobian(): accelerations over y_k, the others
  // over their single variable.
  for (int k = 0; k < n; ++k) {
    for (int i = 0; i < kStates; ++i) {
      const int row = kStates * k + i;
      DefectSlots& d = s.defect[static_cast<std::size_t>(row)];
      d.linear.resize(static_cast<std::size_t>(n));
      for (int j = 0; j < n; ++j)
        d.linear[static_cast<std::size_t>(j)] = J.slot(row, Model::state_variable(j, i));
      switch (i) {
        case kX:
          d.nonlinear[0] = J.slot(row, Model::state_variable(k, kVx));
          break;
        case kY:
          d.nonlinear[0] = J.slot(row, Model::state_variable(k, kVy));
          break;
        case kZ:
          d.nonlinear[0] = J.slot(row, Model::state_variable(k, kVz));
          break;
        case kTheta:
          d.nonlinear[0] = J.slot(row, Model::state_variable(k, kThetaDot));
          break;
        case kPhi:
          d.nonlinear[0] = J.slot(row, Model::state_variable(k, kPhiDot));
          break;
        case kThetaDot:
          d.nonlinear[0] = J.slot(row, Model::input_variable(k, 1));
          break;
        case kPhiDot:
          d.nonlinear[0] = J.slot(row, Model::input_variable(k, 2));
          break;
        default:  // kVx, kVy, kVz: (theta, phi, u1); x'' and y'' do not all depend on theta,
                  // but a structural zero costs nothing and keeps the code uniform.
          for (int v = 0; v < 3; ++v) {
            d.nonlinear[static_cast<std::size_t>(v)] = J.slot(row, Model::attitude_variable(k, v));
          }
      }
      if (free_horizon) d.horizon = J.slot(row, T_index);
    }
  }
  int row = m.num_defect_rows();
  for (int k : m.lift_nodes()) {
    std::array<int, 3> slots{};
    for (int v = 0; v < 3; ++v) {
      slots[static_cast<std::size_t>(v)] = J.slot(row, Model::attitude_variable(k, v));
    }
    s.lift.push_back(slots);
    ++row;
  }
  s.speed.assign(static_cast<std::size_t>(n), {});
  if (m.has_speed_bound()) {
    for (int k = 1; k < n - 1; ++k, ++row) {
      auto& v = s.speed[static_cast<std::size_t>(k)];
      v[0] = J.slot(row, Model::state_variable(k, kVx));
      v[1] = J.slot(row, Model::state_variable(k, kVy));
      v[2] = J.slot(row, Model::state_variable(k, kVz));
    }
  }
  std::vector<bool> obstacle_node(static_cast<std::size_t>(n), false);
  for (const auto& [o, k] : m.obstacle_rows()) {
    (void)o;
    obstacle_node[static_cast<std::size_t>(k)] = true;
    s.obstacle.push_back({J.slot(row, Model::state_variable(k, kX)),
                          J.slot(row, Model::state_variable(k, kY)),
                          J.slot(row, Model::state_variable(k, kZ))});
    ++row;
  }
  s.site_jacobian.assign(m.sites().size(), {});
  for (std::size_t i = 0; i < m.sites().size(); ++i, ++row) {
    std::vector<int>& slots = s.site_jacobian[i];
    for (int k = 0; k < n; ++k) {
      for (int a = 0; a < 3; ++a) slots.push_back(J.slot(row, Model::position_variable(k, a)));
    }
  }
  s.jacobian = J.release();

  // Hessian (lower triangle). Dual2 lower-triangle order: (0,0) (1,0) (1,1) (2,0) (2,1) (2,2).
  const std::array<std::pair<int, int>, 6> tri{{{0, 0}, {1, 0}, {1, 1}, {2, 0}, {2, 1}, {2, 2}}};
  s.attitude.assign(static_cast<std::size_t>(n), {});
  s.position.assign(static_cast<std::size_t>(n), {});
  s.speed_hessian.assign(static_cast<std::size_t>(n), {});
  s.torque.assign(static_cast<std::size_t>(n), {});
  s.horizon.assign(static_cast<std::size_t>(n), {});
  const std::array<int, 3> position_components{kX, kY, kZ};
  for (int k = 0; k < n; ++k) {
    for (std::size_t e = 0; e < 6; ++e) {
      s.attitude[static_cast<std::size_t>(k)][e] = H.slot(
          Model::attitude_variable(k, tri[e].first), Model::attitude_variable(k, tri[e].second));
    }
    if (obstacle_node[static_cast<std::size_t>(k)]) {
      for (std::size_t e = 0; e < 6; ++e) {
        s.position[static_cast<std::size_t>(k)][e] = H.slot(
            Model::state_variable(k, position_components[static_cast<std::size_t>(tri[e].first)]),
            Model::state_variable(k, position_components[static_cast<std::size_t>(tri[e].second)]));
      }
    }
    if (k > 0 && k < n - 1 && m.has_speed_bound()) {
      auto& v = s.speed_hessian[static_cast<std::size_t>(k)];
      v[0] = H.slot(Model::state_variable(k, kVx), Model::state_variable(k, kVx));
      v[1] = H.slot(Model::state_variable(k, kVy), Model::state_variable(k, kVy));
      v[2] = H.slot(Model::state_variable(k, kVz), Model::state_variable(k, kVz));
    }
    if (problem.cost.kind == CostKind::kMinEffort) {
      s.torque[static_cast<std::size_t>(k)][0] =
          H.slot(Model::input_variable(k, 1), Model::input_variable(k, 1));
      s.torque[static_cast<std::size_t>(k)][1] =
          H.slot(Model::input_variable(k, 2), Model::input_variable(k, 2));
    }
    if (free_horizon) {
      auto& ts = s.horizon[static_cast<std::size_t>(k)];
      ts.fill(-1);
      for (int c : {kVx, kVy, kVz, kTheta, kThetaDot, kPhi, kPhiDot}) {
        ts[static_cast<std::size_t>(c)] = H.slot(T_index, Model::state_variable(k, c));
      }
      for (int i = 0; i < kInputs; ++i) {
        ts[static_cast<std::size_t>(kStates + i)] = H.slot(T_index, Model::input_variable(k, i));
      }
    }
  }
  if (problem.cost.kind == CostKind::kMinDerivative) {
    if (problem.cost.derivative_order > 2) {
      s.cross.assign(static_cast<std::size_t>(n * n * 9), -1);
      for (int i = 1; i < n; ++i) {
        for (int j = 0; j < i; ++j) {
          for (int a = 0; a < 3; ++a) {
            for (int b = 0; b < 3; ++b) {
              s.cross[static_cast<std::size_t>(s.cross_index(i, j, a, b))] =
                  H.slot(Model::attitude_variable(i, a), Model::attitude_variable(j, b));
            }
          }
        }
      }
    }
    if (free_horizon) s.horizon_horizon = H.slot(T_index, T_index);
  }
  bool obstacle_sites = false;
  for (const FullCollocationSite& site : m.sites()) obstacle_sites |= site.obstacle >= 0;
  if (obstacle_sites) {
    // p = 3 k + a indexes the positions; positions of later nodes have larger global indices,
    // and within a node x < y < z, so p >= q gives the lower triangle.
    s.position_pair.assign(static_cast<std::size_t>(9 * n * n), -1);
    for (int p = 0; p < 3 * n; ++p) {
      for (int q = 0; q <= p; ++q) {
        s.position_pair[static_cast<std::size_t>(p * 3 * n + q)] =
            H.slot(Model::position_variable(p / 3, p % 3), Model::position_variable(q / 3, q % 3));
      }
    }
  }
  s.hessian = H.release();
  return s;
}

}  // namespace flatquad::detail
