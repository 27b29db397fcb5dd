# The toy path-planning game of the paper's section 3 (issue 4), read literally.
# Every value is explained in toy2d/README.md ("what the paper leaves open and
# what we chose"). Units: arena units (the arena is 128 x 128), seconds, steps.
# The training/evaluation sections are the lead's (experiments/toy2d_config.cc).

game:
  arena_size: 128.0          # paper: 128 x 128 maze
  start_x: 0.0               # paper: start (0, 0)
  start_y: 0.0
  goal_x: 128.0              # paper: goal (128, 128)
  goal_y: 128.0
  goal_radius: 4.0           # reached within one nominal step of the goal (swept test)
  dt: 0.1                    # s per step
  agent_radius: 4.0
  obstacle_radius: 8.0       # touch = centre distance < 12
  u_max: 40.0                # |u_x|, |u_y| <= 40 units/s (u_min/max^threshold)
  nominal_speed: 40.0        # straight line: 4 units/step -> 45 steps (paper: 48-54)
  obstacle_start_x: 64.0     # obstacle starts uniformly in [40, 88]^2 (near the diagonal)
  obstacle_start_y: 64.0
  obstacle_start_spread: 24.0
  obstacle_max_speed: 20.0   # half the agent's nominal speed
  obstacle_turn_std: 0.3     # rad per step
  obstacle_speed_std: 3.0    # units/s per step
  max_steps: 200             # paper: C_epoch^test = 200
  end_on_touch: false        # the paper's table has Reach >= Avoid: games go on after a touch
  clamp_agent_to_arena: true

collection:
  num_episodes: 150          # paper: C_dataset^train = 150 successful games
  first_seed: 1              # game i uses seed first_seed + i; evaluate on disjoint seeds
  datasets: 5                # independent datasets (issue 14): dataset k plays games first_seed + k * max_attempts + i
  max_attempts: 10000
  stop_on_touch: true        # a touched game is discarded anyway; only faster
  initial:
    speed: 0.0               # <= 0: game.nominal_speed
    exploration_std: 0.0     # the paper read literally; toy2d.md: try e.g. 10 (units/s)
    exploration_correlation: 0.8
  human:
    lookahead_steps: 15      # looks 1.5 s ahead
    margin_min: 2.0          # take-over clearance margin, per-episode uniform draw
    margin_max: 6.0
    reaction_delay_min: 1    # steps, per-episode uniform draw
    reaction_delay_max: 3
    steer_extra: 3.0
    release_extra: 4.0
    release_steps: 3
    speed: 0.0               # <= 0: game.nominal_speed
    heading_step_deg: 10.0
    max_deviation_deg: 150.0
    heading_noise_deg: 5.0

training:
  hidden: 39             # paper: 39 (given for the washing model; used here too)
  epochs: 300            # paper: 100000; here validation loss stops improving after ~40, so
  patience: 60           #   early stopping (60 epochs without improvement) ends each run
  batch_size: 4          # paper: C_batch^train = 4
  learning_rate: 0.001   # open: Adam's default
  alpha_s: 1.0           # open: equal weights
  alpha_u: 1.0
  alpha_p: 1.0
  validation_fraction: 0.1
  seeds: [1, 2, 3]       # three training seeds, reported each and pooled
evaluation:
  episodes: 200          # per condition and training seed
  first_seed: 1000000    # disjoint from the collection seeds
  solver: nsgd           # paper Algorithm 2
  solver_options:
    epsilon: 4.0         # open: one normalised step moves u by 4 units/s (a tenth of u_max)
  iterations: 5          # paper: C_iter^test = 5
  beta_u: 1.0            # open: equal weights
  beta_p: 1.0
  start: predicted       # Algorithm 2 starts from the model's prediction of u
  delta_window: true     # paper eq. 9-11
solver_table:
  solvers: [nsgd, "nlopt:lbfgs", "nlopt:mma", "nlopt:slsqp", "nlopt:bobyqa", ipopt, "ceres:lbfgs", cem]
  episodes: 100
  horizon: 5
  p_max: 0.5
