# `assistopt robot prepare --config experiments/robot/checks/sampled_labeller.yaml --out results/robot/sampled_labeller`
# The robust labeller with samples inside the step (robot/washing/labeller.h): the robot
# keeps 10 efforts per 0.5 s step from the 100 Hz /joint_states stream (sim.effort_samples)
# and labels at 20 Hz (labeller.robust.sample_rule), so a hold that begins late in a step or
# ends inside one is dated by the samples, not by the step's one sample. Otherwise it is
# paper.yaml: the same seeds and scenes, so the same trials, person and ground truth (the
# recorder only keeps more of the stream), and labelling.md grades the 2 Hz rule on the
# same trials beside it. Two changes: 8 other-person trials per object instead of 2 (the
# first 2 are paper.yaml's; 2 gave 7 scrub pushes, too few to grade by), and no dirt report.
# The rule's counts were chosen on this config's default-person trials (a sweep of 20
# settings, 2026-12-24; robot/README.md), so its default-person F1 is a design figure: the
# other person here and checks/sampled_labeller_fresh.yaml (new seeds, scenes and a third
# person) are the checks.
phases: [rinse, scrub]
objects: training          # the 9 training objects (paper table)
trials: 10                 # per object (paper: C_obj^train = 10)
first_seed: 1              # trial k sways with seed first_seed + k on every object
heldout_trials: 2          # the last 2 trials of each object: p prediction, not trained on
other_person_trials: 8     # per object, by a differently configured person (labeller check)
sim:
  torso_lift: 0.2          # m
  steps: 0                 # 0: 80 rinse / 150 scrub steps at 2 Hz (paper)
  scene_seed_offset: 1000  # scene (dirt, dish) seed = trajectory seed + this
  person:                  # the teacher (the defaults since 2026-12-18; docs/method.md)
    press_settle: 0.5      # s: judges a press once the arm has had one command period to come down (ours)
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
    scrub_release_steps: 0   # the 2 Hz rule's (its rows in labelling.md), as paper.yaml
    sample_rule:           # labels at the samples' 20 Hz (ours; labeller.h)
      samples: 10          # = sim.effort_samples
      min_run: 4           # samples: runs under 0.2 s are contact spikes (a hold lasts >= 1 s)
      max_gap: 2           # samples closed inside a run
      pad_before: 1        # samples: the onset ramp's first 0.05 s carries too little force
      pad_after: 2         # samples: the release ramp's last 0.1 s likewise
      trim_after: 0
    scrub_pad_before: 3    # scrub: the onset shows later against the sponge's contact
    scrub_trim_after: 5    # scrub: the arm springs back for 0.25 s after the lift ends the hold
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
evaluate_dirt: false       # the dirt detector does not depend on the labeller (results/robot/dirt.md)
