# What a run writes besides its summary: the code's defaults (`defaults: {output: default}`).
samples_csv: true      # samples.csv: one row per sample
figures: true          # figures/*.png and report.html (scripts/plot_run.py)
