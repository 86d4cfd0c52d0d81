defaults: {simulator: grid}
seed: 3
threads: 1
encoder:
  plugin: incsfa
  when:
    incsfa: {output_dim: 2}
anchors: &a {x: 1}
use: *a

@@
seed=4
~seed=4
+new=1
