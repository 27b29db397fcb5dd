# Made before 2026-12-18's regeneration: results/robot/u_measured_fresh/ (7bf940a) ran the scene defaults of then
# (sim.person.press_settle 0, sim.sponge_over center, FP contraction; each run records its
# commit). Run at a later commit, this config gets the current scene.
# Experiment (issue 11): u_measured.yaml's measured u on the second dataset: fresh_data_full.yaml
# (its trials: copy results/robot/fresh_data_full/{rinse,scrub}/{taught,uncorrected,other_person}
# to skip the collection) with episode_u: measured. `assistopt robot prepare --config
# experiments/robot/checks/u_measured_fresh.yaml --out results/robot/u_measured_fresh`.
# (The rest of this file is fresh_data_full.yaml.)
# The labeller and the models on a dataset nobody designed them on: new trajectory seeds
# and scenes (the paper config uses seeds 1-10 and 501-502, scenes +1000 / +8777), and a
# third person whose hold is softer and weaker and whose rules and reaction times differ.
# The same check at the paper config's size (10 trials per object, so the labeller is
# calibrated on 90 person-off trials as there), on a second fresh range (seeds 40001+,
# scenes +3000). Added after fresh_data.yaml (4 trials, 36 calibration trials) gave scrub
# F1 0.897 (2026-12-17 (c)); nothing else differs, and nothing is tuned on either.
phases: [rinse, scrub]
objects: training
trials: 10
first_seed: 40001
heldout_trials: 2
other_person_trials: 2
episode_u: measured        # u = the angles measured after command t (default: command t)
sim:
  torso_lift: 0.2
  steps: 0
  scene_seed_offset: 3000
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
