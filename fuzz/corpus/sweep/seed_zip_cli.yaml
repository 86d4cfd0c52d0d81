base: ../experiment/topple.yaml
overrides: [simulator=grid, renderer=sketch]
zip:
  - {encoder: [incsfa, batch_sfa], encoder.output_dim: [1, 2]}
  - {+extra.a: "range(0, 2)", ++extra.b: [x, y]}
seeds: [0, 1]
plot_metrics: ["skills.*.success_rate", abstractions_frozen]
resources: {partition: short, max_parallel: 2, extra: [--exclusive]}

@@
curiosity.delta=0.2,0.3
seed=range(0,10)
skills.timeout=choice(10, 20)
name=range(0, 1.5, 0.5)
~threads
