# The paper suite's third column (groups -explored): each learner's settings from the exploratory
# phase, written by `python -m benchmarks.scripts.paper_explore` (benchmarks/results/paper-explore/
# report.md; protocol in that script's docstring). Everything not named is Table 1's.
continuous-average:
  trial: 6
  # objective 5.9333 (Table 1: -31.8867), failures per episode 2.3250 (Table 1: 14.3250), collisions 0
  settings:
    learning_rate: 0.04488
    trace_decay: 0.2134
    gamma: 0.9735
    receptive_field: 0.3144
    initial_q: 3.96
    nearest_lr: 0.001833
    neighbor_lr: 8.918e-05
    average_reward_lr: 0.07938
continuous-discounted:
  trial: 6
  # objective 5.6317 (Table 1: -11.7208), failures per episode 2.5833 (Table 1: 7.6500), collisions 0
  settings:
    learning_rate: 0.04488
    trace_decay: 0.2134
    gamma: 0.9735
    receptive_field: 0.3144
    initial_q: 3.96
    nearest_lr: 0.001833
    neighbor_lr: 8.918e-05
discrete-average:
  trial: 6
  # objective -3.4483 (Table 1: -7.6433), failures per episode 4.1667 (Table 1: 6.2583), collisions 0
  settings:
    learning_rate: 0.04488
    trace_decay: 0.2134
    gamma: 0.9735
    receptive_field: 0.3144
    initial_q: 3.96
    nearest_lr: 0.001833
    neighbor_lr: 8.918e-05
    average_reward_lr: 0.07938
    exploration_rate: 0.01747
discrete-discounted:
  trial: 6
  # objective -3.4483 (Table 1: -3.9467), failures per episode 4.1667 (Table 1: 4.9167), collisions 0
  settings:
    learning_rate: 0.04488
    trace_decay: 0.2134
    gamma: 0.9735
    receptive_field: 0.3144
    initial_q: 3.96
    nearest_lr: 0.001833
    neighbor_lr: 8.918e-05
    exploration_rate: 0.01747
