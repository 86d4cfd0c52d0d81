# The grid world seen through renderer `sketch`; the test swaps in `osmesa` on the command line
# (renderer=osmesa) to render it inside the real `skillab` process.
defaults:
  simulator: grid
  renderer: sketch
  roadmap: grid_trm
seed: 3
name: render_osmesa
