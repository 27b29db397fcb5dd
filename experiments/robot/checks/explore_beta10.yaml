# The chosen beta_p (issue 11): checks/explore_beta_validation_{3,10,30}.yaml picked beta_p = 10 in
# both phases for the exploring data with H = 10; full BP and full BP with H = 10 on the test
# dishes, with the paper trials' data and the second dataset's:
#   assistopt robot ablation --config experiments/robot/checks/explore_beta10.yaml \
#     --prepared results/robot/explore_data_002 --out results/robot/explore_data_002/beta10
#   (and --prepared results/robot/explore_data_002_fresh --out results/robot/explore_data_002_fresh/beta10)
# The paper's washing data (section 4.1-4.2): 10 trials x 9 training objects per phase
# with the person teaching, the same trials uncorrected (person off: the baseline and
# the labeller's calibration), two 39-dim models (one per phase) x 3 training seeds.
# Values the paper gives are marked (paper); the rest are our choices (docs/method.md).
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
  explore_std: 0.02        # rad: AR(1) noise (rho 0.8) on the optimised arm's commands (ours; a candidate of checks/explore_validation.yaml)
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
  objects: test            # the 7 test objects (paper table)
  seeds: 10                # scenes per object (issue 11: >= 10)
  first_seed: 5001         # a range the data never used (collection 1-10)
  training_seeds: [1, 2, 3]  # episode k washes with the model of seed k mod 3
  conditions: [full_bp]    # No BP does not depend on beta_p: its rows are explore_data_002's
  solver: {name: nsgd}     # paper: normalised gradient steps (Algorithm 2)
  more_solvers:            # full BP with the horizon chosen in checks/horizon_validation.yaml
    - {name: nsgd, horizon: 10}
  threads: 2
  person: true             # the person watches: ground truth of "needs help"
  controller:
    iterations: 5          # paper C_iter^test
    beta_s: 1.0            # paper gives no betas (ours)
    beta_u: 1.0
    beta_p: 10.0           # chosen in checks/explore_beta_validation_*.yaml (both phases)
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
