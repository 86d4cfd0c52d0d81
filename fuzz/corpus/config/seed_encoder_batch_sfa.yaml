# Encoder `batch_sfa`: exact linear SFA (whitening by PCA, then the eigenproblem of the derivative second
# moment of the whitened signal), refitted every `refit_every` samples over a sliding window or all data
# seen. Outputs are zero until the first fit. The swap for `incsfa` and its reference.
plugin: batch_sfa
output_dim: 1               # J, the number of slow features; 1..64
window: 1000                # samples in the sliding window; 0 = all data seen (needs I <= max_covariance_dim).
                            # A window shorter than I uses the N x N Gram matrix (images); 0 or >= 3
refit_every: 500            # samples between fits (>= 1); with window: 0 also the block folded into the moments
max_whitening_dim: 10       # most principal components kept for whitening (as incsfa); 1..10000
variance_share: 0.99        # keep the fewest components holding this share of the variance; in (0, 1]
eigen_floor: 1.0e-9         # drop eigen-directions below this times the largest eigenvalue (constant pixels,
                            # duplicated dimensions); in [0, 1)
max_covariance_dim: 4096    # largest input dimension for the I x I formulation (memory 16·I² bytes); 1..65536
progress_window: 100        # progress() = mean ‖ΔW‖ over this many most recent samples (non-zero at refits)
