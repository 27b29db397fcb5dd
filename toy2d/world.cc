#include "toy2d/world.h"

#include <box2d/box2d.h>

#include <stdexcept>

namespace assistopt::toy2d {

namespace {

class TouchListener final : public b2ContactListener {
 public:
  void BeginContact(b2Contact* /*contact*/) override {
    ++touching_;
    ++begins_;
  }
  void EndContact(b2Contact* /*contact*/) override { --touching_; }
  int touching_ = 0;
  int begins_ = 0;
};

}  // namespace

struct ContactWorld::Impl {
  b2World world{b2Vec2(0.0f, 0.0f)};
  TouchListener listener;
  b2Body* agent = nullptr;
  b2Body* obstacle = nullptr;
};

ContactWorld::ContactWorld(double agent_radius, double obstacle_radius)
    : impl_(std::make_unique<Impl>()) {
  if (!(agent_radius > 0.0) || !(obstacle_radius > 0.0)) {
    throw std::invalid_argument("toy2d::ContactWorld: radii must be positive");
  }
  impl_->world.SetContactListener(&impl_->listener);
  impl_->world.SetAllowSleeping(false);
  auto make = [&](b2BodyType type, double radius) {
    b2BodyDef def;
    def.type = type;
    def.allowSleep = false;
    def.fixedRotation = true;
    def.gravityScale = 0.0f;
    b2Body* body = impl_->world.CreateBody(&def);
    b2CircleShape shape;
    shape.m_radius = static_cast<float>(radius * kMetersPerUnit);
    b2FixtureDef fixture;
    fixture.shape = &shape;
    fixture.isSensor = true;
    fixture.density = 1.0f;
    body->CreateFixture(&fixture);
    return body;
  };
  impl_->agent = make(b2_dynamicBody, agent_radius);
  impl_->obstacle = make(b2_kinematicBody, obstacle_radius);
}

ContactWorld::~ContactWorld() = default;

bool ContactWorld::Place(const Eigen::Vector2d& agent, const Eigen::Vector2d& obstacle) {
  auto to_world = [](const Eigen::Vector2d& p) {
    return b2Vec2(static_cast<float>(p.x() * kMetersPerUnit),
                  static_cast<float>(p.y() * kMetersPerUnit));
  };
  impl_->agent->SetTransform(to_world(agent), 0.0f);
  impl_->obstacle->SetTransform(to_world(obstacle), 0.0f);
  // dt = 0: finds new proxy pairs (SetTransform flags them) and runs the narrow
  // phase on the positions just set; Solve() is skipped, nothing is integrated.
  impl_->world.Step(0.0f, 1, 1);
  return touching();
}

bool ContactWorld::touching() const { return impl_->listener.touching_ > 0; }
int ContactWorld::begin_contacts() const { return impl_->listener.begins_; }

}  // namespace assistopt::toy2d
