evaluation:
  solver: ipopt
  solver_options: {}
  horizon: 3
  p_constraint: true
  beta_p: 0
