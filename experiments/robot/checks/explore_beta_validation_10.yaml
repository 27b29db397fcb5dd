# Validation (issue 11): beta_p for the chosen exploration (explore_std 0.02, H = 10), the toy
# game's third knob (its selected point had beta_p : beta_u = 30). The data of
# checks/explore_data_002.yaml, the training objects in unseen scenes (7001-7004, 36 episodes per
# row), full BP and full BP with H = 10, for beta_p = 3, 10 and 30 (one copy of this file per
# value: explore_beta_validation_{3,10,30}.yaml; beta_p = 1 is explore_validation.yaml's std_002
# run). The rule, fixed before any run: per phase, the beta_p whose H = 10 row has the lowest
# person's share; within 0.005 of it, the higher success; then once on the test dishes.
#   assistopt robot ablation --config experiments/robot/checks/explore_beta_validation_3.yaml \
#     --prepared results/robot/explore_data_002 --out results/robot/explore_validation/beta_3
phases: [rinse, scrub]
objects: training          # the 9 training objects (paper table)
trials: 10                 # per object (paper: C_obj^train = 10)
first_seed: 1              # trial k sways with seed first_seed + k on every object
heldout_trials: 2          # the last 2 trials of each object: p prediction, not trained on
other_person_trials: 2     # per object, by a differently configured person (labeller check)
sim:
  torso_lift: 0.2          # m
  steps: 0                 # 0: 80 rinse / 150 scrub steps at 2 Hz (paper)
  scene_seed_offset: 1000  # scene (dirt, dish) seed = trajectory seed + this
  person:                  # the teacher (the defaults since 2026-12-18; docs/method.md)
    press_settle: 0.5      # s: judges a press once the arm has had one command period to come down (ours)
  sponge_over: footprint   # the sponge is over the dish while its face covers it (cutlery; ours)
labeller:                  # p from the torques (paper 4.1.3); graded in labelling.md
  literal:
    norm: l2               # the paper's |tau_t - tau_t-1| > threshold
    threshold: 8.0         # N m (pushes change 12-17 N m, otherwise 2-5: robot/README.md)
  robust:                  # residual vs the commanded motion, calibrated on person-off trials
    command_lags: 3
    force:                 # closed-chain force channel: forces between the hands cancel (ours)
      enabled: true
    settle_error: 0.2      # rad: the steps after a velocity-limited move are not scored (ours)
    settle_steps: 2
    min_steps: 2
    max_gap: 1
    release_steps: 1
    scrub_release_steps: 0   # scrub holds end at the robot's lift: no extension (robot_prepare.h; chosen on paper.yaml's taught data)
preprocessing:             # paper 4.2; stored in the model file
  smoothing_window: 3      # paper: 3-frame moving average of s_robot
  filter_by_p: true        # paper: s_robot (1 - p)
  live_p: row              # at run time the filter uses the model's prediction of p_t
  augment_copies: 2        # noisy copies of each episode (paper: "Gaussian noise on u"; count ours)
  augment_u_std: 0.01      # rad (ours)
training:
  hidden: 39               # paper: 39-dim in / out / hidden
  epochs: 300
  batch_size: 4            # paper
  learning_rate: 0.001
  alpha_s: 1.0
  alpha_u: 1.0
  alpha_p: 1.0
  validation_fraction: 0.1
  patience: 60
  seeds: [1, 2, 3]
washing:                   # `robot ablation` / `robot reproduce`: paper 4.3 on the test dishes
  objects: training        # validation: the training objects in unseen scenes
  seeds: 4
  first_seed: 7001
  training_seeds: [1, 2, 3]  # episode k washes with the model of seed k mod 3
  conditions: [full_bp]    # No BP does not depend on beta_p: its rows are explore_validation's
  solver: {name: nsgd}     # paper: normalised gradient steps (Algorithm 2)
  more_solvers:            # full BP with the receding horizon chosen in checks/horizon_validation.yaml
    - {name: nsgd, horizon: 10}
  threads: 2
  person: true             # the person watches: ground truth of "needs help"
  controller:
    iterations: 5          # paper C_iter^test
    beta_s: 1.0            # paper gives no betas (ours)
    beta_u: 1.0
    beta_p: 10.0            # this copy's candidate (1: explore_validation.yaml's std_002 run)
    abort_threshold: 0.8   # paper
    rinse_steps: 80        # paper
    scrub_steps: 150       # paper
    max_retries: 2         # ours
    guided_approach: true  # scrub: the sponge follows its approach u_ref for the approach steps (ours)
  references:
    redetect_every: 6      # scrub: dirt re-detected every 6 steps (3 s; ours)
  success:                 # fixed before the run
    max_splash: 0.1
    min_coverage: 0.8
    min_dirt_removed: 0.7
  recovery:                # abort -> place the dish in the basin, return, start over
    place_height: 0.1      # m above the floor at release (ours; at 4 cm the bowls and the
                           # fork have no collision-free place pose in the basin)
    max_ik_solves: 6000    # place-pose search budget (ours)
  sim:                     # the scene the models were taught in (checked against data.json)
    person:                # the watcher: the teacher's rules
      press_settle: 0.5
    sponge_over: footprint
