# Encoder stage `kurtosis_select`: passes on the one input with the lowest running excess kurtosis (the
# output least like a spike train, i.e. the slow feature rather than a one-off event). Learns only its
# running moments; meant as the last stage of a chain (configs/encoder/histogram_incsfa3_kurtosis.yaml).
plugin: kurtosis_select
window: 2000                # time constant of the running moments, samples (plain averages until then); >= 1
warmup: 500                 # no switch before this many samples (IncSFA's features are still forming); >= 0
hysteresis: 0.3             # switch only to an input whose kurtosis is this much below the current one's; >= 0
