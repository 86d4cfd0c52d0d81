# Encoder stage `quadratic`: the inputs and all their pairwise products x_i x_j (i <= j), SFA-2's
# expansion. Learns nothing; meant between a whitening stage and a second slow-feature stage
# (configs/encoder/ccipca_quadratic_sfa.yaml).
plugin: quadratic
linear: true                # also pass the inputs themselves (K + K(K+1)/2 outputs; false: K(K+1)/2)
max_input_dim: 64           # largest input accepted (64 inputs give 2,144 outputs); 1..1024
