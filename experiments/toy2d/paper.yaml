# The path-planning experiment read literally (paper section 3). Every value the
# paper gives is used as given; every value it leaves open is marked "open" with
# the choice and the reason. toy2d/README.md documents the game and the human.
game:
  arena_size: 128        # paper: (128, 128)
  goal_radius: 4.0       # open: reached within one step length (4 units at 40 u/s, dt 0.1)
  dt: 0.1                # open
  agent_radius: 4.0      # open
  obstacle_radius: 8.0   # open
  u_max: 40.0            # open: u_min/max^threshold = +-40 per component
  nominal_speed: 40.0    # open: straight line takes ~45 steps (paper's BP u: 48)
  obstacle_max_speed: 20.0   # open: half the agent's speed
  max_steps: 200         # paper: C_epoch^test = 200
  end_on_touch: false    # the paper's table has reach >= avoid, so a touch did not end its games
collection:
  num_episodes: 150      # paper: C_dataset^train = 150 successful games
  first_seed: 1
  initial:
    exploration_std: 0.0 # the paper: a noise-free straight initial trajectory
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
