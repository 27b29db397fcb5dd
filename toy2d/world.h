// The Box2D side of the toy game: two circles (agent and obstacle) in one
// b2World, placed each step, and a contact listener that says whether they touch.
//
// The agent is a dynamic body and the obstacle a kinematic one (Box2D only makes
// contacts when at least one body is dynamic); both fixtures are sensors, so a
// touch is reported (b2ContactListener::BeginContact, b2Contact::IsTouching) but
// never pushes anything. Positions are in arena units; the world is scaled by
// kMetersPerUnit so that speeds stay far below Box2D's per-step translation cap.
#pragma once

#include <Eigen/Core>
#include <memory>

namespace assistopt::toy2d {

class ContactWorld {
 public:
  // Radii in arena units; both must be positive (throws std::invalid_argument).
  ContactWorld(double agent_radius, double obstacle_radius);
  ~ContactWorld();
  ContactWorld(const ContactWorld&) = delete;
  ContactWorld& operator=(const ContactWorld&) = delete;

  // Moves both bodies to the given centres (arena units) and lets Box2D update
  // its contacts (a b2World::Step with dt = 0: broad phase + narrow phase, no
  // integration). Returns true when the two circles touch after the move.
  bool Place(const Eigen::Vector2d& agent, const Eigen::Vector2d& obstacle);

  // Whether the circles touched at the last Place().
  bool touching() const;
  // Number of BeginContact events since construction (a new touch = one event).
  int begin_contacts() const;

  static constexpr double kMetersPerUnit = 0.1;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace assistopt::toy2d
