// The scripted oracle: Language-Table's push geometry (approach a pre-block point behind the block,
// then push from 1 cm behind its centre) with grid-A* paths around the other blocks, for both the
// pushed block and the effector's approach. Reads the privileged state, like LT's oracle.
// When another block sits on the pre-block point (typically the one a separate-blocks task moves
// away from), the push direction is turned by up to 75 degrees so the effector never wedges
// itself between two blocks and drags both along.
#pragma once

#include "sim/planner.h"
#include "sim/tasks.h"

namespace clasp::sim {

struct DemonstratorConfig {
  double max_step = kOracleMaxStep;  // m per control step while pushing (LT 0.035)
  double approach_step = 0.03;       // m per step towards the pre-block point (LT 0.030)
  double pre_block = 0.05;           // pre-block point: block - pre_block * d
  double push_offset = 0.01;         // push point: block - push_offset * d
  double reach = 0.01;               // pre-block point reached within this, m
  double block_clearance = 0.045;    // other blocks as discs of this radius for the block path
  double effector_clearance = 0.04;  // blocks as discs of this radius for the effector path
  double realign_angle = 0.5;        // rad: re-approach when the push direction drifts past this
  double grid = 0.01;                // planning grid, m
  double pre_block_free = 0.036;     // the pre-block point counts as blocked this close to another block
};

/// Closed-loop oracle for one task; call act() once per control step.
class Demonstrator {
 public:
  explicit Demonstrator(Task task, DemonstratorConfig config = {});
  /// The next action (a delta of the effector target, |a| <= max_step) for state `s`.
  Vec2 act(const BoardState& s);
  const Task& task() const { return task_; }

 private:
  Vec2 block_direction(const BoardState& s, Vec2 goal) const;
  Vec2 effector_waypoint(const BoardState& s, Vec2 from, Vec2 to) const;
  double choose_rotation(const BoardState& s, Vec2 block, Vec2 d) const;

  Task task_;
  DemonstratorConfig config_;
  bool pushing_ = false;
  double rotation_ = 0.0;  // rad: push direction turned away from the path when the spot behind is taken
};

/// Runs the demonstrator on `world` (already holding the task's start state) until success plus
/// `extra_steps` idle steps, or `max_steps`. Appends T actions and T+1 states; returns success.
bool run_demonstration(class World& world, const Task& task, int max_steps, int extra_steps,
                       std::vector<BoardState>& states, std::vector<Vec2>& actions,
                       DemonstratorConfig config = {});

}  // namespace clasp::sim
