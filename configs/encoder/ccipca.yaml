# Encoder stage `ccipca`: online whitening (amnesic running mean and CCIPCA, one update per sample);
# outputs the K whitened principal projections z_j = v̂_jᵀ(x − mean)/√λ_j. The first stage of
# configs/encoder/ccipca_quadratic_sfa.yaml.
plugin: ccipca
output_dim: 10              # K, principal directions tracked and output; 1..1000, at most the input size
amnesic: 0.4                # amnesic parameter l of the mean and of CCIPCA (incsfa's default), in [0, 1)
eigen_floor: 1.0e-6         # a direction whose eigenvalue is below this times the largest outputs 0; [0, 1)
