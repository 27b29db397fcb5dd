# `assistopt robot prepare --config experiments/robot/checks/sampled_labeller_wary.yaml --out results/robot/sampled_labeller_wary`
# The sampled labeller (checks/sampled_labeller.yaml, its rule unchanged) on the wary
# person's scrubs (checks/wary_data.yaml: a person who braces at every press once a
# pressure rule has fired; p = 1 on 28% of the steps, where the 2 Hz rule's F1 is 0.837).
# The same trials as wary_data.yaml, recorded with 10 efforts per step; no ablation section.
phases: [scrub]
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
    wary: true             # braces against its last pressure correction at each later press (ours)
  sponge_over: footprint   # the sponge is over the dish while its face covers it (cutlery; ours)
  effort_samples: 10       # efforts kept per 0.5 s step from the 100 Hz stream (ours)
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
    sample_rule:           # as checks/sampled_labeller.yaml
      samples: 10
      min_run: 4
      max_gap: 2
      pad_before: 1
      pad_after: 2
      trim_after: 0
    scrub_pad_before: 3
    scrub_trim_after: 5
preprocessing:             # paper 4.2; stored in the model file
  smoothing_window: 3      # paper: 3-frame moving average of s_robot
  filter_by_p: true        # paper: s_robot (1 - p)
  live_p: row              # at run time the filter uses the model's prediction of p_t
  augment_copies: 2        # noisy copies of each episode (paper: "Gaussian noise on u"; count ours)
  augment_u_std: 0.01      # rad (ours)
other_person:              # the labeller check's person (robot_prepare.cc DefaultOtherPerson), wary too
  wary: true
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
evaluate_dirt: false
