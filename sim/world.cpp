#include "sim/world.h"

#include <box2d/box2d.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/error.h"

namespace clasp::sim {
namespace {

constexpr float kUnitsPerMetre = 100.0f;  // 1 Box2D unit = 1 cm (see header)
constexpr float kGravity = 981.0f;        // cm/s^2, for the table friction forces
constexpr double kControlDt = 1.0 / kControlHz;
constexpr float kEffectorMass = 0.1f;     // kg (LT's suction cylinder)
constexpr float kEffectorFriction = 1.0f;
constexpr int kMaxLayoutAttempts = 1000;

b2Vec2 to_b2(Vec2 p) {
  return {static_cast<float>(p.x) * kUnitsPerMetre, static_cast<float>(p.y) * kUnitsPerMetre};
}
Vec2 from_b2(const b2Vec2& p) { return {p.x / kUnitsPerMetre, p.y / kUnitsPerMetre}; }
double wrap_angle(double a) { return std::remainder(a, 2 * std::numbers::pi); }
bool finite(Vec2 p) { return std::isfinite(p.x) && std::isfinite(p.y); }

// Gives a body exactly `mass` kg keeping its fixtures' centroid and shape of inertia.
void set_mass(b2Body* body, float mass) {
  b2MassData md;
  body->GetMassData(&md);
  const float scale = mass / md.mass;
  const float ic = md.I - md.mass * b2Dot(md.center, md.center);  // about the centroid
  md.I = ic * scale + mass * b2Dot(md.center, md.center);
  md.mass = mass;
  body->SetMassData(&md);
}

// Coulomb friction against the table: a friction joint to the static ground body whose force
// limit is mu * m * g and torque limit that force times the radius of gyration.
void add_table_friction(b2World* world, b2Body* ground, b2Body* body, float mu) {
  b2MassData md;
  body->GetMassData(&md);
  const float ic = md.I - md.mass * b2Dot(md.center, md.center);
  b2FrictionJointDef fj;
  fj.Initialize(ground, body, body->GetWorldCenter());
  fj.collideConnected = true;  // render.md gotcha 3
  fj.maxForce = mu * md.mass * kGravity;
  fj.maxTorque = mu * md.mass * kGravity * std::sqrt(ic / md.mass);
  world->CreateJoint(&fj);
}

}  // namespace

Vec2 clip_to_workspace(Vec2 p) {
  return {std::clamp(p.x, kWorkspaceXMin, kWorkspaceXMax),
          std::clamp(p.y, kWorkspaceYMin, kWorkspaceYMax)};
}

World::World(WorldConfig config) : config_(config) {
  CLASP_CHECK(config_.substeps >= 1 && config_.substeps <= 1000, "World: substeps must be in [1, 1000], got ",
              config_.substeps);
  CLASP_CHECK(config_.velocity_iterations >= 1 && config_.position_iterations >= 1,
              "World: solver iterations must be >= 1");
  CLASP_CHECK(config_.placement_tries >= 1, "World: placement_tries must be >= 1");
  build();
}

World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

void World::build() {
  world_ = std::make_unique<b2World>(b2Vec2(0.0f, 0.0f));  // top-down: no gravity in the plane
  world_->SetAllowSleeping(true);
  // A kinematic pusher would trigger TOI against every block each step (render.md gotcha 5); at
  // <= 1 m/s a 10 ms substep moves <= 1 cm, under half a block, so tunnelling cannot happen.
  world_->SetContinuousPhysics(false);

  b2BodyDef gd;
  ground_ = world_->CreateBody(&gd);

  for (int i = 0; i < kNumBlocks; ++i) {
    b2BodyDef bd;
    bd.type = b2_dynamicBody;
    bd.position = to_b2({0.375, 0.0});
    b2Body* body = world_->CreateBody(&bd);
    for (const ConvexPiece& piece : footprint(kBlocks[i].shape)) {
      b2Vec2 v[b2_maxPolygonVertices];
      CLASP_ASSERT(piece.size() >= 3 && piece.size() <= b2_maxPolygonVertices);
      for (size_t k = 0; k < piece.size(); ++k) v[k] = to_b2(piece[k]);
      b2PolygonShape shape;
      shape.Set(v, static_cast<int32>(piece.size()));
      b2FixtureDef fd;
      fd.shape = &shape;
      fd.density = 1.0f;
      fd.friction = static_cast<float>(kBlockFriction);
      fd.restitution = 0.0f;
      body->CreateFixture(&fd);
    }
    set_mass(body, static_cast<float>(kBlockMass));
    add_table_friction(world_.get(), ground_, body, static_cast<float>(kBlockFriction));
    blocks_[i] = body;
  }

  b2BodyDef ed;
  ed.type = config_.effector == EffectorMode::kKinematic ? b2_kinematicBody : b2_dynamicBody;
  ed.position = to_b2({0.375, 0.0});
  ed.fixedRotation = true;
  ed.bullet = false;
  effector_ = world_->CreateBody(&ed);
  b2CircleShape disc;
  disc.m_radius = static_cast<float>(kEffectorRadius) * kUnitsPerMetre;
  b2FixtureDef efd;
  efd.shape = &disc;
  efd.density = 1.0f;
  efd.friction = kEffectorFriction;
  effector_->CreateFixture(&efd);
  if (config_.effector == EffectorMode::kMotor) {
    set_mass(effector_, kEffectorMass);
    effector_->SetLinearDamping(0.0f);
    b2MotorJointDef md;
    md.Initialize(ground_, effector_);
    md.collideConnected = true;
    md.maxForce = 2.0e3f;  // kg cm/s^2 = 20 N: far above the 0.05 N a block's friction needs
    md.maxTorque = 0.0f;
    md.correctionFactor = 0.3f;
    motor_ = world_->CreateJoint(&md);
  }
  target_ = {0.375, 0.0};
  steps_ = 0;
}

bool World::placement_overlaps(int block, Vec2 p, double yaw, int placed) const {
  const b2Transform xa(to_b2(p), b2Rot(static_cast<float>(yaw)));
  for (int j = 0; j < placed; ++j) {
    const b2Body* other = blocks_[j];
    const b2Transform& xb = other->GetTransform();
    for (const b2Fixture* fa = blocks_[block]->GetFixtureList(); fa; fa = fa->GetNext())
      for (const b2Fixture* fb = other->GetFixtureList(); fb; fb = fb->GetNext())
        if (b2TestOverlap(fa->GetShape(), 0, fb->GetShape(), 0, xa, xb)) return true;
  }
  return false;
}

void World::reset(Rng& rng) {
  build();  // a fresh b2World: contact and broad-phase order must not depend on past episodes
  const double x0 = kWorkspaceXMin + kWorkspaceBuffer, x1 = kWorkspaceXMax - kWorkspaceBuffer;
  const double y0 = kWorkspaceYMin + kWorkspaceBuffer, y1 = kWorkspaceYMax - kWorkspaceBuffer;
  for (int attempt = 0; attempt < kMaxLayoutAttempts; ++attempt) {
    BoardState s;
    s.effector = {rng.uniform(x0, x1), rng.uniform(y0, y1)};
    s.effector_target = s.effector;
    bool ok = true;
    // Park everything far away first so overlap tests only see blocks placed in this attempt.
    for (int i = 0; i < kNumBlocks; ++i)
      blocks_[i]->SetTransform(b2Vec2(1000.0f + 100.0f * i, 1000.0f), 0.0f);
    for (int i = 0; i < kNumBlocks && ok; ++i) {
      bool placed = false;
      for (int t = 0; t < config_.placement_tries && !placed; ++t) {
        const Vec2 p{rng.uniform(x0, x1), rng.uniform(y0, y1)};
        const double yaw = rng.uniform(0.0, 2 * std::numbers::pi);
        if (std::hypot(p.x - s.effector.x, p.y - s.effector.y) <= config_.effector_clearance) continue;
        bool near = false;
        for (int j = 0; j < i && !near; ++j)
          near = std::hypot(p.x - s.blocks[j].position.x, p.y - s.blocks[j].position.y) <=
                 config_.block_spacing;
        if (near || placement_overlaps(i, p, yaw, i)) continue;
        s.blocks[i] = {p, wrap_angle(yaw)};
        blocks_[i]->SetTransform(to_b2(p), static_cast<float>(s.blocks[i].yaw));
        placed = true;
      }
      ok = placed;
    }
    if (!ok) continue;
    place(s);
    // Settle as LT does; footprints never overlap, so this only lets the solver come to rest.
    for (int k = 0; k < config_.substeps; ++k)
      world_->Step(static_cast<float>(kControlDt / config_.substeps), config_.velocity_iterations,
                   config_.position_iterations);
    // Restart from the settled poses in a fresh world, exactly as set_state would: replaying an
    // episode's actions from its first state then reproduces it bit for bit.
    const BoardState settled = state();
    build();
    place(settled);
    return;
  }
  CLASP_ASSERT(false, "World::reset: no valid layout in ", kMaxLayoutAttempts, " attempts");
}

void World::set_state(const BoardState& s) {
  for (int i = 0; i < kNumBlocks; ++i) {
    const BlockPose& b = s.blocks[i];
    CLASP_CHECK(finite(b.position) && std::isfinite(b.yaw), "World::set_state: block ", i,
                " pose is not finite");
  }
  CLASP_CHECK(finite(s.effector) && finite(s.effector_target),
              "World::set_state: effector is not finite");
  build();
  place(s);
}

void World::place(const BoardState& s) {
  for (int i = 0; i < kNumBlocks; ++i) {
    b2Body* body = blocks_[i];
    body->SetTransform(to_b2(s.blocks[i].position), static_cast<float>(s.blocks[i].yaw));
    body->SetLinearVelocity(b2Vec2_zero);
    body->SetAngularVelocity(0.0f);
    body->SetAwake(true);
  }
  effector_->SetTransform(to_b2(s.effector), 0.0f);
  effector_->SetLinearVelocity(b2Vec2_zero);
  target_ = clip_to_workspace(s.effector_target);
  if (motor_) static_cast<b2MotorJoint*>(motor_)->SetLinearOffset(to_b2(target_));
  steps_ = 0;
}

void World::substep_effector(int remaining) {
  const double dt = kControlDt / config_.substeps;
  if (config_.effector == EffectorMode::kKinematic) {
    // Constant velocity that lands exactly on the target at the end of the control step.
    const Vec2 p = from_b2(effector_->GetPosition());
    const double t = remaining * dt;
    const b2Vec2 v(static_cast<float>((target_.x - p.x) / t) * kUnitsPerMetre,
                   static_cast<float>((target_.y - p.y) / t) * kUnitsPerMetre);
    effector_->SetLinearVelocity(v);
  } else {
    static_cast<b2MotorJoint*>(motor_)->SetLinearOffset(to_b2(target_));
    effector_->SetAwake(true);
  }
}

void World::step(Vec2 action) {
  CLASP_CHECK(finite(action), "World::step: action (", action.x, ", ", action.y, ") is not finite");
  action.x = std::clamp(action.x, -kMaxActionPerAxis, kMaxActionPerAxis);
  action.y = std::clamp(action.y, -kMaxActionPerAxis, kMaxActionPerAxis);
  target_ = clip_to_workspace({target_.x + action.x, target_.y + action.y});
  const float dt = static_cast<float>(kControlDt / config_.substeps);
  for (int k = 0; k < config_.substeps; ++k) {
    substep_effector(config_.substeps - k);
    world_->Step(dt, config_.velocity_iterations, config_.position_iterations);
  }
  if (config_.effector == EffectorMode::kKinematic) effector_->SetLinearVelocity(b2Vec2_zero);
  ++steps_;
}

BoardState World::state() const {
  BoardState s;
  for (int i = 0; i < kNumBlocks; ++i) {
    s.blocks[i].position = from_b2(blocks_[i]->GetPosition());
    s.blocks[i].yaw = wrap_angle(blocks_[i]->GetAngle());
  }
  s.effector = from_b2(effector_->GetPosition());
  s.effector_target = target_;
  return s;
}

}  // namespace clasp::sim
