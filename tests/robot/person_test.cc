// Tests of the simulated person (robot/sim/person.h) and the task outcome
// (robot/sim/outcome.h): each rule in isolation on scripted PersonView sequences at the
// person's 10 Hz: it fires when it should, not otherwise, lets go when the situation is
// resolved, and its wrench never exceeds the bound.
#include "robot/sim/person.h"

#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <vector>

#include "robot/sim/dish_surface.h"
#include "robot/sim/dishes.h"
#include "robot/sim/outcome.h"

namespace assistopt::robot::sim {
namespace {

constexpr int kR = static_cast<int>(Arm::kRight), kL = static_cast<int>(Arm::kLeft);

// A dish under the spout, tilted by `tilt` about x, hands at plausible places.
PersonView View(double t, WashPhase phase, double tilt = 0.0) {
  PersonView v;
  v.time = t;
  v.phase = phase;
  v.faucet_on = phase == WashPhase::kRinse;
  v.water_time = v.faucet_on ? t : 0;
  v.dish_rotation = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()).toRotationMatrix();
  v.dish_center = Eigen::Vector3d(0.62, -0.08, 0.89);
  v.spout = Eigen::Vector3d(0.62, -0.08, 1.06);
  v.tool[kR].translation() = Eigen::Vector3d(0.52, -0.08, 0.89);
  v.tool[kR].linear() = v.dish_rotation;
  v.tool[kL].translation() = Eigen::Vector3d(0.62, -0.05, 0.95);
  v.dry.share = 0.0;
  return v;
}

// Runs the person from t0 to t1 at 10 Hz on views made by `make`; checks the bound of the
// wrench on both hands (tool held 0.5 m off the target and moving fast, the worst case)
// and returns the times at which a hold was active.
std::vector<double> Watch(SimulatedPerson* person, double t0, double t1,
                          const std::function<PersonView(double)>& make) {
  const PersonOptions o;
  std::vector<double> active;
  for (double t = t0; t < t1 - 1e-9; t += 0.1) {
    const PersonView v = make(t);
    person->Update(v);
    if (person->holding()) active.push_back(t);
    for (int a = 0; a < 2; ++a) {
      for (const double off : {0.0, 0.5}) {
        Eigen::Isometry3d tool = v.tool[a];
        tool.translation().x() += off;
        tool.linear() = Eigen::AngleAxisd(off * 3, Eigen::Vector3d::UnitY()) * tool.linear();
        const Wrench w =
            person->Guide(static_cast<Arm>(a), t + 0.05, tool, Eigen::Vector3d(2 * off, 0, 0),
                          Eigen::Vector3d(0, 4 * off, 0));
        EXPECT_LE(w.force.norm(), o.max_force + 1e-9) << "t = " << t;
        EXPECT_LE(w.moment.norm(), o.max_moment + 1e-9) << "t = " << t;
      }
    }
  }
  return active;
}

// Reasons of the events logged so far.
std::vector<std::string> Reasons(const SimulatedPerson& p) {
  std::vector<std::string> r;
  for (const AssistEvent& e : p.events()) r.push_back(e.reason);
  return r;
}

TEST(PersonSplash, FiresOnSplashLevelsTheDishAndLetsGoWhenItStops) {
  SimulatedPerson person{PersonOptions{}};
  const double tilt = 0.4;
  // 2 s of little splash, then 2 s of heavy splash, then none.
  auto make = [&](double t) {
    PersonView v = View(t, WashPhase::kRinse, tilt);
    v.recent_splash = (t >= 2.0 && t < 4.0) ? 0.3 : 0.02;
    return v;
  };
  std::vector<double> active = Watch(&person, 0, 2.0, make);
  EXPECT_TRUE(active.empty());
  active = Watch(&person, 2.0, 8.0, make);
  ASSERT_FALSE(active.empty());
  EXPECT_NEAR(active.front(), 2.0, 1e-9);
  EXPECT_LT(active.back(), 4.6);  // let go soon after the splash stopped (plus release ramp)
  ASSERT_EQ(Reasons(person), std::vector<std::string>{"splash"});
  const AssistEvent& e = person.events()[0];
  EXPECT_EQ(e.arm, Arm::kRight);
  EXPECT_LE(e.end, 4.6);
  EXPECT_TRUE(person.Active(3.0, 3.5));
  EXPECT_FALSE(person.Active(5.0, 8.0));
  // While holding, the moment turns the dish back to level: against the tilt about x.
  SimulatedPerson again{PersonOptions{}};
  Watch(&again, 2.0, 2.5, make);
  const PersonView v = make(2.4);
  const Wrench w = again.Guide(Arm::kRight, 2.45, v.tool[kR], Eigen::Vector3d(0.3, 0, 0),
                               Eigen::Vector3d::Zero());
  EXPECT_LT(w.moment.x(), -1.0);
  EXPECT_LT(w.force.x(), -5.0);  // and it brakes the sway
  EXPECT_NEAR(
      again.Guide(Arm::kLeft, 2.45, v.tool[kL], Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero())
          .force.norm(),
      0.0, 1e-12);
}

TEST(PersonSplash, DoesNotFireWithoutWaterOrWhileScrubbing) {
  SimulatedPerson person{PersonOptions{}};
  Watch(&person, 0, 5, [](double t) {
    PersonView v = View(t, WashPhase::kRinse, 0.4);
    v.faucet_on = false;
    v.recent_splash = 0.5;
    return v;
  });
  Watch(&person, 5, 10, [](double t) {
    PersonView v = View(t, WashPhase::kScrub);
    v.recent_splash = 0.5;
    return v;
  });
  EXPECT_TRUE(person.events().empty());
}

TEST(PersonSplash, GivesUpAtTheTimeout) {
  const PersonOptions o;
  SimulatedPerson person{o};
  const auto active = Watch(&person, 0, 10, [](double t) {
    PersonView v = View(t, WashPhase::kRinse, 0.4);
    v.recent_splash = 0.5;
    return v;
  });
  ASSERT_GE(person.events().size(), 2u);  // timeout, cooldown, takes hold again
  const AssistEvent& e = person.events()[0];
  EXPECT_NEAR(e.end - e.begin, o.timeout + o.release, 1e-9);
  EXPECT_GE(person.events()[1].begin, e.end + o.cooldown - 1e-9);
}

TEST(DryRegion, FindsTheLargestDryRegionOfAHalfRinsedPlate) {
  const DishSpec& dish = FindDish("round_plate");
  DishSurface surface(dish, SurfaceOptions{}, 1);
  EXPECT_NEAR(LargestDryRegion(surface).share, 1.0, 1e-12);
  // Wet the x < 0 half (the gripper's side), as a rinse that never reached the far half.
  for (int i = 0; i < surface.grid(); ++i) {
    for (int j = 0; j < surface.grid(); ++j) {
      const Eigen::Vector2d c = surface.CellCenter(i, j);
      if (surface.InOutline(i, j) && c.x() < -0.02) surface.Wet(c, Eigen::Vector2d::Zero());
    }
  }
  const DryRegion dry = LargestDryRegion(surface);
  EXPECT_GT(surface.Coverage(), 0.35);
  EXPECT_LT(surface.Coverage(), 0.65);
  EXPECT_GT(dry.share, 0.3);
  EXPECT_NEAR(dry.share, 1.0 - surface.Coverage(), 0.02);  // one connected dry half
  EXPECT_GT(dry.center.x(), 0.04);
  EXPECT_NEAR(dry.center.y(), 0.0, 0.01);
}

TEST(PersonUnrinsed, FiresOnALargeDryRegionRelativeToTheWaterTimeAndPullsItUnderTheStream) {
  const PersonOptions o;
  // 40 % of the plate dry: too early to judge at 5 s; within the allowance
  // 1 - t / unrinsed_full_time until 12 s; unrinsed after that.
  SimulatedPerson person{o};
  double dry_share = 0.4;
  auto make = [&](double t) {
    PersonView v = View(t, WashPhase::kRinse);
    v.dry.share = dry_share;
    v.dry.center = Eigen::Vector2d(0.08, 0.0);  // far side, +x of the dish
    v.coverage = 1 - dry_share;
    return v;
  };
  EXPECT_TRUE(Watch(&person, 0, 11.9, make).empty());
  const auto active = Watch(&person, 11.9, 13.0, make);
  ASSERT_FALSE(active.empty());
  EXPECT_NEAR(active.front(), 12.1, 0.11);
  EXPECT_EQ(Reasons(person), std::vector<std::string>{"unrinsed"});
  // The pull moves the dish's dry (+x) side towards the stream: -x, and tilts it down.
  const PersonView v = make(13.0);
  const Wrench w =
      person.Guide(Arm::kRight, 13.0, v.tool[kR], Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_LT(w.force.x(), -10.0);
  EXPECT_GT(w.moment.y(), 1.0);  // +y rotation takes the +x side down
  // Resolved once the dry region has halved: let go after min_hold.
  dry_share = 0.15;
  Watch(&person, 13.0, 16.0, make);
  EXPECT_FALSE(person.holding());
  EXPECT_LT(person.events()[0].end, 14.0);
}

TEST(PersonUnrinsed, AWellRinsedPlateIsLeftAlone) {
  SimulatedPerson person{PersonOptions{}};
  Watch(&person, 0, 40, [](double t) {
    PersonView v = View(t, WashPhase::kRinse);
    v.dry.share = 0.08;  // small dry spots only
    v.coverage = 0.9;
    return v;
  });
  EXPECT_TRUE(person.events().empty());
}

// A scrub view: the sponge `gap` above the surface, the command `commanded` above it.
PersonView Scrub(double t, double force, double gap, double commanded) {
  PersonView v = View(t, WashPhase::kScrub);
  v.sponge_force = force;
  v.sponge_gap = gap;
  v.commanded_gap = commanded;
  return v;
}

TEST(PersonTooHard, FiresAfterTooHardTimeLiftsHoldsThroughThePressAndLetsGoWhenTheRobotLifts) {
  const PersonOptions o;
  SimulatedPerson person{o};
  // A 0.1 s spike is not enough.
  Watch(&person, 0, 1, [](double t) { return Scrub(t, t > 0.45 && t < 0.55 ? 25 : 8, 0, -0.004); });
  EXPECT_TRUE(person.events().empty());
  double force = 25, commanded = -0.006;
  auto make = [&](double t) { return Scrub(t, force, -0.003, commanded); };
  const auto active = Watch(&person, 1, 2.5, make);
  ASSERT_FALSE(active.empty());
  EXPECT_NEAR(active.front(), 1.2, 0.11);  // too_hard_time
  EXPECT_EQ(Reasons(person), std::vector<std::string>{"too_hard"});
  EXPECT_EQ(person.events()[0].arm, Arm::kLeft);
  const PersonView v = make(2.5);
  const Wrench w =
      person.Guide(Arm::kLeft, 2.5, v.tool[kL], Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_GT(w.force.z(), 5.0);  // lifts along the dish normal
  EXPECT_LT(std::hypot(w.force.x(), w.force.y()), 1e-9);
  // The right pressure while the robot still commands its deep press: held on (letting
  // go would let it press too hard again), the lift easing as the force settles.
  force = 9;
  Watch(&person, 2.5, 3.5, make);
  EXPECT_TRUE(person.holding());
  // A shallow command above the surface but below lift_gap is still the press.
  commanded = 0.5 * o.lift_gap;
  Watch(&person, 3.5, 3.8, make);
  EXPECT_TRUE(person.holding());
  // The robot lifts: let go.
  commanded = 2 * o.lift_gap;
  Watch(&person, 3.8, 5, make);
  EXPECT_FALSE(person.holding());
  EXPECT_GT(person.events()[0].end, 3.8);
  EXPECT_LT(person.events()[0].end, 4.3);
}

TEST(PersonTooHard, LetsGoWhenTheSpongeIsNearlyOffTheDish) {
  const PersonOptions o;
  SimulatedPerson person{o};
  double force = 25;
  auto make = [&](double t) { return Scrub(t, force, -0.003, -0.006); };
  Watch(&person, 0, 1.5, make);
  ASSERT_TRUE(person.holding());
  force = 0.5 * o.force_low;  // lifted too far: over-corrected
  Watch(&person, 1.5, 3, make);
  EXPECT_FALSE(person.holding());
}

// Two presses of one scrub: the robot comes down (commanded 6 mm below the surface) at t0,
// the sponge reaches the dish 0.3 s later with `force`, and the robot lifts (commanded 3 cm
// above) at t0 + 2.
std::function<PersonView(double)> Press(double t0, double force) {
  return [t0, force](double t) {
    const bool pressing = t >= t0 && t < t0 + 2;
    const double gap = pressing ? std::max(-0.002, 0.03 * (1 - (t - t0) / 0.3)) : 0.03;
    return Scrub(t, pressing && t >= t0 + 0.3 ? force : 0.0, gap, pressing ? -0.006 : 0.03);
  };
}

TEST(PersonWary, AfterATooHardPressBracesAtEachLaterPressAtOnceAndHoldsItToTheLift) {
  for (const bool wary : {false, true}) {
    PersonOptions o;
    o.wary = wary;
    SimulatedPerson person{o};
    Watch(&person, 0, 3, Press(0, 25));  // too hard: the reactive rule
    ASSERT_EQ(Reasons(person), std::vector<std::string>{"too_hard"}) << wary;
    const double first = person.events()[0].begin;
    EXPECT_NEAR(first, 0.3 + o.too_hard_time, 0.11);
    ASSERT_FALSE(person.holding());
    // The next press is light (1.5 N, as a brace that works makes it): the reactive person
    // has nothing too hard to answer, the wary one takes hold as soon as the sponge nears the
    // dish (contact_gap), before any force, and keeps the hold while the force is low (the
    // reactive too_hard hold lets go there), then lets go at the lift.
    const auto active = Watch(&person, 3, 6, Press(3.5, 1.5));
    if (!wary) {
      EXPECT_EQ(person.events()[0].reason, "too_hard");
      for (size_t i = 1; i < person.events().size(); ++i)
        EXPECT_NE(person.events()[i].reason, "too_hard");
      continue;
    }
    ASSERT_EQ(Reasons(person), (std::vector<std::string>{"too_hard", "too_hard"}));
    const double brace = person.events()[1].begin;
    EXPECT_GT(brace, 3.5 - 1e-9);
    EXPECT_LT(brace, 3.5 + 0.3);  // while the sponge is still coming down
    {
      // It braces as hard as its last correction ended (there a lift), before any force.
      SimulatedPerson again{o};
      Watch(&again, 0, 3, Press(0, 25));
      Watch(&again, 3, brace + 0.05, Press(3.5, 1.5));
      ASSERT_TRUE(again.holding());
      const PersonView at = Press(3.5, 1.5)(brace);
      EXPECT_GT(again
                    .Guide(Arm::kLeft, brace + o.onset, at.tool[kL], Eigen::Vector3d::Zero(),
                           Eigen::Vector3d::Zero())
                    .force.z(),
                5.0);
    }
    EXPECT_GT(active.back(), 5.4);  // held through the press, force 0 or 1.5 N
    EXPECT_GT(person.events()[1].end, 5.5);
    EXPECT_LT(person.events()[1].end, 5.5 + 2 * o.release + 0.11);  // let go at the lift
    // The brace lifts (towards the force target) like the too_hard hold.
    const PersonView v = Press(3.5, 25)(4.5);
    SimulatedPerson lifted{o};
    Watch(&lifted, 0, 3, Press(0, 25));
    Watch(&lifted, 3, 4.5, Press(3.5, 25));
    ASSERT_TRUE(lifted.holding());
    EXPECT_GT(
        lifted.Guide(Arm::kLeft, 4.5, v.tool[kL], Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero())
            .force.z(),
        1.0);
    // No brace while the robot hovers or before any mistake.
    SimulatedPerson fresh{o};
    EXPECT_TRUE(Watch(&fresh, 0, 3, Press(0, 9)).empty());
  }
}

TEST(PersonWary, AfterATooLightPressPressesDownAtEachLaterPress) {
  PersonOptions o;
  o.wary = true;
  SimulatedPerson person{o};
  Watch(&person, 0, 3, Press(0, 0.5));  // too light
  ASSERT_EQ(Reasons(person), std::vector<std::string>{"too_light"});
  EXPECT_NEAR(person.events()[0].begin, o.press_settle + o.too_light_time, 0.11);
  Watch(&person, 3, 4.0, Press(3.5, 0.5));
  ASSERT_EQ(Reasons(person), (std::vector<std::string>{"too_light", "too_light"}));
  EXPECT_LT(person.events()[1].begin, 3.5 + 0.3);  // no settle, no too_light_time
  const PersonView v = Press(3.5, 0.5)(4.0);
  EXPECT_LT(
      person.Guide(Arm::kLeft, 4.0, v.tool[kL], Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero())
          .force.z(),
      -1.0);  // onto the dish
  // A too-light brace that becomes too hard is let go, as the reactive hold is.
  Watch(&person, 4.0, 5.3, Press(3.5, 25));
  EXPECT_FALSE(person.holding() && person.hold_reason() == "too_light");
}

TEST(PersonOptions, RefusesALiftGapBelowThePressIntent) {
  PersonOptions o;
  o.lift_gap = 0.5 * o.press_intent;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("lift_gap"), std::string::npos) << error;
}

TEST(PersonTooLight, DoesNotFireWhileTheRobotHovers) {
  SimulatedPerson person{PersonOptions{}};
  // The old rule's trap: the commanded hover is 3 cm; the sponge hovers at 3 cm and below
  // on the way down, force 0: none of this is meant to press.
  Watch(&person, 0, 10, [](double t) { return Scrub(t, 0, 0.03 - 0.002 * std::fmod(t, 2), 0.03); });
  // Near contact while moving on (the command leaves the surface): no either.
  Watch(&person, 10, 15, [](double t) { return Scrub(t, 0.5, 0.005, 0.02); });
  EXPECT_TRUE(person.events().empty());
}

TEST(PersonTooLight, WithASettleTimeWaitsForTheArmToComeDownBeforeJudgingThePress) {
  // The press is commanded at t = 0 and the soft arm brings the sponge from the 3 cm hover
  // down to the dish over 0.6 s (no force on the way): the immediate rule fired at
  // too_light_time, in the air; with press_settle the person judges the press that came.
  auto descent = [](double force_after) {
    return [force_after](double t) {
      const double gap = std::max(0.0, 0.03 * (1 - t / 0.6));
      return Scrub(t, t < 0.6 ? 0.0 : force_after, gap, -0.006);
    };
  };
  PersonOptions immediate;
  immediate.press_settle = 0;  // the rule before 2026-12-18
  SimulatedPerson fires{immediate};
  const auto early = Watch(&fires, 0, 1.5, descent(6.0));
  ASSERT_FALSE(early.empty());
  EXPECT_LT(early.front(), 0.6);  // before the sponge touched
  PersonOptions o;
  o.press_settle = 0.6;
  SimulatedPerson waits{o};
  EXPECT_TRUE(Watch(&waits, 0, 2, descent(6.0)).empty());  // a good press: no help
  SimulatedPerson judges{o};
  const auto late = Watch(&judges, 0, 2, descent(0.5));  // a light one: helped
  ASSERT_FALSE(late.empty());
  EXPECT_NEAR(late.front(), o.press_settle + o.too_light_time, 0.11);
  EXPECT_EQ(Reasons(judges), std::vector<std::string>{"too_light"});
  o.press_settle = -0.1;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("press_settle"), std::string::npos) << error;
}

TEST(PersonTooLight, FiresWhenMeantToPressButLightPressesDownAndLetsGo) {
  const PersonOptions o;  // the settled judgement (default): too light after settle + 0.3 s
  SimulatedPerson person{o};
  double force = 0.5, commanded = -0.004;
  auto make = [&](double t) {
    PersonView v = Scrub(t, force, 0.004, commanded);
    v.has_dirt = true;
    v.dirt_center = Eigen::Vector2d(0.0, 0.06);  // 3 cm to +y of the sponge (dish axes = world)
    return v;
  };
  const auto active = Watch(&person, 0, 2, make);
  ASSERT_FALSE(active.empty());
  EXPECT_NEAR(active.front(), o.press_settle + o.too_light_time, 0.11);
  EXPECT_EQ(Reasons(person), std::vector<std::string>{"too_light"});
  const PersonView v = make(2);
  const Wrench w =
      person.Guide(Arm::kLeft, 2, v.tool[kL], Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_LT(w.force.z(), -2.0);  // onto the dish
  EXPECT_GT(w.force.y(), 1.0);   // towards the dirt
  // Back in the band the person keeps pressing through the press...
  force = 6;
  Watch(&person, 2, 2.5, make);
  EXPECT_TRUE(person.holding());
  // ...and lets go when the robot lifts the sponge.
  commanded = 0.03;
  Watch(&person, 2.5, 4, make);
  EXPECT_FALSE(person.holding());
}

TEST(PersonTooLight, PressesHarderTheLongerItStaysLightWhereverTheHandHasMoved) {
  // The hold is taken with the sponge 2 cm above the dish (contact_gap) and the robot
  // then lowers it by itself: the push along the normal must still grow with the force
  // error (an integral of it) up to the hand's bound, not be spent on the descent.
  const PersonOptions o;
  SimulatedPerson person{o};
  auto make = [&](double t) {
    PersonView v = Scrub(t, 0.0, std::max(0.0, 0.02 - 0.02 * t), -0.004);
    v.tool[kL].translation().z() -= std::min(0.02, 0.02 * t);  // the robot's own descent
    return v;
  };
  Watch(&person, 0, 2.0, make);
  ASSERT_TRUE(person.holding());
  const PersonView v = make(2.0);
  const Wrench w =
      person.Guide(Arm::kLeft, 2.0, v.tool[kL], Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_LT(w.force.z(), -0.8 * o.max_force);
}

TEST(PersonTooLight, JudgesThePressNotEachContactOfASpongeSlidingOverAThinDish) {
  // Light for 0.3 s, then a 0.1 s touch in the band, again and again (a sponge sliding
  // over a fork's tines): mostly light, so the person steps in.
  PersonOptions o;
  o.too_light_time = 0.45;
  SimulatedPerson flicker{o};
  const auto active = Watch(&flicker, 0, 3, [](double t) {
    return Scrub(t, std::fmod(t + 1e-6, 0.4) < 0.3 ? 0.5 : 4.0, 0.002, -0.004);
  });
  EXPECT_FALSE(active.empty());
  // Light for 0.1 s, in the band for 0.3 s: mostly pressing well, left alone.
  SimulatedPerson good{o};
  Watch(&good, 0, 3, [](double t) {
    return Scrub(t, std::fmod(t + 1e-6, 0.4) < 0.1 ? 0.5 : 4.0, 0.002, -0.004);
  });
  EXPECT_TRUE(good.events().empty());
  // With no tolerance the flickering press is never judged light.
  o.rule_gap = 0;
  SimulatedPerson strict{o};
  Watch(&strict, 0, 3, [](double t) {
    return Scrub(t, std::fmod(t + 1e-6, 0.4) < 0.3 ? 0.5 : 4.0, 0.002, -0.004);
  });
  EXPECT_TRUE(strict.events().empty());
}

TEST(PersonDrop, FiresOnAnOverloadedOrSlippingGraspAndSupportsTheDish) {
  const PersonOptions o;
  SimulatedPerson person{o};
  // A load peak shorter than drop_time: nothing.
  Watch(&person, 0, 1, [](double t) {
    PersonView v = View(t, WashPhase::kRinse);
    v.grasp_load = (t > 0.45 && t < 0.55) ? 1.0 : 0.5;
    return v;
  });
  EXPECT_TRUE(person.events().empty());
  // Sustained overload while scrubbing: both hands (support the dish, relieve the sponge).
  double load = 1.0;
  auto make = [&](double t) {
    PersonView v = Scrub(t, 12, -0.002, -0.006);
    v.grasp_load = load;
    return v;
  };
  const auto active = Watch(&person, 1, 2.5, make);
  ASSERT_FALSE(active.empty());
  EXPECT_NEAR(active.front(), 1.0 + o.drop_time, 0.11);
  ASSERT_EQ(Reasons(person), (std::vector<std::string>{"drop", "drop"}));
  const PersonView v = make(2.5);
  const Wrench right =
      person.Guide(Arm::kRight, 2.5, v.tool[kR], Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  const Wrench left =
      person.Guide(Arm::kLeft, 2.5, v.tool[kL], Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_GT(right.force.z(), 10.0);
  EXPECT_GT(left.force.z(), 10.0);
  load = 0.4;
  Watch(&person, 2.5, 5, make);
  EXPECT_FALSE(person.holding());
  // Slipping fast fires at once, without an overload.
  SimulatedPerson slip{o};
  Watch(&slip, 0, 0.15, [&](double t) {
    PersonView w = View(t, WashPhase::kRinse);
    w.slip_rate = 2 * o.drop_slip_rate;
    return w;
  });
  EXPECT_EQ(Reasons(slip), std::vector<std::string>{"drop"});
}

TEST(PersonDrop, ADroppedDishEndsTheHoldAndNothingStartsAfter) {
  SimulatedPerson person{PersonOptions{}};
  Watch(&person, 0, 1, [](double t) {
    PersonView v = View(t, WashPhase::kRinse, 0.4);
    v.recent_splash = 0.5;
    v.dropped = t > 0.5;
    return v;
  });
  ASSERT_EQ(person.events().size(), 1u);
  EXPECT_LT(person.events()[0].end, 1.0);
}

TEST(Person, DisabledNeverActsAndScriptedPushesStillDo) {
  PersonOptions o;
  o.enabled = false;
  SimulatedPerson person{o};
  Watch(&person, 0, 5, [](double t) {
    PersonView v = View(t, WashPhase::kRinse, 0.5);
    v.recent_splash = 1;
    v.grasp_load = 1;
    return v;
  });
  EXPECT_TRUE(person.events().empty());
  AssistEvent push;
  push.begin = 1;
  push.end = 2;
  push.direction = Eigen::Vector3d(0, 0, 2);
  person.AddPush(push);
  const Wrench w = person.Guide(Arm::kRight, 1.5, Eigen::Isometry3d::Identity(),
                                Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_NEAR(w.force.z(), o.push_force, 1e-9);
  EXPECT_TRUE(person.Active(1.4, 1.6));
}

TEST(PersonOptions, BadValuesAreErrorsNamingTheField) {
  PersonOptions o;
  o.max_force = 80;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("max_force"), std::string::npos) << error;
  o = PersonOptions();
  o.force_target = 20;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("force_target"), std::string::npos) << error;
  EXPECT_THROW(SimulatedPerson{o}, std::invalid_argument);
  // Hostile input (2026-12-24): these ran, and made a person who never lets go, never steps in
  // again, never judges, or "assists" without any force.
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<std::pair<std::function<void(PersonOptions&)>, std::string>> cases = {
      {[&](PersonOptions& p) { p.release = inf; }, "release = inf s is outside [0, 600]"},
      {[](PersonOptions& p) { p.cooldown = 1e308; }, "cooldown = 1e+308 s is outside"},
      {[](PersonOptions& p) { p.unrinsed_after = 2147483647; }, "unrinsed_after = 2147483647 s"},
      {[&](PersonOptions& p) { p.too_hard_time = inf; }, "too_hard_time"},
      {[](PersonOptions& p) { p.too_light_time = -1; }, "too_light_time"},
      {[](PersonOptions& p) { p.max_force = 0; }, "max_force = 0 N is outside (0, 60]"},
      {[](PersonOptions& p) { p.stiffness = 0; }, "stiffness = 0 N/m"},
      {[](PersonOptions& p) { p.contact_gap = 1e308; }, "contact_gap = 1e+308"},
      {[](PersonOptions& p) { p.dirt_pull = 1e9; }, "dirt_pull"},
  };
  for (const auto& [mutate, expected] : cases) {
    PersonOptions bad;
    mutate(bad);
    EXPECT_FALSE(bad.IsValid(&error)) << expected;
    EXPECT_NE(error.find(expected), std::string::npos) << error;
  }
  EXPECT_TRUE(PersonOptions().IsValid(&error)) << error;
}

TEST(JudgeOutcome, NamesEachFailureOfEachPhase) {
  SimMetrics m;
  m.coverage = 0.95;
  EXPECT_FALSE(JudgeOutcome(m, WashPhase::kRinse).failed);
  m.splash = 0.12;
  m.coverage = 0.7;
  EXPECT_EQ(JudgeOutcome(m, WashPhase::kRinse).Reasons(), "splash+unrinsed");
  EXPECT_FALSE(JudgeOutcome(m, WashPhase::kScrub).failed);  // rinse metrics do not count
  SimMetrics s;
  s.press_time = 10;
  s.light_time = 5;
  s.hard_time = 1;
  EXPECT_EQ(JudgeOutcome(s, WashPhase::kScrub).Reasons(), "too_hard+too_light");
  s = SimMetrics();
  s.slip_fraction = 0.3;
  EXPECT_EQ(JudgeOutcome(s, WashPhase::kScrub).Reasons(), "near_drop");
  OutcomeOptions bad;
  bad.min_coverage = 2;
  EXPECT_THROW(JudgeOutcome(s, WashPhase::kRinse, bad), std::invalid_argument);
}

}  // namespace
}  // namespace assistopt::robot::sim
