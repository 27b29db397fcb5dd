# Owned by the solvers work (issue 3). Placeholder until the adapters land.
