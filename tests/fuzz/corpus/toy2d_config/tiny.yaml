collection:
  num_episodes: 2
  datasets: 1
training:
  hidden: 2
  epochs: 2
  seeds: [1]
