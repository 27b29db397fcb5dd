// assistopt_pr2_sim: the MuJoCo PR2 washing scene (robot/sim/sim_pr2.h) served on the
// real PR2's ROS 1 topics (robot/ros/ros_server.h), in real time.
//
//   assistopt_pr2_sim [--config pr2.json] [--object round_plate] [--seed 1] [--no-person]
//                     [--shuffle-joints] [--stop-states-after S] ...
// Stops on SIGINT/SIGTERM. The ROS master comes from --master-uri or $ROS_MASTER_URI.
#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <iostream>

#include "robot/pr2_model.h"
#include "robot/ros/ros_config.h"
#include "robot/ros/ros_server.h"
#include "robot/sim/sim_pr2.h"

namespace {
std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop.store(true); }
}  // namespace

int main(int argc, char** argv) {
  using namespace assistopt::robot;
  CLI::App app{"The simulated PR2 (MuJoCo) on the PR2's ROS 1 topics"};
  std::string config_path, master_uri, phase = "idle";
  std::string object = "round_plate";
  unsigned long long seed = 1;
  double torso = 0.2;
  bool no_person = false;
  ros1::ServerOptions so;
  so.config.node_name = "assistopt_pr2_sim";
  app.add_option("--config", config_path, "ROS config (JSON; defaults are the real PR2's)");
  app.add_option("--master-uri", master_uri, "ROS master URI (default $ROS_MASTER_URI)");
  app.add_option("--object", object, "dish (sim/dishes.h)");
  app.add_option("--seed", seed,
                 "simulator master seed (derives the scene and perception streams)");
  app.add_option("--torso", torso, "torso lift, m")->check(CLI::Range(0.0, 0.33));
  app.add_option("--phase", phase, "simulated person's phase: idle, rinse, scrub")
      ->check(CLI::IsMember({"idle", "rinse", "scrub"}));
  app.add_flag("--no-person", no_person, "disable the simulated person");
  app.add_option("--rate", so.state_rate, "/joint_states rate, Hz");
  app.add_option("--real-time-factor", so.real_time_factor, "simulated seconds per wall second");
  app.add_flag("--shuffle-joints", so.shuffle_joints, "new joint order in every /joint_states");
  app.add_flag(
      "--no-extra-joints", [&](int64_t) { so.extra_joints = false; },
      "list only the 14 arm joints");
  app.add_option("--stop-states-after", so.stop_states_after,
                 "testing: stop /joint_states after this many seconds");
  CLI11_PARSE(app, argc, argv);

  try {
    if (!config_path.empty()) {
      const std::string name = so.config.node_name;
      so.config = ros1::LoadRosConfig(config_path);
      so.config.node_name = name;
    }
    if (!master_uri.empty()) so.config.master_uri = master_uri;
    so.seed = seed;
    const Pr2Model model({.torso_lift = torso});
    sim::SimOptions sim_options;
    sim_options.seed = seed;
    sim_options.object = object;
    sim_options.person.enabled = !no_person;
    sim::SimPr2 robot(model, sim_options);
    robot.SetPhase(ParseWashPhase(phase));
    so.backend_step = sim_options.scene.timestep;
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    ros1::Pr2RosServer server(robot, so);
    std::string error;
    if (!server.Run(g_stop, &error)) {
      std::cerr << "assistopt_pr2_sim: " << error << "\n";
      return 2;
    }
    const ros1::ServerStats st = server.stats();
    std::cerr << "assistopt_pr2_sim: stopped; " << st.states_published << " joint states, "
              << st.commands_accepted << " commands (" << st.commands_clamped << " clamped, "
              << st.commands_rejected << " rejected, " << st.commands_refused << " refused); "
              << st.faucet_requests << " faucet requests (" << st.faucet_failures << " failed)\n";
  } catch (const std::exception& e) {
    std::cerr << "assistopt_pr2_sim: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
