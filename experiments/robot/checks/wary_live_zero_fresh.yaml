# Diagnostic (issue 10 / 11): checks/wary_data_fresh.yaml with the run-time filter fed p = 0
# (`preprocessing.live_p: zero`) instead of the model's own prediction of p_t. On the second
# dataset the wary data's models predicted p above the abort level on 68-81% of the held-out
# steps (AUC 0.29-0.45); the same training (the filter in training is unchanged) asks whether
# that is the prediction fed back through s_robot (1 - p). `assistopt robot prepare --config
# experiments/robot/checks/wary_live_zero_fresh.yaml --out results/robot/wary_live_zero_fresh`, then `assistopt robot ablation
# --config experiments/robot/checks/wary_data.yaml --prepared results/robot/wary_live_zero_fresh --out
# results/robot/wary_live_zero_fresh/washing` (live_p travels in the model file). (The rest is checks/wary_data_fresh.yaml.)
phases: [scrub]
objects: training
trials: 10
first_seed: 40001
heldout_trials: 2
other_person_trials: 2
sim:
  torso_lift: 0.2
  steps: 0
  scene_seed_offset: 3000
  person:
    wary: true             # as checks/wary_data.yaml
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
  live_p: zero             # run time: the filter s_robot (1 - p) uses p = 0, not the prediction (ours; the paper config: row)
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
  wary: true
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
