# The reach/avoid trade-off (issue 7): `assistopt sweep --config experiments/toy2d/sweeps/tradeoff.yaml
# --out results/toy2d`. Every method is one of the paper's conditions with fixed overrides (`set`) and a
# grid (dotted keys of the toy2d config -> values; cartesian product). Points that change the data or
# the model (game, collection, training keys) train their own models (cached by a hash of those
# settings). Each point is evaluated on the validation seeds; each method's best point (reach-and-avoid)
# is reported on the test seeds. exploration_std: noise on the initial trajectory during collection
# (toy2d.md, the first open choice); beta_p with beta_u = 1: the ratio beta_p : beta_u.
base: ../paper.yaml
seeds:
  collection: {first: 1, count: 10000}         # collection.first_seed, max_attempts
  validation: {first: 2000000, episodes: 100}  # selection only
  test: {first: 1000000, episodes: 200}        # the paper's evaluation seeds; reporting only
training_seeds: [1, 2, 3]
jobs: 2
methods:
  # The paper's four conditions as its config reads literally (one point each).
  - {name: no_bp_literal, label: "No BP (literal)", condition: no_bp}
  - {name: bp_u_literal, label: "BP u (literal)", condition: bp_u}
  - {name: bp_p_literal, label: "BP p (literal)", condition: bp_p}
  - {name: bp_up_literal, label: "BP u+p (literal)", condition: bp_up}
  # Data side: exploration noise during collection.
  - name: no_bp
    label: "No BP, exploration"
    condition: no_bp
    grid: {collection.initial.exploration_std: [0.0, 5.0, 10.0, 20.0]}
  - name: bp_u
    label: "BP u, exploration"
    condition: bp_u
    grid: {collection.initial.exploration_std: [0.0, 5.0, 10.0, 20.0]}
  - name: bp_p
    label: "BP p, exploration x start x iterations"
    condition: bp_p
    grid:
      collection.initial.exploration_std: [0.0, 10.0]
      evaluation.start: [predicted, previous]
      evaluation.iterations: [5, 20]
  # beta_p : beta_u on a log scale, without and with exploration.
  - name: bp_up_ratio
    label: "BP u+p, beta_p/beta_u (literal data)"
    condition: bp_up
    grid: {evaluation.beta_p: [0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0]}
  - name: bp_up_ratio_explore
    label: "BP u+p, beta_p/beta_u (exploration 10)"
    condition: bp_up
    set: {collection.initial.exploration_std: 10.0}
    grid: {evaluation.beta_p: [0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0]}
  - name: bp_up_ratio_explore20
    label: "BP u+p, beta_p/beta_u (exploration 20)"
    condition: bp_up
    set: {collection.initial.exploration_std: 20.0}
    grid: {evaluation.beta_p: [0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0]}
  # Step size and iterations (eps, C_iter) and the start point.
  - name: bp_up_eps_iter
    label: "BP u+p, eps x C_iter (exploration 10)"
    condition: bp_up
    set: {collection.initial.exploration_std: 10.0}
    grid:
      evaluation.solver_options.epsilon: [1.0, 2.0, 4.0, 8.0, 16.0]
      evaluation.iterations: [1, 3, 5, 10, 20]
  - name: bp_up_start
    label: "BP u+p, start x beta_p (exploration 10)"
    condition: bp_up
    set: {collection.initial.exploration_std: 10.0}
    grid:
      evaluation.start: [predicted, previous]
      evaluation.beta_p: [0.3, 1.0, 3.0, 10.0]
  # Every registered solver at the same budget (5 iterations), BP u+p.
  - {name: lbfgs, label: "nlopt:lbfgs", condition: bp_up, set: {collection.initial.exploration_std: 10.0, evaluation.solver: "nlopt:lbfgs", evaluation.solver_options: {}}, grid: {evaluation.beta_p: [0.3, 3.0, 30.0]}}
  - {name: mma, label: "nlopt:mma", condition: bp_up, set: {collection.initial.exploration_std: 10.0, evaluation.solver: "nlopt:mma", evaluation.solver_options: {}}, grid: {evaluation.beta_p: [0.3, 3.0, 30.0]}}
  - {name: slsqp, label: "nlopt:slsqp", condition: bp_up, set: {collection.initial.exploration_std: 10.0, evaluation.solver: "nlopt:slsqp", evaluation.solver_options: {}}, grid: {evaluation.beta_p: [0.3, 3.0, 30.0]}}
  - {name: bobyqa, label: "nlopt:bobyqa", condition: bp_up, set: {collection.initial.exploration_std: 10.0, evaluation.solver: "nlopt:bobyqa", evaluation.solver_options: {}}, grid: {evaluation.beta_p: [0.3, 3.0, 30.0]}}
  - {name: cobyla, label: "nlopt:cobyla", condition: bp_up, set: {collection.initial.exploration_std: 10.0, evaluation.solver: "nlopt:cobyla", evaluation.solver_options: {}}, grid: {evaluation.beta_p: [0.3, 3.0, 30.0]}}
  - {name: ceres, label: "ceres:lbfgs", condition: bp_up, set: {collection.initial.exploration_std: 10.0, evaluation.solver: "ceres:lbfgs", evaluation.solver_options: {}}, grid: {evaluation.beta_p: [0.3, 3.0, 30.0]}}
  - {name: cem, label: "cem", condition: bp_up, set: {collection.initial.exploration_std: 10.0, evaluation.solver: cem, evaluation.solver_options: {}}, grid: {evaluation.beta_p: [0.3, 3.0, 30.0]}}
  - {name: ipopt, label: "ipopt", condition: bp_up, set: {collection.initial.exploration_std: 10.0, evaluation.solver: ipopt, evaluation.solver_options: {}}, episodes: {validation: 10, test: 10}, grid: {evaluation.beta_p: [0.3, 3.0, 30.0]}}
  # Ipopt with the hard constraint p_pred <= p_max instead of the BCE term (beta_p = 0: condition bp_u).
  - name: ipopt_pmax
    label: "ipopt, p_pred <= p_max (exploration 10)"
    condition: bp_u
    set: {collection.initial.exploration_std: 10.0, evaluation.solver: ipopt, evaluation.solver_options: {}, evaluation.p_constraint: true}
    episodes: {validation: 10, test: 10}   # Ipopt costs ~10-20 ms per step and runs one at a time (MUMPS)
    grid: {evaluation.p_max: [0.02, 0.3]}
  # The receding horizon H (not in the paper).
  - name: horizon
    label: "BP u+p, horizon H (exploration 10)"
    condition: bp_up
    set: {collection.initial.exploration_std: 10.0}
    grid:
      evaluation.horizon: [1, 3, 5, 10]
      evaluation.beta_p: [1.0, 10.0]
  # The first sweep's best point sat at the edge of its grid (exploration 20, beta_p 100):
  # extend both axes.
  - name: bp_up_edge
    label: "BP u+p, exploration x beta_p (grid edge)"
    condition: bp_up
    grid:
      collection.initial.exploration_std: [20.0, 30.0, 40.0, 60.0]
      evaluation.beta_p: [10.0, 30.0, 100.0, 300.0, 1000.0]
