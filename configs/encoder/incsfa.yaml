# Encoder `incsfa`: incremental slow feature analysis (Kompella et al. 2012), online, one update per
# sample, O(I·K). Running mean → CCIPCA (amnesic averaging) → whitening of a variable number of
# dimensions → time differences of the whitened signal → sequential MCA → J slow features y = Wᵀ(x − mean).
plugin: incsfa
output_dim: 1               # J, the number of slow features (paper: 1); 1..64
max_whitening_dim: 10       # K_max, most principal components kept for whitening (paper: "about 10"); 1..1000.
                            # More dims let one-off features win on rendered images (docs/stand-in-world.md)
variance_share: 0.99        # keep the smallest K whose eigenvalues hold this share of the input variance
                            # (paper: 0.99), capped at max_whitening_dim; in (0, 1]
eigen_floor: 1.0e-6         # components with an eigenvalue below this times the largest are not whitened
                            # (rank-deficient input); in [0, 1)
amnesic_schedule: constant  # constant: amnesic parameter l = `amnesic`, learning rate (1 + l)/t (the paper);
                            # three_segment: l(t) = 0 below t1, rising to c at t2, then c + (t − t2)/r
amnesic: 0.4                # constant amnesic parameter l (paper: 0.4), in [0, 1)
amnesic_t1: 20              # three_segment: samples before amnesia starts (t1 >= 1)
amnesic_t2: 200             # three_segment: samples at which l reaches amnesic_c (t2 > t1)
amnesic_c: 3                # three_segment: l at t2, in [0, 100]
amnesic_r: 2000             # three_segment: samples per unit of further growth of l after t2 (>= 1)
mca_rate: 0.01              # MCA learning rate η (paper: 0.01), in (0, 0.5)
mca_gamma: 0                # lower-bound constant γ for features 2..J; 0 = automatic: gamma_factor times an
                            # online estimate of the largest eigenvalue of E[ż żᵀ]; > 0: this value
gamma_factor: 1.2           # automatic γ = gamma_factor × estimated largest eigenvalue, in [1, 100]
sign_convention: positive_sum  # positive_sum: each feature's weights sum to >= 0 (a feature rises with
                            # overall brightness), flipped with a 10 % hysteresis band; none: keep the MCA's sign
progress_window: 100        # progress() = mean ‖W(t) − W(t−1)‖ over this many most recent samples; >= 1
precision: float            # internal precision of the I-dimensional state: float (default, the faster:
                            # plugins/incsfa/README.md) or double
