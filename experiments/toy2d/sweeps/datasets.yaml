# Issue 14: the reach/avoid trade-off re-selected with the data varied. Every point is
# pooled over 5 independent datasets of 150 games (dataset k: games from 1 + k * 10000)
# x 3 training seeds = 15 models, selected on the validation seeds only and reported on
# the test seeds; the selected point is then checked on new data and fresh evaluation
# seeds by experiments/toy2d/checks/new_data.yaml.
#   assistopt sweep --config experiments/toy2d/sweeps/datasets.yaml --out results/toy2d/sweep_datasets
# Directions (each a config switch): exploration x beta_p (the first sweep's region), the
# ensemble of a dataset's training-seed models, the receding horizon H, step size and
# iterations, the exploration's form (its correlation), input noise on u during training
# (a smoother learned landscape in u), and the start point.
base: ../paper.yaml
seeds:
  collection: {first: 1, count: 10000}
  datasets: 5
  validation: {first: 2000000, episodes: 100}
  test: {first: 1000000, episodes: 200}
training_seeds: [1, 2, 3]
jobs: 2
methods:
  - {name: no_bp_literal, label: "No BP (literal)", condition: no_bp}
  - {name: bp_up_literal, label: "BP u+p (literal)", condition: bp_up}
  - name: no_bp
    label: "No BP, exploration"
    condition: no_bp
    grid: {collection.initial.exploration_std: [20.0, 40.0]}
  - name: bp_up
    label: "BP u+p, exploration x beta_p"
    condition: bp_up
    grid:
      collection.initial.exploration_std: [20.0, 40.0, 60.0]
      evaluation.beta_p: [10.0, 30.0, 100.0]
  - name: ensemble
    label: "BP u+p ensemble, exploration x beta_p"
    condition: bp_up
    set: {evaluation.ensemble: true}
    grid:
      collection.initial.exploration_std: [20.0, 40.0, 60.0]
      evaluation.beta_p: [10.0, 30.0, 100.0]
  - name: horizon
    label: "BP u+p, horizon H x beta_p (exploration 40)"
    condition: bp_up
    set: {collection.initial.exploration_std: 40.0}
    grid:
      evaluation.horizon: [3, 5]
      evaluation.beta_p: [10.0, 30.0, 100.0]
  - name: eps_iter
    label: "BP u+p, eps x C_iter (exploration 40, beta_p 30)"
    condition: bp_up
    set: {collection.initial.exploration_std: 40.0, evaluation.beta_p: 30.0}
    grid:
      evaluation.iterations: [5, 10, 20]
      evaluation.solver_options.epsilon: [2.0, 4.0, 8.0]
  - name: exploration_form
    label: "BP u+p, exploration correlation (exploration 40)"
    condition: bp_up
    set: {collection.initial.exploration_std: 40.0}
    grid:
      collection.initial.exploration_correlation: [0.5, 0.95]
      evaluation.beta_p: [30.0, 100.0]
  - name: u_noise
    label: "BP u+p, training noise on u (exploration 40)"
    condition: bp_up
    set: {collection.initial.exploration_std: 40.0}
    grid:
      training.u_noise_std: [0.05, 0.1, 0.3]   # normalised units (the trainer's z-scored u)
      evaluation.beta_p: [30.0, 100.0]
  - name: start
    label: "BP u+p, start from the previous u (exploration 40)"
    condition: bp_up
    set: {collection.initial.exploration_std: 40.0, evaluation.start: previous}
    grid: {evaluation.beta_p: [10.0, 30.0, 100.0]}
  # Added after the sweep's first run had selected H = 5 (at the edge of its grid) and its test
  # figure had been seen: what a longer horizon and the ensemble add at that point. Selected on
  # validation like every method; the new-data check was fixed before these ran.
  - name: horizon_edge
    label: "BP u+p, horizon H = 10 (exploration 40)"
    condition: bp_up
    set: {collection.initial.exploration_std: 40.0, evaluation.horizon: 10}
    grid: {evaluation.beta_p: [10.0, 30.0]}
  - name: ensemble_horizon
    label: "BP u+p ensemble, horizon H = 5 (exploration 40)"
    condition: bp_up
    set: {collection.initial.exploration_std: 40.0, evaluation.horizon: 5, evaluation.ensemble: true}
    grid: {evaluation.beta_p: [10.0, 30.0]}
  # Early stopping on a control-relevant metric instead of the loss: every 10 epochs the
  # snapshot plays 30 games of its own seeds (4000000+, apart from validation and test) with
  # this point's BP u+p, and the best reach-and-avoid is kept.
  - name: select_on_control
    label: "BP u+p, models kept by reach-and-avoid (exploration 40, beta_p 30)"
    condition: bp_up
    set: {collection.initial.exploration_std: 40.0, evaluation.beta_p: 30.0, training.select_on: reach_and_avoid}
    grid: {evaluation.horizon: [1, 5]}
