# The simulator's own world: every rule as its group file (configs/simulator/<name>.yaml) and the
# plugin's defaults set it. Experiment 1 (topple.yaml) runs here.
