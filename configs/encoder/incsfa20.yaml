# Encoder `incsfa` with 20 whitening dimensions instead of 10 (everything else the plugin's defaults,
# configs/encoder/incsfa.yaml). Measured (docs/findings.md, "An encoder that tells held from lying"):
# a supervised readout of its 20 online slow features tells a held cup from a lying one near the cup
# with AUC 0.97 on three Bullet seed pairs (0.75-0.79 at 10 dims); Experiment 1 on Bullet seeds 0-4
# froze cup_toppled at 0.947-0.985 (default 0.959-0.979), skills 88-96 %; the update costs about
# 480 us against 34 us at 10 dims. Not a default: its topple agreement is lower on 4 of 5 seeds (by
# up to 0.016). The same settings as `encoder.max_whitening_dim=20` on the default encoder.
plugin: incsfa
max_whitening_dim: 20
