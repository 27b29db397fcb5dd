# `assistopt robot prepare --config experiments/robot/checks/sampled_labeller_fresh.yaml --out results/robot/sampled_labeller_fresh`
# The sampled labeller (checks/sampled_labeller.yaml) on the second dataset: fresh_data_full.yaml's
# trials (seeds 40001+, scenes +3000, the third person) with 10 efforts kept per step, and
# the sample rule exactly as chosen on the paper config's data, 8 third-person trials per
# object (fresh_data_full has 2; the first 2 are its). Nothing is tuned here.
phases: [rinse, scrub]
objects: training
trials: 10
first_seed: 40001
heldout_trials: 2
other_person_trials: 8
sim:
  torso_lift: 0.2
  steps: 0
  scene_seed_offset: 3000
  effort_samples: 10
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
    sample_rule:
      samples: 10
      min_run: 4
      max_gap: 2
      pad_before: 1
      pad_after: 2
      trim_after: 0
    scrub_pad_before: 3
    scrub_trim_after: 5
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
evaluate_dirt: false
