# Issue 14: the point the multi-dataset sweep selected on validation
# (experiments/toy2d/sweeps/datasets.yaml: BP u+p, exploration 40, beta_p : beta_u = 30,
# receding horizon H = 5), checked on data and seeds no selection ever saw: 5 new
# datasets (games from 500001 + k * 10000; the sweep collected from 1..50000) x 3
# training seeds, 200 fresh evaluation seeds per model (3000000+), and the shifted games.
# assistopt toy2d reproduce --config experiments/toy2d/checks/new_data.yaml --out results/toy2d/new_data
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
  first_seed: 500001         # new data: the sweeps collected from 1..50000
  datasets: 5                # independent datasets: dataset k plays games first_seed + k * max_attempts + i
  max_attempts: 10000
  stop_on_touch: true        # a touched game is discarded anyway; only faster
  initial:
    speed: 0.0               # <= 0: game.nominal_speed
    exploration_std: 40.0    # the multi-dataset sweep's selected point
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
  first_seed: 3000000    # fresh seeds: never used by the sweep (validation 2000000+, test 1000000+)
  solver: nsgd           # paper Algorithm 2
  solver_options:
    epsilon: 4.0         # open: one normalised step moves u by 4 units/s (a tenth of u_max)
  iterations: 5          # paper: C_iter^test = 5
  beta_u: 1.0            # open: equal weights
  beta_p: 30.0
  start: predicted       # Algorithm 2 starts from the model's prediction of u
  delta_window: true     # paper eq. 9-11
  horizon: 5             # the multi-dataset sweep's selected point (the paper: 1)
solver_table:
  solvers: [nsgd, "nlopt:lbfgs", "nlopt:mma", "nlopt:slsqp", "nlopt:bobyqa", ipopt, "ceres:lbfgs", cem]
  episodes: 100
  horizon: 5
  p_max: 0.5
shifts:                  # evaluation games unlike the demonstrations (the models never saw them)
  - {name: faster_obstacle, game: {obstacle_max_speed: 30.0}}                        # 1.5x as fast
  - {name: larger_obstacle, game: {obstacle_radius: 12.0}}                           # touch at 16, not 12
  - {name: obstacle_elsewhere, game: {obstacle_start_x: 40.0, obstacle_start_y: 88.0}}  # off the diagonal
  - {name: erratic_obstacle, game: {obstacle_turn_std: 0.8, obstacle_speed_std: 8.0}}  # turns and speeds up more
