// The Box2D board: 8 dynamic blocks on a table with planar friction and a disc effector servoed to
// a commanded target. Box2D runs in centimetres (1 unit = 1 cm, because libbox2d 2.4.1 bakes a
// 5 mm linear slop for metre-scale scenes); everything in this API is metres in the board frame.
#pragma once

#include <memory>

#include "common/rng.h"
#include "sim/board.h"
#include "sim/state.h"

class b2World;
class b2Body;

namespace clasp::sim {

/// How the effector follows its target.
enum class EffectorMode : uint8_t {
  kKinematic,  // kinematic disc moved at the velocity that reaches the target by the step's end
  kMotor,      // dynamic disc pulled by a b2MotorJoint with finite force
};

struct WorldConfig {
  int substeps = 10;               // physics steps per 0.1 s control step (100 Hz)
  int velocity_iterations = 8;     // Box2D solver iterations
  int position_iterations = 3;
  EffectorMode effector = EffectorMode::kKinematic;
  double block_spacing = 0.0175;   // min centre distance between blocks at reset, m (LT)
  double effector_clearance = 0.06;  // min block-to-effector distance at reset, m (LT)
  int placement_tries = 20;        // per block, as LT; then the whole layout is resampled
};

/// One simulated board. Not thread-safe; make one per thread.
class World {
 public:
  explicit World(WorldConfig config = {});
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Samples a Language-Table layout: effector start and block poses in the buffered box, centres
  /// >= block_spacing apart with non-overlapping footprints, >= effector_clearance from the effector.
  void reset(Rng& rng);
  /// Places blocks and effector exactly as in `s` (velocities zero) in a freshly built Box2D world,
  /// so the outcome depends only on `s` and later actions; throws on non-finite values.
  void set_state(const BoardState& s);
  /// One 0.1 s control step: clips each axis of `action` (m) to +-0.1, adds it to the previous
  /// target, clips the target to the workspace and runs the substeps. NaN/Inf -> clasp::Error.
  void step(Vec2 action);
  /// Current snapshot (metres, yaw wrapped to (-pi, pi]).
  BoardState state() const;

  const WorldConfig& config() const { return config_; }
  /// Control steps taken since the last reset/set_state.
  int steps() const { return steps_; }

 private:
  void build();
  void place(const BoardState& s);
  void substep_effector(int remaining);
  bool placement_overlaps(int block, Vec2 p, double yaw, int placed) const;

  WorldConfig config_;
  std::unique_ptr<b2World> world_;
  b2Body* ground_ = nullptr;
  b2Body* effector_ = nullptr;
  b2Body* effector_anchor_ = nullptr;  // kMotor: the motor joint pulls towards this
  void* motor_ = nullptr;              // b2MotorJoint* in kMotor mode
  b2Body* blocks_[kNumBlocks] = {};
  Vec2 target_{};  // metres
  int steps_ = 0;
};

/// Clips a point to the workspace rectangle.
Vec2 clip_to_workspace(Vec2 p);

}  // namespace clasp::sim
