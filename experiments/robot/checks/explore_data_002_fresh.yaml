# The chosen exploration (issue 11, checks/explore_validation.yaml picked explore_std 0.02 with
# the H = 10 row in both phases) on the second dataset: fresh_data_full.yaml's trajectory seeds
# (40001+), scenes (+3000) and third person, with the noise; then No BP, full BP and full BP
# with H = 10 on the test dishes in the same scenes as every other washing run (5001-5010).
# Nothing else differs from fresh_data_full.yaml, and nothing was chosen on it.
# `assistopt robot prepare --config experiments/robot/checks/explore_data_002_fresh.yaml --out
# results/robot/explore_data_002_fresh`, then `assistopt robot ablation --config
# experiments/robot/checks/explore_data_002_fresh.yaml --prepared results/robot/explore_data_002_fresh
# --out results/robot/explore_data_002_fresh/washing`.
phases: [rinse, scrub]
objects: training
trials: 10
first_seed: 40001
heldout_trials: 2
other_person_trials: 2
sim:
  torso_lift: 0.2
  steps: 0
  scene_seed_offset: 3000
  explore_std: 0.02         # rad: the std chosen in checks/explore_validation.yaml (both phases)
labeller:
  literal:
    norm: l2
    threshold: 8.0
  robust:
    command_lags: 3
    force:
      enabled: true
    settle_error: 0.2
    settle_steps: 2
    min_steps: 2
    max_gap: 1
    release_steps: 1
    scrub_release_steps: 0   # scrub holds end at the robot's lift: no extension (robot_prepare.h; chosen on paper.yaml's taught data)
preprocessing:
  smoothing_window: 3
  filter_by_p: true
  live_p: row
  augment_copies: 2
  augment_u_std: 0.01
other_person:              # a third person (the default "other" one changes only timings)
  max_force: 35.0          # N (default 50)
  stiffness: 1000.0        # N/m (default 1500)
  damping: 40.0            # N s/m (default 60)
  onset: 0.35              # s (default 0.2)
  min_hold: 1.5            # s (default 1.0)
  cooldown: 2.0            # s (default 1.0)
  splash_threshold: 0.15   # (default 0.2): steps in earlier
  too_hard_time: 0.4       # s (default 0.2): reacts later
  too_light_time: 0.2      # s (default 0.3): reacts sooner
  force_target: 9.0        # N (default 7)
training:
  hidden: 39
  epochs: 300
  batch_size: 4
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
  conditions: [no_bp, full_bp]
  solver: {name: nsgd}     # paper: normalised gradient steps (Algorithm 2)
  more_solvers:            # full BP with the horizon chosen in checks/horizon_validation.yaml
    - {name: nsgd, horizon: 10}
  threads: 2
  person: true             # the person watches: ground truth of "needs help"
  controller:
    iterations: 5          # paper C_iter^test
    beta_s: 1.0            # paper gives no betas (ours)
    beta_u: 1.0
    beta_p: 1.0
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
